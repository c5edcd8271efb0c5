// The pieces of the arm no path of a scenario can keep the safe distance from its obstacles
// (roadmap.hpp, static_pieces and pinned_pieces): its boxes and its cell's shapes.
#include <algorithm>
#include <limits>
#include <optional>
#include <utility>

#include "bezga/collision/capsules.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/mesh_distance.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"
#include "planning/roadmap/steps.hpp"
#include "planning/roadmap/verdict.hpp"

namespace bezga {
namespace {

// Two unrelated configurations: a piece that is the same at both moves with no joint.
Vector6d some_configuration() {
  Vector6d q;
  q << 1.1, -0.7, 0.9, 1.3, -0.6, 2.1;
  return q;
}

// One warning per link, from the tightest of its pinned pieces.
std::vector<std::string> pin_warnings(const roadmap::ObstacleNames& obstacles, const ArmCapsules& pieces,
                                      const std::array<roadmap::Pin, 2 * kJoints>& pins, double delta) {
  std::vector<std::string> out;
  for (int link = 0; link < kJoints; ++link) {
    const roadmap::Pin* tightest = nullptr;
    for (int c = 0; c < pieces.count; ++c)
      if (pieces.capsule[c].link == link && pins[c].box >= 0 && (!tightest || pins[c].clearance < tightest->clearance))
        tightest = &pins[c];
    if (tightest) out.push_back(roadmap::pin_warning(link, *tightest, delta, obstacles));
  }
  return out;
}

// A fixed piece (or its fixed end) against the cell's shapes: pinned when its exact clearance
// (FCL) is below delta, measured only where the field's bound is below delta (the bound is never
// above it); the clearance said is the exact one, the obstacle index counts the boxes first.
std::optional<roadmap::Pin> cell_pin(const Cell& cell, const Capsule& piece, bool fixed_a, bool fixed_b, double delta,
                                     int box_count) {
  const bool whole = fixed_a && fixed_b;
  const Eigen::Vector3d& end = fixed_a ? piece.a : piece.b;
  const double bound = whole ? cell.segment_bound(piece.a, piece.b, delta + piece.radius) - piece.radius
                             : cell.point_bound(end.data()) - piece.radius;
  if (!(bound < delta)) return std::nullopt;
  CellClearance exact;
  if (whole) {
    exact = cell.capsule_clearance(piece, delta);
  } else {
    exact = cell.point_distance(end, delta + piece.radius);
    exact.clearance -= piece.radius;
  }
  if (exact.shape < 0 || !(exact.clearance < delta)) return std::nullopt;
  return roadmap::Pin{box_count + exact.shape, exact.clearance,
                      whole ? roadmap::PinPlace::whole_piece : roadmap::PinPlace::base_axis_end};
}

// The pieces with an end no joint moves within delta of an obstacle: `piece` marks them, and the
// result says why for each.
std::array<roadmap::Pin, 2 * kJoints> static_pins(const Robot& robot, const Scenario& scenario,
                                                  std::array<bool, 2 * kJoints>& piece) {
  const std::vector<Box>& boxes = scenario.obstacles;
  const ArmCapsules c0 = arm_capsules(robot, Vector6d::Zero()), c1 = arm_capsules(robot, some_configuration());
  std::array<roadmap::Pin, 2 * kJoints> pins{};
  for (int c = 0; c < c0.count; ++c) {
    const Capsule &x = c0.capsule[c], &y = c1.capsule[c];
    const bool fixed_a = (x.a - y.a).norm() < 1e-12, fixed_b = (x.b - y.b).norm() < 1e-12;
    for (std::size_t k = 0; k < boxes.size() && !piece[c]; ++k) {
      double d = std::numeric_limits<double>::infinity();
      if (fixed_a && fixed_b)
        d = segment_box_distance(boxes[k], x.a, x.b) - x.radius;
      else if (fixed_a)
        d = point_box_distance(boxes[k], x.a) - x.radius;
      else if (fixed_b)
        d = point_box_distance(boxes[k], x.b) - x.radius;
      if (d < scenario.safe_distance) {
        piece[c] = true;
        pins[c] = roadmap::Pin{static_cast<int>(k), d,
                               fixed_a && fixed_b ? roadmap::PinPlace::whole_piece : roadmap::PinPlace::base_axis_end};
      }
    }
    if (piece[c] || !(fixed_a || fixed_b) || !scenario.cell || scenario.cell->empty()) continue;
    if (const auto pin =
            cell_pin(*scenario.cell, x, fixed_a, fixed_b, scenario.safe_distance, static_cast<int>(boxes.size()))) {
      piece[c] = true;
      pins[c] = *pin;
    }
  }
  return pins;
}

// A piece's clearance from the cell's shapes and the nearest one (boxes.size() + its index), the
// exact one (FCL; below 0 by its depth on contact) whenever it is at most delta; a piece that
// clears delta (by the field's bound, or as the exact query finds nothing within delta) gets a
// value not below delta, which decides nothing (it is not a contact either way).
std::pair<double, int> cell_contact(const Cell& cell, const Capsule& piece, double delta, int box_count) {
  const double bound = cell.segment_bound(piece.a, piece.b, delta + piece.radius) - piece.radius;
  if (bound >= delta) return {bound, -1};
  const CellClearance exact = cell.capsule_clearance(piece, delta);
  if (exact.shape < 0) return {delta, -1};
  return {exact.clearance, box_count + exact.shape};
}

// A piece of a link with its own mesh (link 6: or the tool's) that its fitted capsules bring within
// delta on every branch: measured again as the mesh (exact, FCL), on each branch, so that a contact
// is claimed only where the mesh itself comes within delta (the capsules contain the mesh and may
// come nearer than it).
void remeasure_meshes(const Robot& robot, const Scenario& scenario, const IkSolution& ik, const ArmCapsules& pieces,
                      std::array<double, 2 * kJoints>& best, std::array<int, 2 * kJoints>& which) {
  const ArmMeshModel meshes(robot);
  if (!meshes.has_any_mesh()) return;
  const Cell* cell = scenario.cell && !scenario.cell->empty() ? scenario.cell.get() : nullptr;
  for (int c = 0; c < pieces.count; ++c) {
    const int link = pieces.capsule[c].link;
    const bool tool = link == kJoints - 1 && meshes.has_mesh(kToolPart);
    if (!(best[c] < scenario.safe_distance) || !(meshes.has_mesh(link) || tool)) continue;
    std::array<bool, kArmParts> skip;
    skip.fill(true);
    skip[link] = false;
    if (tool) skip[kToolPart] = false;
    best[c] = -std::numeric_limits<double>::infinity();
    for (int b = 0; b < kBranches; ++b) {
      if (!ik.valid[b]) continue;
      const ArmClearance exact = meshes.clearance(ik.q[b], scenario.obstacles, cell, skip);
      if (exact.clearance > best[c]) best[c] = exact.clearance, which[c] = exact.box;
    }
  }
}

// At end e: each moving piece, not pinned, within delta of an obstacle (a box or a shape of the
// cell) on every valid branch, into out.end_contacts (one per link: its tightest piece).
void add_end_contacts(const Robot& robot, const Scenario& scenario, const Eigen::Matrix3d& rotation, int e,
                      const ArmCapsules& pieces, PinnedPieces& out) {
  const std::vector<Box>& boxes = scenario.obstacles;
  const Cell* cell = scenario.cell && !scenario.cell->empty() ? scenario.cell.get() : nullptr;
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  pose.topRightCorner<3, 1>() = e == 0 ? scenario.start : scenario.goal;
  const IkSolution ik = solve_ik(robot, pose);
  std::array<double, 2 * kJoints> best;  // per piece: its clearance on the branch that keeps it farthest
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
        const double d = segment_box_distance(boxes[k], caps.capsule[c].a, caps.capsule[c].b) - caps.capsule[c].radius;
        if (d < worst) worst = d, box = static_cast<int>(k);
      }
      if (cell) {  // ties go to the boxes
        const auto [d, shape] =
            cell_contact(*cell, caps.capsule[c], scenario.safe_distance, static_cast<int>(boxes.size()));
        if (d < worst) worst = d, box = shape;
      }
      if (worst > best[c]) best[c] = worst, which[c] = box;
    }
  }
  if (!any) return;
  remeasure_meshes(robot, scenario, ik, pieces, best, which);
  for (int c = 0; c < pieces.count; ++c) {
    if (out.piece[c] || !(best[c] < scenario.safe_distance)) continue;
    const int link = pieces.capsule[c].link;
    auto same = std::find_if(out.end_contacts.begin(), out.end_contacts.end(),
                             [&](const EndContact& x) { return x.end == e && x.link == link; });
    if (same == out.end_contacts.end())
      out.end_contacts.push_back(EndContact{e, link, which[c], best[c]});
    else if (best[c] < same->clearance)
      *same = EndContact{e, link, which[c], best[c]};
  }
}

}  // namespace

