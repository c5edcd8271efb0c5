// The workspace roadmap (roadmap.hpp): grid build on the SIMD kernel, lazy obstacle pass,
// A* per arm configuration, the executable check of every path found, and the verdicts.
#include "bezga/planning/roadmap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <queue>
#include <unordered_set>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

constexpr double kJointWeight = 0.02;  // m per rad in the edge cost
constexpr std::size_t kMaxGridPoints = 20'000'000;
constexpr double kBandTolerance = 0.05;  // rad: B's angle this far outside A's piece's range counts
constexpr double kLimitTouch = 0.15;     // rad: a piece whose range ends this close to a limit touches it

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string deg(double rad) { return fmt("%.1f", rad * 180.0 / kPi); }
std::string vec3(const Eigen::Vector3d& v) {
  return "(" + fmt("%.3g", v.x()) + ", " + fmt("%.3g", v.y()) + ", " + fmt("%.3g", v.z()) + ")";
}
std::string box_name(const std::vector<Box>& boxes, int k) {
  return "box " + std::to_string(k) + " " + vec3(boxes[k].min) + "-" + vec3(boxes[k].max);
}
std::string link_name(int link) {
  if (link < 0) return "the tool";
  return link == 0 ? "link 1 (the base column)" : "link " + std::to_string(link + 1);
}

// Everything a grid's joint angles depend on: the table, the limits, the joint signs and the frames.
bool same_robot(const Robot& a, const Robot& b) {
  const auto eq = [](const Joints& x, const Joints& y) { return std::memcmp(x.data(), y.data(), sizeof(Joints)) == 0; };
  return eq(a.dh().alpha, b.dh().alpha) && eq(a.dh().a, b.dh().a) && eq(a.dh().d, b.dh().d) &&
         eq(a.dh().offset, b.dh().offset) && eq(a.limits().lower, b.limits().lower) &&
         eq(a.limits().upper, b.limits().upper) && eq(a.signs(), b.signs()) && a.base() == b.base() &&
         a.mount() == b.mount() && a.flange() == b.flange() && a.tool() == b.tool();
}

// The IK wraps angles into (-pi, pi], so a joint that sits at +-pi (the paper's arm at R = I has
// theta4 = pi) comes out as pi or as -pi + a rounding error, depending on the frames it was
// solved in. Where the joint may be at +pi, an angle this close above -pi is taken as +pi's side,
// so that the graph's edges do not depend on the rounding of a mount.
constexpr double kWrapRounding = 1e-9;
double on_upper_side(const Robot& robot, int j, double angle) {
  if (angle < -kPi + kWrapRounding && robot.limits().upper[j] >= kPi - kWrapRounding) return angle + kTwoPi;
  return angle;
}

bool full_turn(const Robot& robot, int j) {
  return robot.limits().upper[j] - robot.limits().lower[j] >= kTwoPi + kLimitTolerance;
}

}  // namespace

std::array<bool, 2 * kJoints> static_pieces(const Robot& robot) {
  // A piece is static when no joint moves it: compare the pieces at two unrelated configurations.
  Vector6d q0 = Vector6d::Zero(), q1;
  q1 << 1.1, -0.7, 0.9, 1.3, -0.6, 2.1;
  const ArmCapsules a = arm_capsules(robot, q0), b = arm_capsules(robot, q1);
  std::array<bool, 2 * kJoints> out{};
  for (int c = 0; c < a.count; ++c)
    out[c] = (a.capsule[c].a - b.capsule[c].a).norm() < 1e-12 && (a.capsule[c].b - b.capsule[c].b).norm() < 1e-12;
  return out;
}

Points fit_bezier(const Eigen::Ref<const Points>& polyline, int order, int samples) {
  check_order(order);
  const Eigen::Index k = polyline.rows();
  if (k < 2 || !polyline.allFinite()) throw_invalid("fit_bezier needs a finite polyline of at least 2 points, got ", k);
  samples = std::max(samples, order + 2);
  std::vector<double> cumulative(static_cast<std::size_t>(k), 0.0);
  for (Eigen::Index i = 1; i < k; ++i)
    cumulative[i] = cumulative[i - 1] + (polyline.row(i) - polyline.row(i - 1)).norm();
  const double length = cumulative.back();
  Points x(samples, 3);
  Eigen::Index seg = 0;
  for (int i = 0; i < samples; ++i) {
    const double s = length * i / (samples - 1);
    while (seg + 2 < k && cumulative[seg + 1] < s) ++seg;
    const double span = cumulative[seg + 1] - cumulative[seg];
    const double t = span > 0 ? std::min(1.0, std::max(0.0, (s - cumulative[seg]) / span)) : 0.0;
    x.row(i) = (1 - t) * polyline.row(seg) + t * polyline.row(seg + 1);
  }
  Points cp(order + 1, 3);
  cp.row(0) = polyline.row(0);
  cp.row(order) = polyline.row(k - 1);
  if (order == 1) return cp;
  // Bernstein weights; the end terms move to the right-hand side.
  Eigen::MatrixXd basis(samples, order - 1);
  Eigen::MatrixXd rhs(samples, 3);
  for (int i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / (samples - 1);
    double binom = 1;
    Eigen::VectorXd w(order + 1);
    for (int j = 0; j <= order; ++j) {
      w[j] = binom * std::pow(t, j) * std::pow(1 - t, order - j);
      binom = binom * (order - j) / (j + 1);
    }
    basis.row(i) = w.segment(1, order - 1).transpose();
    rhs.row(i) = x.row(i) - w[0] * cp.row(0) - w[order] * cp.row(order);
  }
  const Eigen::MatrixXd inner = basis.colPivHouseholderQr().solve(rhs);
  for (int j = 1; j < order; ++j) cp.row(j) = inner.row(j - 1);
  return cp;
}

namespace {

// Why one piece is pinned: the box it is nearest, its clearance there and where.
struct Pin {
  int box = -1;
  double clearance = std::numeric_limits<double>::infinity();
  std::string where;
};

// One warning per link, from the tightest of its pinned pieces.
std::vector<std::string> pin_warnings(const std::vector<Box>& boxes, const ArmCapsules& pieces,
                                      const std::array<Pin, 2 * kJoints>& pins, double delta) {
  std::vector<std::string> out;
  for (int link = 0; link < kJoints; ++link) {
    const Pin* tightest = nullptr;
    for (int c = 0; c < pieces.count; ++c)
      if (pieces.capsule[c].link == link && pins[c].box >= 0 && (!tightest || pins[c].clearance < tightest->clearance))
        tightest = &pins[c];
    if (!tightest) continue;
    const double d = tightest->clearance;
    out.push_back(box_name(boxes, tightest->box) + (d <= 0 ? " overlaps " : " is within the safe distance of ") +
                  link_name(link) + tightest->where + " (clearance " + fmt("%.3f", d) +
                  " m): whole-arm clearance >= " + fmt("%.3g", delta) +
                  " m is impossible there, so that link is left out of the clearance and the other links and the tool "
                  "are kept clear");
  }
  return out;
}

}  // namespace

