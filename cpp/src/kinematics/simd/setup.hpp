#pragma once
// The kernels' constants from a robot (setup.cpp).
#include <Eigen/Core>

#include "bezga/kinematics/redundant_arm.hpp"
#include "bezga/kinematics/robot.hpp"
#include "kernel_inputs.hpp"

namespace bezga::simd {

// Everything of solve_ik that depends on the robot, the rotation (when there is one for all
// points) and the reference (free angles at singularities, canonical angles; none = 0 in joint
// terms, i.e. theta = offset). rotation and reference are the canonical arm's (robot.hpp).
ValiditySetup make_setup(const Robot& robot, const Eigen::Matrix3d& rotation, const double* reference = nullptr);

// The constants of the arm-angle-at-psi kernel (arm_angle_psi_kernel.hpp) of an S-R-S arm.
ArmAnglePsiSetup make_arm_angle_psi_setup(const RedundantArm& arm);

// The D-H table, cosines and sines of the alphas and the joint signs, for the FK kernel.
FkSetup make_fk_setup(const Robot& robot);

}  // namespace bezga::simd
