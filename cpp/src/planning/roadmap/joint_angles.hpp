#pragma once
// Private to the roadmap: how its grid and its end nodes read joint angles.
#include <cmath>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/robot.hpp"

namespace bezga::roadmap {

// The IK wraps angles into (-pi, pi], so a joint that sits at +-pi (the paper's arm at R = I has
// theta4 = pi) comes out as pi or as -pi + a rounding error, depending on the frames it was
// solved in. Where the joint may be at +pi, an angle this close above -pi is taken as +pi's side,
// so that the graph's edges do not depend on the rounding of a mount.
constexpr double kWrapRounding = 1e-9;
inline double on_upper_side(const Robot& robot, int j, double angle) {
  if (angle < -kPi + kWrapRounding && robot.limits().upper[j] >= kPi - kWrapRounding) return angle + kTwoPi;
  return angle;
}

// Whether joint j's limits span a full turn: its angles then compare modulo 2 pi. Limits that
// exceed a turn by less than kFullTurnExcess (a URDF's +-3.1416 for +-pi) do not: such a joint
// cannot pass its +-pi seam (a hair beyond it leaves the limits, and the executable check's walk
// refuses the 2 pi step), so an edge across the seam would only be refused path after path.
constexpr double kFullTurnExcess = 1e-3;  // rad
inline bool full_turn(const Robot& robot, int j) {
  return robot.limits().upper[j] - robot.limits().lower[j] >= kTwoPi + kFullTurnExcess;
}

}  // namespace bezga::roadmap