PinnedPieces pinned_pieces(const Robot& robot, const Scenario& scenario) {
  PinnedPieces out;
  const std::vector<Box>& boxes = scenario.obstacles;
  if (boxes.empty()) return out;
  const double delta = scenario.safe_distance;
  Vector6d q0 = Vector6d::Zero(), q1;
  q1 << 1.1, -0.7, 0.9, 1.3, -0.6, 2.1;
  const ArmCapsules c0 = arm_capsules(robot, q0), c1 = arm_capsules(robot, q1);
  std::array<Pin, 2 * kJoints> pins{};
  const auto pin = [&](int c, int box, double d, const char* where) {
    if (out.piece[c]) return;
    out.piece[c] = true;
    pins[c] = Pin{box, d, where};
  };
  for (int c = 0; c < c0.count; ++c) {
    const Capsule &x = c0.capsule[c], &y = c1.capsule[c];
    const bool fixed_a = (x.a - y.a).norm() < 1e-12, fixed_b = (x.b - y.b).norm() < 1e-12;
    for (std::size_t k = 0; k < boxes.size() && !out.piece[c]; ++k) {
      double d = std::numeric_limits<double>::infinity();
      if (fixed_a && fixed_b)
        d = segment_box_distance(boxes[k], x.a, x.b) - x.radius;
      else if (fixed_a)
        d = point_box_distance(boxes[k], x.a) - x.radius;
      else if (fixed_b)
        d = point_box_distance(boxes[k], x.b) - x.radius;
      if (d < delta)
        pin(c, static_cast<int>(k), d,
            fixed_a && fixed_b ? ", which no joint moves" : " at its end on the base axis, which no joint moves");
    }
  }
  // At the ends: a piece near a box on every valid branch.
  for (int e = 0; e < 2; ++e) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = tool_rotation(scenario);
    pose.topRightCorner<3, 1>() = e == 0 ? scenario.start : scenario.goal;
    const IkSolution ik = solve_ik(robot, pose);
    std::array<double, 2 * kJoints> best;
    best.fill(-std::numeric_limits<double>::infinity());
    std::array<int, 2 * kJoints> which{};
    bool any = false;
    for (int b = 0; b < kBranches; ++b) {
      if (!ik.valid[b]) continue;
      any = true;
      const ArmCapsules caps = arm_capsules(robot, ik.q[b]);
      for (int c = 0; c < caps.count; ++c) {
        double worst = std::numeric_limits<double>::infinity();
        int box = 0;
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          const double d =
              segment_box_distance(boxes[k], caps.capsule[c].a, caps.capsule[c].b) - caps.capsule[c].radius;
          if (d < worst) worst = d, box = static_cast<int>(k);
        }
        if (worst > best[c]) best[c] = worst, which[c] = box;
      }
    }
    if (!any) continue;
    for (int c = 0; c < c0.count; ++c) {
      if (out.piece[c] || !(best[c] < delta)) continue;
      const int link = c0.capsule[c].link;
      auto same = std::find_if(out.end_contacts.begin(), out.end_contacts.end(),
                               [&](const EndContact& x) { return x.end == e && x.link == link; });
      if (same == out.end_contacts.end())
        out.end_contacts.push_back(EndContact{e, link, which[c], best[c]});
      else if (best[c] < same->clearance)
        *same = EndContact{e, link, which[c], best[c]};
    }
  }
  out.warnings = pin_warnings(boxes, c0, pins, delta);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The grid.

RoadmapGrid::RoadmapGrid(const Robot& robot, const Eigen::Matrix3d& rotation, double resolution)
    : robot_(robot), rotation_(rotation), h_(resolution) {
  const auto t0 = Clock::now();
  if (!std::isfinite(h_) || !(h_ > 0)) throw_invalid("roadmap resolution must be finite and above 0, got ", h_);
  if (!rotation.allFinite()) throw_invalid("roadmap rotation must be finite");
  // The lattice lives in the arm's own frame 0 (base * mount), where the reach box is: the wrist
  // centres within reach, shifted to the tool points whose wrist centres they are.
  world_from_lattice_ = robot.base() * robot.mount();
  const Pose lattice_from_world = rigid_inverse(world_from_lattice_);
  const Eigen::Vector3d tool_from_wrist =
      lattice_from_world.topRightCorner<3, 1>() - robot.wrist_center(rotation, Eigen::Vector3d::Zero());
  const Robot::Geometry& g = robot.geometry();
  const double arm = g.a2 + g.forearm;
  const double rho = std::hypot(std::abs(g.a1) + arm, g.lateral);
  const Eigen::Vector3d lo = Eigen::Vector3d(-rho, -rho, g.d1 - arm) + tool_from_wrist;
  const Eigen::Vector3d hi = Eigen::Vector3d(rho, rho, g.d1 + arm) + tool_from_wrist;
  std::size_t total = 1;
  for (int a = 0; a < 3; ++a) {
    const double count = std::ceil((hi[a] - lo[a]) / h_) + 1;
    if (!(count < 1e7)) throw_invalid("roadmap resolution ", h_, " m is too fine for this arm");
    n_[a] = static_cast<int>(count);
    total *= static_cast<std::size_t>(n_[a]);
  }
  if (total > kMaxGridPoints)
    throw_invalid("roadmap resolution ", h_, " m gives ", total, " grid points, more than ", kMaxGridPoints);
  origin_ = lo;
  valid_.assign(total * 8, 0);
  angles_.assign(total * 8 * kJoints, 0.0f);
  // One z slab at a time through the batch kernel, into scratch sized once.
  const std::size_t slab = static_cast<std::size_t>(n_[0]) * n_[1];
  std::vector<double> positions(slab * 3), q(slab * 8 * kJoints);
  std::vector<std::uint8_t> valid(slab * 8), singular(slab * 8);
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j)
      for (int i = 0; i < n_[0]; ++i) {
        const std::size_t p = static_cast<std::size_t>(k) * slab + static_cast<std::size_t>(j) * n_[0] + i;
        Eigen::Map<Eigen::Vector3d>(positions.data() + 3 * (p - static_cast<std::size_t>(k) * slab)) = position(p);
      }
    branch_angles(robot, rotation, positions.data(), slab, q.data(), valid.data(), singular.data());
    const std::size_t base = static_cast<std::size_t>(k) * slab;
    for (std::size_t s = 0; s < slab * 8; ++s) {
      valid_[base * 8 + s] = valid[s];
      valid_count_ += valid[s];
    }
    for (std::size_t s = 0; s < slab * 8 * kJoints; ++s)
      angles_[base * 8 * kJoints + s] = static_cast<float>(on_upper_side(robot, static_cast<int>(s % kJoints), q[s]));
  }
  build_s_ = seconds_since(t0);
}

