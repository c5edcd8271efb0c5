// The 1-D search IK's time per pose and miss count, two versions of cpp/src/kinematics/ik_search.cpp
// compiled into one program (bench/search_ik_before_after.sh builds it): BEFORE_SOURCE and
// AFTER_SOURCE, each in its own namespace, on the same random in-limit configurations of the
// FANUC CRX-10iA (tests/data/urdf) and of the paper arm with its wrist pulled apart (the arm of
// tests/cpp/test_search_ik.cpp). Time: CPU time of the one thread, the best of three alternating
// runs over the first --time poses; misses: configurations whose own solution is not among those
// found, on all n poses; differences: poses whose solution lists (count, slots, angles to 1e-9 rad)
// are not the same in the two versions.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "kinematics/ik_search.hpp"
#include "kinematics/ik_shared.hpp"

// Each version's entry points renamed, so that neither clashes with the library's.
#define search_ik_solutions versioned_search_ik_solutions
#define solve_search_ik versioned_solve_search_ik
namespace before {
using namespace ::bezga;
#include BEFORE_SOURCE
}  // namespace before
namespace after {
using namespace ::bezga;
#include AFTER_SOURCE
}  // namespace after
#undef search_ik_solutions
#undef solve_search_ik

namespace {

using bezga::Pose;
using bezga::Robot;
using bezga::Vector6d;

Robot pulled_apart_paper_arm() {
  const Robot paper = Robot::preset("paper-limited");
  bezga::DHTable dh = paper.dh();
  dh.a[3] = 0.02;
  dh.d[4] = 0.05;
  return Robot(dh, paper.limits(), "offset-paper");
}

double thread_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// One pass over the poses with both versions: each one's misses (configurations whose own solution
// is not among those found), the poses whose solution lists differ (in length, in a solution's
// slot, or in an angle by more than `tolerance` rad), and the largest angle difference of the rest.
struct Comparison {
  int misses_before = 0, misses_after = 0, differ = 0;
  double largest = 0;
};

bool has_configuration(const Robot& r, const std::vector<bezga::SearchSolution>& found, const Vector6d& q) {
  for (const bezga::SearchSolution& s : found) {
    double worst = 0;
    for (int j = 0; j < bezga::kJoints; ++j) {
      const double user = r.signs()[j] * (s.theta[j] - r.dh().offset[j]);
      worst = std::max(worst, std::abs(bezga::wrap_angle(user - q[j])));
    }
    if (worst < 1e-7) return true;
  }
  return false;
}

template <class Before, class After>
Comparison compare(const Robot& r, const std::vector<Pose>& poses, const std::vector<Vector6d>& configurations,
                   Before before, After after, double tolerance) {
  Comparison c;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto a = before(r.dh(), poses[i]), b = after(r.dh(), poses[i]);
    c.misses_before += !has_configuration(r, a, configurations[i]);
    c.misses_after += !has_configuration(r, b, configurations[i]);
    bool same = a.size() == b.size();
    double worst = 0;
    for (std::size_t k = 0; same && k < a.size(); ++k) {
      same = a[k].slot == b[k].slot;
      for (int j = 0; j < bezga::kJoints; ++j)
        worst = std::max(worst, std::abs(bezga::wrap_angle(a[k].theta[j] - b[k].theta[j])));
    }
    if (!same || worst > tolerance) {
      ++c.differ;
    } else {
      c.largest = std::max(c.largest, worst);
    }
  }
  return c;
}

template <class Solve>
double seconds_per_pose(const Robot& r, const std::vector<Pose>& poses, int n, Solve solve) {
  const double t0 = thread_seconds();
  std::size_t count = 0;
  for (int i = 0; i < n; ++i) count += solve(r.dh(), poses[i]).size();
  const double t = thread_seconds() - t0;
  if (count == 0) std::printf("(no solutions found)\n");
  return t / n;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const int timed = std::min(n, argc > 2 ? std::atoi(argv[2]) : 1000);
  const auto old_search = [](const bezga::DHTable& dh, const Pose& p) {
    return before::bezga::versioned_search_ik_solutions(dh, p);
  };
  const auto new_search = [](const bezga::DHTable& dh, const Pose& p) {
    return after::bezga::versioned_search_ik_solutions(dh, p);
  };
  for (int arm = 0; arm < 2; ++arm) {
    const Robot r = arm == 0 ? Robot::from_urdf(std::string(BEZGA_SOURCE_DIR) + "/tests/data/urdf/crx10ia.urdf")
                             : pulled_apart_paper_arm();
    std::mt19937_64 rng(40 + arm);
    std::vector<Pose> poses;
    std::vector<Vector6d> configurations;
    for (int i = 0; i < n; ++i) {
      Vector6d q;
      for (int j = 0; j < bezga::kJoints; ++j)
        q[j] = std::uniform_real_distribution<double>(r.limits().lower[j], r.limits().upper[j])(rng);
      poses.push_back(r.canonical_pose(r.fk(q)));
      configurations.push_back(q);
    }
    double t_before = 1e9, t_after = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      t_before = std::min(t_before, seconds_per_pose(r, poses, timed, old_search));
      t_after = std::min(t_after, seconds_per_pose(r, poses, timed, new_search));
    }
    std::printf("%s: time per pose (%d poses) before %.1f us, after %.1f us (%.2fx)\n", r.name().c_str(), timed,
                1e6 * t_before, 1e6 * t_after, t_before / t_after);
    const Comparison c = compare(r, poses, configurations, old_search, new_search, 1e-9);
    std::printf("%s: misses of %d configurations: before %d, after %d\n", r.name().c_str(), n, c.misses_before,
                c.misses_after);
    std::printf(
        "%s: poses whose solutions differ (count, slot, or an angle by > 1e-9 rad): %d of %d; "
        "largest angle difference of the rest %.2g rad\n",
        r.name().c_str(), c.differ, n, c.largest);
    std::fflush(stdout);
  }
  return 0;
}
