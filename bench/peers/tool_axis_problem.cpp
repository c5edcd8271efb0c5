#include "tool_axis_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"

namespace bezga_peer {
namespace {

// Two unit vectors perpendicular to `axis` and to each other.
std::pair<Eigen::Vector3d, Eigen::Vector3d> across(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u = axis.normalized();
  Eigen::Index smallest = 0;
  u.cwiseAbs().minCoeff(&smallest);
  const Eigen::Vector3d first = u.cross(Eigen::Vector3d::Unit(smallest)).normalized();
  return {first, u.cross(first)};
}

double* values_of(ompl::base::State* state) { return state->as<ompl::base::RealVectorStateSpace::StateType>()->values; }

}  // namespace

Eigen::Matrix3d turned_about_axis(const Eigen::Matrix3d& nominal, double psi) {
  return nominal * Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

ToolAxisConstraint::ToolAxisConstraint(const bezga::Robot& robot, const Eigen::Matrix3d& nominal)
    : ompl::base::Constraint(bezga::kJoints, 2), robot_(robot) {
  std::tie(across1_, across2_) = across(nominal.col(2));
}

void ToolAxisConstraint::function(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> out) const {
  const Eigen::Vector3d z = robot_.fk(bezga::Vector6d(q)).block<3, 1>(0, 2);
  out[0] = z.dot(across1_);
  out[1] = z.dot(across2_);
}

void ToolAxisConstraint::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> out) const {
  const bezga::Vector6d joints(q);
  const auto frames = robot_.frames(joints);
  const Eigen::Vector3d z = robot_.fk(joints).block<3, 1>(0, 2);
  for (int i = 0; i < bezga::kJoints; ++i) {
    const Eigen::Vector3d w = frames[i].block<3, 1>(0, 2) * robot_.signs()[i];
    const Eigen::Vector3d dz = w.cross(z);
    out(0, i) = dz.dot(across1_);
    out(1, i) = dz.dot(across2_);
  }
}

WorkspaceBox workspace_box(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double margin) {
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(margin);
  return {start.cwiseMin(goal) - grow, start.cwiseMax(goal) + grow};
}

ManifoldSampler::ManifoldSampler(const ompl::base::StateSpace* ambient, const bezga::Robot& robot,
                                 const Eigen::Matrix3d& nominal, const WorkspaceBox& box, int configuration,
                                 std::vector<bezga::Vector6d> ends, SamplerCounts& counts)
    : ompl::base::StateSampler(ambient),
      robot_(robot),
      nominal_(nominal),
      box_(box),
      configuration_(configuration),
      ends_(std::move(ends)),
      counts_(counts),
      ambient_(ambient->allocDefaultStateSampler()) {}

bool ManifoldSampler::draw_on_manifold(double* q) {
  const auto& limits = robot_.limits();
  for (int attempt = 0; attempt < kManifoldTries; ++attempt) {
    bezga::Pose pose = bezga::Pose::Identity();
    for (int a = 0; a < 3; ++a) pose(a, 3) = rng_.uniformReal(box_.min[a], box_.max[a]);
    pose.block<3, 3>(0, 0) = turned_about_axis(nominal_, rng_.uniformReal(-bezga::kPi, bezga::kPi));
    ++counts_.ik_tries;
    const bezga::IkSolution ik = bezga::solve_ik(robot_, pose);
    int valid[bezga::kBranches], count = 0;
    for (int b = 2 * configuration_; b < 2 * configuration_ + 2; ++b)
      if (ik.valid[b]) valid[count++] = b;
    if (count == 0) continue;
    const bezga::Vector6d& chosen = ik.q[valid[rng_.uniformInt(0, count - 1)]];
    const bool any = rng_.uniformInt(0, kAnyAlternativeOneIn - 1) == 0;
    const bezga::Vector6d& end = ends_[rng_.uniformInt(0, static_cast<int>(ends_.size()) - 1)];
    for (int j = 0; j < bezga::kJoints; ++j) {
      // The joint's 2*pi alternatives within its limits: lowest + turn * k, k = 0 .. alternatives - 1.
      const double tolerance = bezga::kLimitTolerance, turn = 2 * bezga::kPi;
      const double lowest = chosen[j] + turn * std::ceil((limits.lower[j] - tolerance - chosen[j]) / turn);
      int alternatives = 0;
      while (lowest + turn * alternatives <= limits.upper[j] + tolerance) ++alternatives;
      if (alternatives <= 1) {
        q[j] = chosen[j];
      } else if (any) {
        q[j] = lowest + turn * rng_.uniformInt(0, alternatives - 1);
      } else {
        const long nearest = std::lround((end[j] - lowest) / turn);
        q[j] = lowest + turn * std::clamp<long>(nearest, 0, alternatives - 1);
      }
    }
    return true;
  }
  return false;
}

void ManifoldSampler::sampleUniform(ompl::base::State* state) {
  ++counts_.draws;
  if (!draw_on_manifold(values_of(state))) {
    ++counts_.fallbacks;
    ambient_->sampleUniform(state);
  }
}

void ManifoldSampler::sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) {
  ambient_->sampleUniformNear(state, near, distance);
}