Eigen::Vector3d RoadmapGrid::lattice_point(std::size_t p) const {
  const std::size_t i = p % n_[0], j = (p / n_[0]) % n_[1], k = p / (static_cast<std::size_t>(n_[0]) * n_[1]);
  return origin_ + h_ * Eigen::Vector3d(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
}

Eigen::Vector3d RoadmapGrid::position(std::size_t p) const {
  if (robot_.identity_frames()) return lattice_point(p);
  return world_from_lattice_.topLeftCorner<3, 3>() * lattice_point(p) + world_from_lattice_.topRightCorner<3, 1>();
}

Eigen::Vector3d RoadmapGrid::to_lattice(const Eigen::Vector3d& world) const {
  const Eigen::Matrix3d r = world_from_lattice_.topLeftCorner<3, 3>();
  return r.transpose() * (world - world_from_lattice_.topRightCorner<3, 1>());
}

std::shared_ptr<const RoadmapGrid> RoadmapGrid::get(const Robot& robot, const Eigen::Matrix3d& rotation,
                                                    double resolution, bool* was_cached) {
  struct Entry {
    std::shared_ptr<const RoadmapGrid> grid;
  };
  static std::mutex mutex;
  static std::vector<Entry> cache;  // most recent last
  constexpr std::size_t kKeep = 4;
  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 0; i < cache.size(); ++i) {
    const RoadmapGrid& g = *cache[i].grid;
    if (g.h_ == resolution && g.rotation_ == rotation && same_robot(g.robot_, robot)) {
      Entry e = cache[i];
      cache.erase(cache.begin() + static_cast<std::ptrdiff_t>(i));
      cache.push_back(e);
      if (was_cached) *was_cached = true;
      return e.grid;
    }
  }
  auto grid = std::make_shared<const RoadmapGrid>(robot, rotation, resolution);
  if (cache.size() >= kKeep) cache.erase(cache.begin());
  cache.push_back(Entry{grid});
  if (was_cached) *was_cached = false;
  return grid;
}

// ---------------------------------------------------------------------------------------------
// One query.

namespace {

struct Clearance {
  double value = std::numeric_limits<double>::infinity();
  int link = -1;  // 0..5, -1 = the tool point
  int box = -1;
};

// The query's graph over the grid plus the two end nodes, with the lazy obstacle pass.
class Query {
 public:
  Query(const RoadmapGrid& grid, const Robot& robot, const Scenario& scenario,
        const std::array<bool, 2 * kJoints>& pinned)
      : grid_(grid),
        robot_(robot),
        boxes_(scenario.obstacles),
        delta_(scenario.safe_distance),
        model_(robot),
        static_(pinned),
        fixed_(static_pieces(robot)),
        points_(scenario.points),
        n_(grid.size()),
        clear_(n_ * 8 + 16, std::numeric_limits<float>::quiet_NaN()),
        blocker_(n_ * 8 + 16, -1),
        g_(n_ * 8 + 16, std::numeric_limits<float>::infinity()),
        parent_(n_ * 8 + 16, -1),
        closed_(n_ * 8 + 16, 0) {
    for (int j = 0; j < kJoints; ++j) full_turn_[j] = full_turn(robot, j);
    set_end(0, scenario.start);
    set_end(1, scenario.goal);
  }

  // --- the end nodes ---
  const IkSolution& end_ik(int e) const { return end_ik_[e]; }
  const Eigen::Vector3d& end_point(int e) const { return end_[e]; }
  std::size_t end_node(int e, int b) const { return n_ * 8 + 8 * e + b; }

  // --- nodes ---
  bool is_end(std::size_t id) const { return id >= n_ * 8; }
  int branch(std::size_t id) const { return static_cast<int>(id % 8); }
  Eigen::Vector3d position(std::size_t id) const {
    return is_end(id) ? end_[(id - n_ * 8) / 8] : grid_.position(id / 8);
  }
  bool valid(std::size_t id) const {
    if (is_end(id)) return end_ik_[(id - n_ * 8) / 8].valid[id % 8];
    return grid_.valid(id / 8, static_cast<int>(id % 8));
  }
  const float* angles(std::size_t id) const {
    if (is_end(id)) return end_angles_[(id - n_ * 8) / 8][id % 8].data();
    return grid_.angles(id / 8, static_cast<int>(id % 8));
  }
  Vector6d angles_d(std::size_t id) const {
    if (is_end(id)) return end_ik_[(id - n_ * 8) / 8].q[id % 8];
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = angles(id)[j];
    return q;
  }

  // The clearance of a configuration at a tool point: the tool point and the pieces not pinned.
  Clearance clearance_of(const Vector6d& q, const Eigen::Vector3d& tool) const {
    if (boxes_.empty()) return Clearance{};
    return pieces_clearance(q, &tool, static_);
  }
  // The same over the pieces left out because they are pinned, though a joint moves them.
  Clearance left_out_clearance(const Vector6d& q) const {
    std::array<bool, 2 * kJoints> skip;
    for (int c = 0; c < 2 * kJoints; ++c) skip[c] = !static_[c] || fixed_[c];
    if (boxes_.empty()) return Clearance{};
    return pieces_clearance(q, nullptr, skip);
  }
  // The links left out of clearance_of that a joint moves (each once, in order).
  std::vector<int> left_out_links() const {
    std::vector<int> links;
    const ArmCapsules caps = model_.at(Vector6d::Zero());
    for (int c = 0; c < caps.count; ++c)
      if (static_[c] && !fixed_[c] && std::find(links.begin(), links.end(), caps.capsule[c].link) == links.end())
        links.push_back(caps.capsule[c].link);
    return links;
  }
  Clearance pieces_clearance(const Vector6d& q, const Eigen::Vector3d* tool,
                             const std::array<bool, 2 * kJoints>& skip) const {
    Clearance best;
    const ArmCapsules caps = model_.at(q);
    for (std::size_t k = 0; tool && k < boxes_.size(); ++k) {
      const double t = point_box_distance(boxes_[k], *tool);
      if (t < best.value) best = Clearance{t, -1, static_cast<int>(k)};
    }
    for (int c = 0; c < caps.count; ++c) {
      if (skip[c]) continue;
      const Capsule& s = caps.capsule[c];
      const Eigen::Vector3d mid = 0.5 * (s.a + s.b);
      const double half = 0.5 * (s.b - s.a).norm();
      for (std::size_t k = 0; k < boxes_.size(); ++k) {
        if (std::sqrt(squared_point_box_distance(boxes_[k], mid.data())) - half - s.radius >= best.value) continue;
        const double d = segment_box_distance(boxes_[k], s.a, s.b) - s.radius;
        if (d < best.value) best = Clearance{d, s.link, static_cast<int>(k)};
      }
    }
    return best;
  }
  // Lazily: a node's clearance (float; +inf without boxes).
  float clearance(std::size_t id) {
    float& c = clear_[id];
    if (std::isnan(c)) {
      const Clearance x = clearance_of(angles_d(id), position(id));
      c = static_cast<float>(std::max(x.value, -1e30));
      blocker_[id] = static_cast<std::int16_t>(x.box);
    }
    return c;
  }
  int blocker(std::size_t id) const { return blocker_[id]; }

