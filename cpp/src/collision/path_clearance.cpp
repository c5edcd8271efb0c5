// The smallest capsule clearance along a path (path_clearance.hpp).
#include "bezga/collision/path_clearance.hpp"

#include <algorithm>
#include <tuple>

#include "collision/measured_along.hpp"
#include "collision/mesh_bvh.hpp"

namespace bezga {

PathClearance point_path_clearance(const Eigen::Ref<const Points>& points, const Cell& cell) {
  const int n = static_cast<int>(points.rows());
  PathClearance out;
  out.lower.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  if (cell.empty()) return out;
  std::vector<std::pair<double, int>> order(static_cast<std::size_t>(n));  // (bound, point)
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points.row(i).transpose();
    out.lower[i] = cell.point_bound(p.data()) - kMeshBoundSlack;
    order[i] = {out.lower[i], i};
  }
  std::sort(order.begin(), order.end());
  for (const auto& [bound, i] : order) {
    if (out.index >= 0 && bound > out.clearance) break;
    const CellClearance c = cell.point_distance(points.row(i).transpose(), out.clearance);
    ++out.exact_queries;
    if (c.shape >= 0 &&
        (out.index < 0 || c.clearance < out.clearance || (c.clearance == out.clearance && i < out.index)))
      out.clearance = c.clearance, out.index = i, out.box = c.shape;
  }
  if (out.index >= 0) out.lower[out.index] = out.clearance;
  return out;
}

PathClearance capsule_path_clearance(const std::vector<ArmCapsules>& samples, const std::vector<Box>& boxes,
                                     const Cell* cell) {
  if (cell && cell->empty()) cell = nullptr;
  const int n = static_cast<int>(samples.size());
  PathClearance out;
  out.lower.assign(samples.size(), std::numeric_limits<double>::infinity());
  // The order of measuring every pair in turn: the clearance, the sample, the boxes before the
  // cell, the capsule.
  struct Best {
    double d = std::numeric_limits<double>::infinity();
    int sample = -1, group = 0, capsule = 0, link = -1, box = -1;
    bool beaten_by(double d2, int sample2, int group2, int capsule2) const {
      return sample < 0 || std::tie(d2, sample2, group2, capsule2) < std::tie(d, sample, group, capsule);
    }
  } best;
  if (!boxes.empty())
    for (int i = 0; i < n; ++i) {
      const ArmClearance c = arm_clearance_fcl(samples[i], boxes);
      out.lower[i] = c.clearance;
      if (c.box >= 0 && best.beaten_by(c.clearance, i, 0, 0)) best = Best{c.clearance, i, 0, 0, c.link, c.box};
    }
  if (cell) {
    struct Pair {
      double bound;
      int sample, capsule;
    };
    std::vector<Pair> pairs;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < samples[i].count; ++k) {
        // Ordered and left out by the tighter of the field's and the planes' bounds; the profile
        // keeps the field's.
        const double bound = cell->capsule_bound(samples[i].capsule[k]);
        pairs.push_back(Pair{std::max(bound, cell->capsule_plane_bound(samples[i].capsule[k])), i, k});
        out.lower[i] = std::min(out.lower[i], bound - kMeshBoundSlack);
      }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
      return std::tie(a.bound, a.sample, a.capsule) < std::tie(b.bound, b.sample, b.capsule);
    });
    const int shape_base = static_cast<int>(boxes.size());
    std::vector<MeasuredAlong> measured(kMaxArmCapsules, MeasuredAlong(n));  // per capsule index
    for (const Pair& p : pairs) {
      if (best.sample >= 0 && p.bound - kMeshBoundSlack > best.d) break;
      const Capsule& capsule = samples[p.sample].capsule[p.capsule];
      // A measured neighbour's clearance less how far the capsule moved (its ends move most).
      const double near = measured[p.capsule].bound(p.sample, [&](int i) {
        const Capsule& other = samples[i].capsule[p.capsule];
        if (other.link != capsule.link || other.radius != capsule.radius)
          return std::numeric_limits<double>::infinity();
        return std::max((other.a - capsule.a).norm(), (other.b - capsule.b).norm());
      });
      if (near - kMeshBoundSlack > best.d) continue;
      const double at_most = best.d;
      const CellClearance c = cell->capsule_clearance(capsule, at_most);
      ++out.exact_queries;
      measured[p.capsule].record(p.sample, c.shape >= 0 ? c.clearance : at_most);
      if (c.shape >= 0 && best.beaten_by(c.clearance, p.sample, 1, p.capsule))
        best = Best{c.clearance, p.sample, 1, p.capsule, c.link, shape_base + c.shape};
    }
  }
  if (best.sample < 0) return out;
  out.clearance = best.d, out.index = best.sample, out.link = best.link, out.box = best.box;
  out.lower[best.sample] = best.d;
  return out;
}

}  // namespace bezga