void ManifoldSampler::sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) {
  ambient_->sampleGaussian(state, mean, std_dev);
}

ToolAxisValidity::ToolAxisValidity(const bezga::Robot& robot, const bezga::Scenario& scenario)
    : robot_(robot),
      axis_(bezga::rpy_to_rotation(scenario.rpy[0], scenario.rpy[1], scenario.rpy[2]).col(2)),
      boxes_(scenario.obstacles),
      safe_distance_(scenario.safe_distance),
      min_wrist_margin_(scenario.min_wrist_margin),
      capsules_(robot) {
  const auto pinned = bezga::pinned_pieces(robot, scenario).piece;
  std::copy(pinned.begin(), pinned.end(), pinned_.begin());
}

double ToolAxisValidity::wrist_margin(const bezga::Vector6d& q) const {
  return std::abs(std::sin(robot_.signs()[4] * q[4] + robot_.dh().offset[4]));
}

bool ToolAxisValidity::valid(const bezga::Vector6d& q) const {
  ++checks_;
  const auto& limits = robot_.limits();
  for (int j = 0; j < bezga::kJoints; ++j)
    if (!(q[j] >= limits.lower[j] - bezga::kLimitTolerance && q[j] <= limits.upper[j] + bezga::kLimitTolerance))
      return false;
  const bezga::Pose tool = robot_.fk(q);
  if (tool.block<3, 1>(0, 2).dot(axis_) <= 0 || wrist_margin(q) < min_wrist_margin_) return false;
  if (configuration_ >= 0 && configuration_of(q) != configuration_) return false;
  for (const bezga::Box& box : boxes_)
    if (bezga::point_box_distance(box, tool.block<3, 1>(0, 3)) < safe_distance_) return false;
  return boxes_.empty() ||
         bezga::arm_clearance_capped(capsules_.at(q), boxes_, safe_distance_, pinned_) >= safe_distance_;
}

int ToolAxisValidity::configuration_of(const bezga::Vector6d& q) const {
  const bezga::IkSolution ik = bezga::solve_ik(robot_, robot_.fk(q));
  for (int b = 0; b < bezga::kBranches; ++b) {
    if (!ik.reachable[b]) continue;
    bool same = true;
    for (int j = 0; j < bezga::kJoints && same; ++j)
      same = std::abs(std::remainder(ik.q[b][j] - q[j], 2 * bezga::kPi)) < 1e-6;
    if (same) return b / 2;
  }
  return -1;
}

double ToolAxisValidity::clearance(const bezga::Vector6d& q) const {
  double smallest = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d point = robot_.fk(q).block<3, 1>(0, 3);
  for (const bezga::Box& box : boxes_) smallest = std::min(smallest, bezga::point_box_distance(box, point));
  const double infinite = std::numeric_limits<double>::infinity();
  return std::min(smallest, bezga::arm_clearance_capped(capsules_.at(q), boxes_, infinite, pinned_));
}

std::vector<bezga::Vector6d> end_configurations(const bezga::Robot& robot, const Eigen::Matrix3d& nominal,
                                                const Eigen::Vector3d& point, int rotations, int configuration,
                                                const ToolAxisValidity& validity) {
  std::vector<bezga::Vector6d> out;
  for (int k = 0; k < rotations; ++k) {
    bezga::Pose pose = bezga::Pose::Identity();
    pose.block<3, 3>(0, 0) = turned_about_axis(nominal, 2 * bezga::kPi * k / rotations);
    pose.block<3, 1>(0, 3) = point;
    const bezga::IkSolution ik = bezga::solve_ik(robot, pose);
    for (int b = 2 * configuration; b < 2 * configuration + 2; ++b)
      if (ik.valid[b] && validity.valid(ik.q[b])) out.push_back(ik.q[b]);
  }
  return out;
}

}  // namespace bezga_peer