  // tier 0: clearance >= delta; 1: > 0; 2: obstacles ignored.
  bool open(std::size_t id, int tier) {
    if (tier == 2 || boxes_.empty()) return true;
    const float c = clearance(id);
    return tier == 0 ? c >= delta_ - 1e-9 : c > 0;
  }

  bool continuous(std::size_t a, std::size_t b, double limit) const {
    const float *qa = angles(a), *qb = angles(b);
    for (int j = 0; j < kJoints; ++j) {
      double d = static_cast<double>(qb[j]) - qa[j];
      if (full_turn_[j]) d = std::remainder(d, kTwoPi);
      if (!(std::abs(d) <= limit)) return false;
    }
    return true;
  }
  double joint_distance(std::size_t a, std::size_t b) const {
    const float *qa = angles(a), *qb = angles(b);
    double s = 0;
    for (int j = 0; j < kJoints; ++j) {
      double d = static_cast<double>(qb[j]) - qa[j];
      if (full_turn_[j]) d = std::remainder(d, kTwoPi);
      s += d * d;
    }
    return std::sqrt(s);
  }

  // Grid points of the 4 x 4 x 4 block around an end point.
  template <class F>
  void end_block(int e, F&& f) const {
    for (std::size_t p : block_[e]) f(p);
  }
  // The neighbouring points of a node's point (as point ids, or end markers n_ + e).
  template <class F>
  void neighbour_points(std::size_t id, F&& f) const {
    if (is_end(id)) {
      end_block(static_cast<int>((id - n_ * 8) / 8), f);
      return;
    }
    const std::size_t p = id / 8;
    const int nx = grid_.nx(), ny = grid_.ny(), nz = grid_.nz();
    const int i = static_cast<int>(p % nx), j = static_cast<int>((p / nx) % ny),
              k = static_cast<int>(p / (static_cast<std::size_t>(nx) * ny));
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (!di && !dj && !dk) continue;
          const int a = i + di, b = j + dj, c = k + dk;
          if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
          f((static_cast<std::size_t>(c) * ny + b) * nx + a);
        }
    for (int e = 0; e < 2; ++e)
      if (in_block_[e].count(p)) f(n_ + e);
  }

  struct Found {
    std::vector<std::size_t> nodes;  // A ... B
    double cost = 0;
    long long expanded = 0;
    std::vector<std::size_t> closed;   // every node expanded (the piece of A when B was not reached)
    std::vector<std::size_t> refused;  // nodes kinematically reachable but closed by an obstacle
  };