std::array<bool, 2 * kJoints> static_pieces(const Robot& robot) {
  const ArmCapsules a = arm_capsules(robot, Vector6d::Zero()), b = arm_capsules(robot, some_configuration());
  std::array<bool, 2 * kJoints> out{};
  for (int c = 0; c < a.count; ++c)
    out[c] = (a.capsule[c].a - b.capsule[c].a).norm() < 1e-12 && (a.capsule[c].b - b.capsule[c].b).norm() < 1e-12;
  return out;
}

PinnedPieces pinned_pieces(const Robot& robot, const Scenario& scenario) {
  return roadmap::pinned_pieces_at(robot, scenario, tool_rotation(scenario));
}

PinnedPieces roadmap::pinned_pieces_at(const Robot& robot, const Scenario& scenario, const Eigen::Matrix3d& rotation) {
  PinnedPieces out;
  if (!has_obstacles(scenario)) return out;
  const ArmCapsules pieces = arm_capsules(robot, Vector6d::Zero());
  const std::array<roadmap::Pin, 2 * kJoints> pins = static_pins(robot, scenario, out.piece);
  for (int e = 0; e < 2; ++e) add_end_contacts(robot, scenario, rotation, e, pieces, out);
  out.warnings = pin_warnings(scenario, pieces, pins, scenario.safe_distance);
  return out;
}

}  // namespace bezga
