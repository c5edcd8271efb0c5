#include "bezga/collision/obstacles.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "bezga/core/error.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

constexpr const char* kAxis[3] = {"x", "y", "z"};

// One FCL query set-up per box: the box centred at its middle, and the zero-radius sphere.
struct FclProbe {
  fcl::Boxd box;
  fcl::Sphered point{0.0};
  fcl::Transform3d box_pose = fcl::Transform3d::Identity();
  fcl::DistanceRequestd request;

  explicit FclProbe(const Box& b) : box(b.max - b.min) { box_pose.translation() = 0.5 * (b.min + b.max); }

  double distance(const Eigen::Vector3d& p) const {
    fcl::Transform3d point_pose = fcl::Transform3d::Identity();
    point_pose.translation() = p;
    fcl::DistanceResultd result;
    const double d = fcl::distance(&box, box_pose, &point, point_pose, request, result);
    // FCL returns -1 for a zero-radius sphere inside or on the surface of the box.
    return d > 0 ? d : 0.0;
  }
};

}  // namespace

void validate(const Box& box, const std::string& what) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(box.min[a]))
      throw_invalid(what, ": ", kAxis[a], " min must be finite, got ", detail::shortest(box.min[a]));
    if (!std::isfinite(box.max[a]))
      throw_invalid(what, ": ", kAxis[a], " max must be finite, got ", detail::shortest(box.max[a]));
    for (const auto& [end, value] : {std::pair<const char*, double>{"min", box.min[a]}, {"max", box.max[a]}})
      if (std::abs(value) > kMaxObstacleCoordinate)
        throw_invalid(what, ": ", kAxis[a], " ", end, " must be at most ", detail::shortest(kMaxObstacleCoordinate),
                      " m in magnitude, got ", detail::shortest(value));
  }
  for (int a = 0; a < 3; ++a)
    if (box.min[a] > box.max[a])
      throw_invalid(what, ": ", kAxis[a], " min ", detail::shortest(box.min[a]), " is above max ",
                    detail::shortest(box.max[a]));
}

double point_box_distance(const Box& box, const Eigen::Vector3d& p) noexcept {
  return std::sqrt(squared_point_box_distance(box, p.data()));
}

double point_box_distance_fcl(const Box& box, const Eigen::Vector3d& p) { return FclProbe(box).distance(p); }

bool within_distance(const Box& box, const Eigen::Vector3d& p, double delta) noexcept {
  const double limit = delta + kNearTolerance;
  return squared_point_box_distance(box, p.data()) <= limit * limit;
}

ObstacleSet::ObstacleSet(std::vector<Box> boxes, double safe_distance)
    : boxes_(std::move(boxes)), safe_distance_(safe_distance) {
  for (std::size_t i = 0; i < boxes_.size(); ++i) validate(boxes_[i], detail::concat("scenario.obstacles[", i, "]"));
  if (!std::isfinite(safe_distance) || safe_distance < 0)
    throw_invalid("scenario.safe_distance must be finite and at least 0, got ", detail::shortest(safe_distance));
  const double limit = safe_distance + kNearTolerance;
  threshold2_ = limit * limit;
}

std::size_t ObstacleSet::near_mask(const double* points, std::size_t n, std::uint8_t* near) const noexcept {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = points + 3 * i;
    std::uint8_t hit = 0;
    for (const Box& b : boxes_)
      if (squared_point_box_distance(b, p) <= threshold2_) {
        hit = 1;
        break;
      }
    near[i] = hit;
    count += hit;
  }
  return count;
}

std::vector<double> ObstacleSet::min_clearance(const double* points, std::size_t n) const {
  std::vector<double> out;
  out.reserve(boxes_.size());
  for (const Box& b : boxes_) {
    const FclProbe probe(b);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n && best > 0; ++i)
      best = std::min(best, probe.distance(Eigen::Map<const Eigen::Vector3d>(points + 3 * i)));
    out.push_back(best);
  }
  return out;
}

}  // namespace bezga