  using Banned = std::unordered_set<std::uint64_t>;
  static std::uint64_t edge_key(std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b);
  }

  // A* over arm configuration k at this tier. keep_closed: return every expanded node.
  Found search(int k, int tier, double rate, const Banned& banned, bool keep_closed) {
    Found out;
    for (std::size_t id : touched_) g_[id] = std::numeric_limits<float>::infinity(), parent_[id] = -1, closed_[id] = 0;
    touched_.clear();
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    const Eigen::Vector3d goal = end_[1];
    const auto touch = [&](std::size_t id, float g, std::int64_t parent) {
      if (std::isinf(g_[id]) && parent_[id] < 0 && !closed_[id]) touched_.push_back(id);
      g_[id] = g;
      parent_[id] = parent;
      heap.push({g + (position(id) - goal).norm(), id});
    };
    for (int b = 2 * k; b < 2 * k + 2; ++b) {
      const std::size_t a = end_node(0, b);
      if (valid(a) && open(a, tier)) touch(a, 0.0f, -1);
    }
    std::vector<std::size_t> refused_mark;
    while (!heap.empty()) {
      const auto [f, id] = heap.top();
      heap.pop();
      if (closed_[id]) continue;
      closed_[id] = 1;
      ++out.expanded;
      if (keep_closed) out.closed.push_back(id);
      if (is_end(id) && (id - n_ * 8) / 8 == 1) {  // B reached
        for (std::int64_t x = static_cast<std::int64_t>(id); x >= 0; x = parent_[x])
          out.nodes.push_back(static_cast<std::size_t>(x));
        std::reverse(out.nodes.begin(), out.nodes.end());
        out.cost = g_[id];
        return out;
      }
      const Eigen::Vector3d here = position(id);
      const int b = branch(id);
      neighbour_points(id, [&](std::size_t p) {
        const bool end = p >= n_;
        const Eigen::Vector3d there = end ? end_[p - n_] : grid_.position(p);
        const double length = (there - here).norm();
        for (int c : {b, b ^ 1}) {
          const std::size_t next = end ? end_node(static_cast<int>(p - n_), c) : p * 8 + c;
          if (closed_[next] || !valid(next)) continue;
          if (!continuous(id, next, rate * std::max(length, 1e-9))) continue;
          if (!banned.empty() && banned.count(edge_key(id, next))) continue;
          if (!open(next, tier)) {
            if (keep_closed) out.refused.push_back(next);
            continue;
          }
          const double g = g_[id] + length + kJointWeight * joint_distance(id, next);
          if (g < g_[next]) touch(next, static_cast<float>(g), static_cast<std::int64_t>(id));
        }
      });
    }
    return out;
  }

  // The executable check of a node path (see roadmap.hpp). Returns -1 when it passes, else the
  // index of the polyline edge where it breaks; *step_break says whether a joint step broke it.
  struct Check {
    int broken_edge = -1;
    bool step_break = false;
    double clearance = std::numeric_limits<double>::infinity();  // the tool and the pieces not pinned
    Clearance left_out;  // the pinned pieces a joint moves, at their closest along the path
    double length = 0;
  };
  Check check(const std::vector<std::size_t>& nodes, int tier) {
    Check out;
    const int m = static_cast<int>(nodes.size());
    std::vector<double> cumulative(m, 0.0);
    for (int i = 1; i < m; ++i)
      cumulative[i] = cumulative[i - 1] + (position(nodes[i]) - position(nodes[i - 1])).norm();
    out.length = cumulative[m - 1];
    const int n = points_;
    Points path(n, 3);
    int segment = 0;
    std::vector<int> segment_of(n);
    for (int i = 0; i < n; ++i) {
      const double s = out.length * i / (n - 1);
      while (segment + 2 < m && cumulative[segment + 1] < s) ++segment;
      const double span = cumulative[segment + 1] - cumulative[segment];
      const double t = span > 0 ? std::min(1.0, std::max(0.0, (s - cumulative[segment]) / span)) : 0.0;
      path.row(i) = ((1 - t) * position(nodes[segment]) + t * position(nodes[segment + 1])).transpose();
      segment_of[i] = segment;
    }
    path.row(0) = end_[0].transpose();
    path.row(n - 1) = end_[1].transpose();
    const OrientationPath orientation(grid_.rotation());
    ik_.q.resize(static_cast<std::size_t>(n) * 8 * kJoints);
    ik_.valid.resize(static_cast<std::size_t>(n) * 8);
    ik_.singular.resize(static_cast<std::size_t>(n) * 8);
    solve_path_ik_batch(robot_, path.data(), n, orientation, ik_);
    JointPath angles(n, kJoints);
    const int b = branch(nodes[0]);
    const BranchStretch s =
        walk_branch(robot_, path.data(), n, orientation, ik_, b, default_max_joint_step(n), angles.data(), 0, true);
    if (s.size() < n) {
      // The break: where the longest stretch starts (it broke just before) or ends.
      const int at = s.first > 0 ? s.first : std::min(n - 1, s.last + 1);
      const int i0 = std::max(0, at - 1);
      out.broken_edge = segment_of[at];
      const std::size_t k0 = static_cast<std::size_t>(i0) * 8, k1 = static_cast<std::size_t>(at) * 8;
      const bool valid0 = ik_.valid[k0 + b] || ik_.valid[k0 + (b ^ 1)];
      const bool valid1 = ik_.valid[k1 + b] || ik_.valid[k1 + (b ^ 1)];
      out.step_break = s.first >= 0 && valid0 && valid1;
      return out;
    }
    if (!boxes_.empty()) {
      for (int i = 0; i < n; ++i) {
        const double c = clearance_of(angles.row(i).transpose(), path.row(i).transpose()).value;
        out.clearance = std::min(out.clearance, c);
        const Clearance l = left_out_clearance(angles.row(i).transpose());
        if (l.value < out.left_out.value) out.left_out = l;
        const bool ok = tier == 0 ? c >= delta_ : (tier == 1 ? c > 0 : true);
        if (!ok) {
          out.broken_edge = segment_of[i];
          return out;
        }
      }
    }
    return out;
  }

  const std::vector<Box>& boxes() const { return boxes_; }
  double delta() const { return delta_; }
  const std::array<bool, kJoints>& full_turns() const { return full_turn_; }

 private:
  void set_end(int e, const Eigen::Vector3d& p) {
    end_[e] = p;
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = grid_.rotation();
    pose.topRightCorner<3, 1>() = p;
    end_ik_[e] = solve_ik(robot_, pose);
    for (int b = 0; b < 8; ++b)
      for (int j = 0; j < kJoints; ++j)
        end_angles_[e][b][j] = static_cast<float>(on_upper_side(robot_, j, end_ik_[e].q[b][j]));
    const Eigen::Vector3d u = (grid_.to_lattice(p) - grid_.origin()) / grid_.resolution();
    const int n[3] = {grid_.nx(), grid_.ny(), grid_.nz()};
    int lo[3];
    for (int a = 0; a < 3; ++a) lo[a] = static_cast<int>(std::floor(u[a])) - 1;
    for (int k = lo[2]; k < lo[2] + 4; ++k)
      for (int j = lo[1]; j < lo[1] + 4; ++j)
        for (int i = lo[0]; i < lo[0] + 4; ++i) {
          if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) continue;
          const std::size_t q = (static_cast<std::size_t>(k) * n[1] + j) * n[0] + i;
          block_[e].push_back(q);
          in_block_[e].insert(q);
        }
  }

  const RoadmapGrid& grid_;
  const Robot& robot_;
  std::vector<Box> boxes_;
  double delta_;
  ArmCapsuleModel model_;
  std::array<bool, 2 * kJoints> static_;  // pinned: left out of clearance_of (roadmap.hpp pinned_pieces)
  std::array<bool, 2 * kJoints> fixed_;   // the pieces no joint moves (static_pieces)
  std::array<bool, kJoints> full_turn_{};
  int points_;
  std::size_t n_;
  Eigen::Vector3d end_[2];
  IkSolution end_ik_[2];
  std::array<std::array<float, kJoints>, 8> end_angles_[2];
  std::vector<std::size_t> block_[2];
  std::unordered_set<std::size_t> in_block_[2];
  std::vector<float> clear_;
  std::vector<std::int16_t> blocker_;
  std::vector<float> g_;
  std::vector<std::int64_t> parent_;
  std::vector<std::uint8_t> closed_;
  std::vector<std::size_t> touched_;
  PathIk ik_;
};

