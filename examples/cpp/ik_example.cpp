// A controller's view: build the robot, compute a pose, get every IK branch back, and pick
// the branch nearest the current configuration.
#include <bezga/kinematics/ik.hpp>
#include <bezga/kinematics/robot.hpp>

#include <cstdio>

int main() {
  const bezga::Robot robot = bezga::Robot::preset("paper-limited");
  bezga::Vector6d current;
  current << 0.1, -0.6, 0.5, 0.2, 0.9, -0.1;
  const bezga::Pose target = robot.fk(current);

  const bezga::IkSolution ik = bezga::solve_ik(robot, target, &current);
  int valid = 0, nearest = -1;
  double best = 1e300;
  for (int b = 0; b < bezga::kBranches; ++b) {
    if (!ik.valid[b]) continue;
    ++valid;
    const double distance = (ik.q[b] - current).norm();
    if (distance < best) best = distance, nearest = b;
  }
  std::printf("%d valid branches; nearest is %s at %.2e rad\n", valid,
              nearest >= 0 ? bezga::kBranchNames[nearest] : "none", best);
  return (nearest >= 0 && best < 1e-9) ? 0 : 1;
}