// Why an end pose has no usable branch, or "" when it has one. e = 0 (start) or 1 (goal).
std::string end_verdict(const Robot& robot, const Query& q, const Eigen::Matrix3d& rotation, int e, std::string& code,
                        std::array<bool, 8>& usable) {
  const char* name = e == 0 ? "start" : "goal";
  const IkSolution& s = q.end_ik(e);
  const Eigen::Vector3d p = q.end_point(e);
  usable.fill(false);
  bool reachable = false, valid = false;
  for (int b = 0; b < 8; ++b) reachable |= s.reachable[b], valid |= s.valid[b];
  if (!reachable) {
    code = std::string(name) + "-out-of-reach";
    return std::string("the ") + name + " " + vec3(p) + " is out of reach: its wrist centre is " +
           fmt("%.3f", robot.reach_excess(rotation, p)) + " m beyond the arm's reach";
  }
  if (!valid) {
    code = std::string(name) + "-outside-limits";
    std::string text =
        std::string("the ") + name + " " + vec3(p) + " is within reach, but no IK branch is within the joint limits (";
    bool first = true;
    for (int b = 0; b < 8; ++b) {
      if (!s.reachable[b]) continue;
      for (int j = 0; j < kJoints; ++j)
        if (!robot.joint_within_limits(j, s.q[b][j])) {
          text += (first ? "" : "; ") + std::string(kBranchNames[b]) + ": joint " + std::to_string(j + 1) + " = " +
                  deg(s.q[b][j]) + " deg outside [" + deg(robot.limits().lower[j]) + ", " +
                  deg(robot.limits().upper[j]) + "]";
          first = false;
          break;
        }
    }
    return text + ")";
  }
  if (q.boxes().empty()) {
    for (int b = 0; b < 8; ++b) usable[b] = s.valid[b];
    return "";
  }
  Clearance worst_best;  // the least colliding branch's contact
  worst_best.value = -std::numeric_limits<double>::infinity();
  int worst_branch = -1;
  for (int b = 0; b < 8; ++b) {
    if (!s.valid[b]) continue;
    const Clearance c = q.clearance_of(s.q[b], p);
    usable[b] = c.value > 0;
    if (c.value > worst_best.value) worst_best = c, worst_branch = b;
  }
  for (int b = 0; b < 8; ++b)
    if (usable[b]) return "";
  code = std::string(name) + "-in-collision";
  std::string contact = worst_best.link < 0
                            ? "the tool is inside " + box_name(q.boxes(), worst_best.box)
                            : link_name(worst_best.link) + " penetrates " + box_name(q.boxes(), worst_best.box) +
                                  " by " + fmt("%.3f", -worst_best.value) + " m";
  if (worst_best.link < 0) {  // name the link that goes deepest into that box there too
    const ArmCapsules caps = arm_capsules(robot, s.q[worst_branch]);
    const std::array<bool, 2 * kJoints> fixed = static_pieces(robot);
    double deepest = std::numeric_limits<double>::infinity();
    int link = -1;
    for (int c = 0; c < caps.count; ++c) {
      if (fixed[c]) continue;
      const double d = segment_box_distance(q.boxes()[worst_best.box], caps.capsule[c].a, caps.capsule[c].b) -
                       caps.capsule[c].radius;
      if (d < deepest) deepest = d, link = caps.capsule[c].link;
    }
    if (link >= 0 && deepest < 0)
      contact += ", and " + link_name(link) + " penetrates it by " + fmt("%.3f", -deepest) + " m";
  }
  return std::string("the ") + name + " " + vec3(p) + " is in collision on every valid branch: even on " +
         kBranchNames[worst_branch] + ", the least colliding, " + contact;
}

// Why arm configuration k (branches 2k, 2k + 1) has no usable branch at end e, or "" when it has one.
std::string configuration_excluded_at(const Robot& robot, const Query& q, int e, int k) {
  const char* end = e == 0 ? "A" : "B";
  const IkSolution& s = q.end_ik(e);
  bool reachable = false, valid = false;
  for (int b = 2 * k; b < 2 * k + 2; ++b) reachable |= s.reachable[b], valid |= s.valid[b];
  if (!reachable) return std::string("out of reach at ") + end;
  if (!valid) {
    for (int b = 2 * k; b < 2 * k + 2; ++b)
      for (int j = 0; s.reachable[b] && j < kJoints; ++j)
        if (!robot.joint_within_limits(j, s.q[b][j]))
          return std::string("outside the joint limits at ") + end + " (joint " + std::to_string(j + 1) + " at " +
                 deg(s.q[b][j]) + " deg on " + kBranchNames[b] + ", limits [" + deg(robot.limits().lower[j]) + ", " +
                 deg(robot.limits().upper[j]) + "] deg)";
    return std::string("outside the joint limits at ") + end;
  }
  Clearance least;
  least.value = -std::numeric_limits<double>::infinity();
  for (int b = 2 * k; b < 2 * k + 2; ++b) {
    if (!s.valid[b]) continue;
    const Clearance c = q.clearance_of(s.q[b], q.end_point(e));
    if (c.value > 0) return "";
    if (c.value > least.value) least = c;
  }
  if (q.boxes().empty() || least.box < 0) return "";
  const std::string contact = least.link < 0 ? "the tool is inside " + box_name(q.boxes(), least.box)
                                             : link_name(least.link) + " penetrates " + box_name(q.boxes(), least.box) +
                                                   " by " + fmt("%.3f", -least.value) + " m";
  return std::string("in collision at ") + end + " on every valid branch (" + contact + ")";
}

// Every arm configuration not valid and clear at both ends, and why: what the verdicts below add,
// so that an infeasibility reason names each configuration it rules out.
std::string excluded_configurations(const Robot& robot, const Query& q, const std::vector<int>& shared) {
  std::string text;
  for (int k = 0; k < kArmConfigurations; ++k) {
    if (std::find(shared.begin(), shared.end(), k) != shared.end()) continue;
    std::string why;
    for (int e = 0; e < 2; ++e) {
      const std::string at = configuration_excluded_at(robot, q, e, k);
      if (!at.empty()) why += (why.empty() ? "" : ", and ") + at;
    }
    text += (text.empty() ? "" : "; ") + std::string(kArmConfigurationNames[k]) + ": " + why;
  }
  return text;
}

// What the checked path keeps, in the terms its check measured: the tool and the pieces not
// pinned, and apart from them the pinned links a joint moves (said to be left out, with how
// close they come), so the claim never contradicts the warnings or an analysis of the whole arm.
std::string corridor_claim(const Query& q, const RoadmapResult& r, const Clearance& left_out) {
  const std::string on = "a path on branch " + std::string(kBranchNames[r.branch]);
  if (q.boxes().empty()) return on + " joins A and B (no boxes)";
  const std::vector<int> links = q.left_out_links();
  std::string measured = "the tool and the moving links";
  if (!links.empty()) {
    measured += " other than ";
    for (std::size_t i = 0; i < links.size(); ++i)
      measured += (i == 0 ? "" : i + 1 == links.size() ? " and " : ", ") + link_name(links[i]);
  }
  const std::string delta = fmt("%.3g", q.delta());
  std::string claim = r.clear ? on + " keeps " + measured + " at least " + delta +
                                    " m from every box (smallest clearance " + fmt("%.3f", r.clearance) + " m)"
                              : on + " keeps " + measured + " off every box, but no corridor keeps " + delta +
                                    " m: their smallest clearance is " + fmt("%.3f", r.clearance) + " m";
  if (!links.empty() && left_out.box >= 0)
    claim += "; of the links left out (see the warnings), " + link_name(left_out.link) +
             (left_out.value <= 0
                  ? " overlaps " + box_name(q.boxes(), left_out.box) + " by " + fmt("%.3f", -left_out.value) + " m"
                  : " comes within " + fmt("%.3f", left_out.value) + " m of " + box_name(q.boxes(), left_out.box)) +
             " along it";
  return claim;
}

}  // namespace

namespace {

// "at A every valid IK branch has link 3 within the safe distance (0.05 m) of box 0 ... (clearance
// -0.031 m on the branch where it is farthest), and link 4 ...; at B ...": why no path is executable.
std::string end_contact_reason(const Scenario& scenario, const std::vector<EndContact>& contacts) {
  std::string text;
  for (int e = 0; e < 2; ++e) {
    std::string links;
    for (const EndContact& c : contacts) {
      if (c.end != e) continue;
      links += std::string(links.empty() ? "" : ", and ") + link_name(c.link) +
               (c.clearance <= 0 ? " overlaps "
                                 : " is within the safe distance " + fmt("%.3g", scenario.safe_distance) + " m of ") +
               box_name(scenario.obstacles, c.box) + " (clearance " + fmt("%.3f", c.clearance) +
               " m on the branch that keeps it farthest)";
    }
    if (links.empty()) continue;
    text += std::string(text.empty() ? "" : "; ") + "at " + (e == 0 ? "the start " : "the goal ") +
            vec3(e == 0 ? scenario.start : scenario.goal) + " on every valid IK branch " + links;
  }
  return text +
         ": every path starts or ends on one of those branches, so none keeps the arm the safe distance from the boxes";
}

}  // namespace

RoadmapResult plan_roadmap(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options) {
  const auto t0 = Clock::now();
  if (!scenario.start.allFinite()) throw_invalid("scenario.start must be finite");
  if (!scenario.goal.allFinite()) throw_invalid("scenario.goal must be finite");
  if (!scenario.rpy.allFinite()) throw_invalid("scenario.rpy must be finite");
  if (scenario.points < 2 || scenario.points > kMaxPoints)
    throw_invalid("scenario.points must be between 2 and ", kMaxPoints, ", got ", scenario.points);
  if (!std::isfinite(scenario.safe_distance) || scenario.safe_distance < 0)
    throw_invalid("scenario.safe_distance must be finite and at least 0, got ", scenario.safe_distance);
  for (std::size_t k = 0; k < scenario.obstacles.size(); ++k)
    validate(scenario.obstacles[k], detail::concat("scenario.obstacles[", k, "]"));
  if (!orientation_path(scenario).fixed())
    throw_invalid(
        "the roadmap needs a fixed tool orientation: scenario.goal_rpy must be empty or equal to scenario.rpy");
  if (!std::isfinite(options.resolution)) throw_invalid("roadmap resolution must be finite, got ", options.resolution);
  if (!std::isfinite(options.rate) || !(options.rate > 0))
    throw_invalid("roadmap rate must be finite and above 0, got ", options.rate);
  if (options.max_rounds < 1) throw_invalid("roadmap max_rounds must be at least 1, got ", options.max_rounds);
  const double h = options.resolution > 0 ? options.resolution : kDefaultRoadmapResolution;
  const Eigen::Matrix3d rotation = tool_rotation(scenario);

  RoadmapResult r;
  r.resolution = h;
  const auto t_build = Clock::now();
  std::shared_ptr<const RoadmapGrid> grid = options.use_cache ? RoadmapGrid::get(robot, rotation, h, &r.cached)
                                                              : std::make_shared<const RoadmapGrid>(robot, rotation, h);
  r.build_s = seconds_since(t_build);
  const auto t_search = Clock::now();
  const PinnedPieces pinned = pinned_pieces(robot, scenario);
  r.warnings = pinned.warnings;
  Query q(*grid, robot, scenario, pinned.piece);
  const auto finish = [&] {
    r.search_s = seconds_since(t_search);
    r.total_s = seconds_since(t0);
    return r;
  };

  std::array<bool, 8> usable_a{}, usable_b{};
  for (int e = 0; e < 2; ++e) {
    std::string code;
    const std::string why = end_verdict(robot, q, rotation, e, code, e == 0 ? usable_a : usable_b);
    if (!why.empty()) {
      r.code = code;
      r.reason = why;
      return finish();
    }
  }
  // Every branch at an end clear of the boxes, but some moving link within delta on all of them.
  if (!pinned.end_contacts.empty()) {
    r.code = pinned.end_contacts.front().end == 0 ? "start-in-collision" : "goal-in-collision";
    r.reason = end_contact_reason(scenario, pinned.end_contacts);
    return finish();
  }
  std::vector<int> shared;
  for (int k = 0; k < 4; ++k)
    if ((usable_a[2 * k] || usable_a[2 * k + 1]) && (usable_b[2 * k] || usable_b[2 * k + 1])) shared.push_back(k);
  if (shared.empty()) {
    const auto list = [](const std::array<bool, 8>& u) {
      std::string s;
      for (int b = 0; b < 8; ++b)
        if (u[b]) s += (s.empty() ? "" : ", ") + std::string(kBranchNames[b]);
      return s;
    };
    r.code = "no-shared-branch";
    r.reason = "no arm configuration is valid (and clear) at both ends: at A only " + list(usable_a) + ", at B only " +
               list(usable_b) + " (" + excluded_configurations(robot, q, shared) + ")";
    return finish();
  }

  // Search, tier by tier, per shared configuration; keep the cheapest checked path. A path the
  // check refuses has its broken edge removed (after kWidenAfter refusals the edges beside it
  // too: edge by edge is slow through a wide bad patch near a singularity), or, where the step
  // limit broke, the rate lowered to what its length allows; removed edges stay removed.
  constexpr int kWidenAfter = 10;
  int refused = 0;     // searched paths the check refused, over every tier and configuration
  Clearance left_out;  // the chosen path's pinned moving pieces at their closest
  struct Refusal {     // the last of them, for the GA to start from when nothing is proved
    std::vector<std::size_t> nodes;
    int configuration = -1, broken_edge = -1;
    const char* cause = "";
  } last;
  const auto set_path = [&](const std::vector<std::size_t>& nodes) {  // r.path and r.joints along nodes
    r.path.resize(static_cast<Eigen::Index>(nodes.size()), 3);
    r.joints.resize(static_cast<Eigen::Index>(nodes.size()), kJoints);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      r.path.row(static_cast<Eigen::Index>(i)) = q.position(nodes[i]).transpose();
      r.joints.row(static_cast<Eigen::Index>(i)) = q.angles_d(nodes[i]).transpose();
    }
  };
  for (int tier = 0; tier < 2 && !r.solvable; ++tier) {
    if (q.boxes().empty() && tier == 1) break;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k : shared) {
      Query::Banned banned;
      double rate = options.rate;
      int failed = 0;
      for (int round = 0; round < options.max_rounds; ++round) {
        ++r.rounds;
        Query::Found f = q.search(k, tier, rate, banned, false);
        r.expanded += f.expanded;
        if (f.nodes.empty()) break;
        const Query::Check c = q.check(f.nodes, tier);
        if (c.broken_edge < 0) {
          if (f.cost < best_cost) {
            best_cost = f.cost;
            r.solvable = true;
            r.branch = q.branch(f.nodes[0]);
            r.clearance = c.clearance;
            r.clear = q.boxes().empty() || c.clearance >= q.delta();
            r.arm_clearance = std::min(c.clearance, c.left_out.value);
            left_out = c.left_out;
            set_path(f.nodes);
          }
          break;
        }
        ++failed, ++refused;
        last.nodes = f.nodes, last.configuration = k, last.broken_edge = c.broken_edge;
        last.cause = c.step_break                                            ? "a joint step over the limit"
                     : c.clearance < std::numeric_limits<double>::infinity() ? "too close to a box"
                                                                             : "no branch valid along it";
        const double allowed =
            default_max_joint_step(scenario.points) * (scenario.points - 1) / std::max(c.length, 1e-9);
        if (c.step_break && rate > 0.9 * allowed) {
          rate = 0.9 * allowed;  // the path is too long for its joint rate: ask for gentler edges
          continue;
        }
        const int m = static_cast<int>(f.nodes.size());
        for (int e = c.broken_edge - (failed > kWidenAfter); e <= c.broken_edge + (failed > kWidenAfter); ++e)
          if (e >= 0 && e + 1 < m) banned.insert(Query::edge_key(f.nodes[e], f.nodes[e + 1]));
      }
    }
  }
  if (!r.solvable && refused > 0) {
    // Corridors join A and B in the graph, but no path the search found passed the check: this
    // is no proof either way, and must never read as one (e.g. "obstacles-cut" without boxes).
    r.code = "unresolved";
    set_path(last.nodes);
    const Eigen::Vector3d at = q.position(last.nodes[static_cast<std::size_t>(last.broken_edge)]);
    r.reason = "corridors join A and B at resolution " + fmt("%.3g", h) + " m, but none of the " +
               std::to_string(refused) + " paths the search found passed the executable check; the last broke on " +
               kArmConfigurationNames[last.configuration] + " near (" + fmt("%.3f", at.x()) + ", " +
               fmt("%.3f", at.y()) + ", " + fmt("%.3f", at.z()) + ") m, " + last.cause +
               "; nothing is proved either way";
    return finish();
  }
  if (r.solvable) {
    r.code = "solvable";
    r.reason = corridor_claim(q, r, left_out);
    return finish();
  }

  // Why not: per shared configuration, with obstacles ignored and then with them.
  bool all_kinematic = true, all_named = true;
  std::string kinematic_text, obstacle_text;
  std::vector<int> blocking(q.boxes().size(), 0);
  const Query::Banned none;
  for (int k : shared) {
    Query::Found free = q.search(k, 2, options.rate, none, true);
    r.expanded += free.expanded;
    const std::string config = std::string(kArmConfigurationNames[k]);
    if (!free.nodes.empty()) {
      all_kinematic = false;
      Query::Found blocked = q.search(k, 1, options.rate, none, true);
      r.expanded += blocked.expanded;
      for (std::size_t id : blocked.refused)
        if (q.blocker(id) >= 0) ++blocking[q.blocker(id)];
      continue;
    }
    // The piece of A on this configuration: each joint's range there against B's angles.
    Joints lo, hi;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    for (std::size_t id : free.closed) {
      const float* a = q.angles(id);
      for (int j = 0; j < kJoints; ++j)
        lo[j] = std::min(lo[j], static_cast<double>(a[j])), hi[j] = std::max(hi[j], static_cast<double>(a[j]));
    }
    int band = -1;
    double at_a = 0, at_b = 0;
    for (int j = 0; j < kJoints && band < 0; ++j) {
      if (q.full_turns()[j]) continue;
      bool outside = true;
      double b_angle = 0;
      for (int b = 2 * k; b < 2 * k + 2; ++b)
        if (usable_b[b]) {
          const double v = q.end_ik(1).q[b][j];
          outside &= v < lo[j] - kBandTolerance || v > hi[j] + kBandTolerance;
          b_angle = v;
        }
      const bool touches = std::abs(hi[j] - robot.limits().upper[j]) < kLimitTouch ||
                           std::abs(lo[j] - robot.limits().lower[j]) < kLimitTouch;
      if (outside && touches) {
        band = j;
        at_b = b_angle;
        for (int b = 2 * k; b < 2 * k + 2; ++b)
          if (usable_a[b]) at_a = q.end_ik(0).q[b][j];
      }
    }
    if (!kinematic_text.empty()) kinematic_text += "; ";
    if (band < 0) {
      all_named = false;
      kinematic_text += config + ": the region this configuration reaches from A without a jump does not contain B";
    } else {
      const double lower = robot.limits().lower[band], upper = robot.limits().upper[band];
      kinematic_text += config + ": joint " + std::to_string(band + 1) + " is at " + deg(at_a) + " deg at A and " +
                        deg(at_b) + " deg at B, and no continuous motion from A takes it beyond [" + deg(lo[band]) +
                        ", " + deg(hi[band]) + "] deg (limits [" + deg(lower) + ", " + deg(upper) +
                        "] deg: the band (" + deg(upper) + ", " + deg(lower + kTwoPi) + ") deg is excluded)";
    }
  }
  const std::string excluded = excluded_configurations(robot, q, shared);
  const std::string at_the_ends =
      excluded.empty() ? "" : "; the other arm configurations are ruled out at the ends: " + excluded;
  if (all_kinematic) {
    r.code = all_named ? "joint-limit-band" : "no-kinematic-corridor";
    r.reason = "no continuous motion joins A and B at resolution " + fmt("%.3g", h) +
               " m on any arm configuration valid at both ends: " + kinematic_text + at_the_ends;
    return finish();
  }
  r.code = "obstacles-cut";
  std::string names;
  for (std::size_t k = 0; k < blocking.size(); ++k)
    if (blocking[k] > 0) names += (names.empty() ? "" : ", ") + box_name(q.boxes(), static_cast<int>(k));
  r.reason = "the obstacles cut every corridor from A to B at resolution " + fmt("%.3g", h) + " m (closed by " +
             (names.empty() ? std::string("the boxes") : names) + ")" +
             (kinematic_text.empty() ? "" : "; without them, " + kinematic_text) + at_the_ends;
  return finish();
}

}  // namespace bezga
