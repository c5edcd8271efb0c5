// One query's graph over the roadmap's grid (query.hpp): the end nodes, the lazy obstacle pass
// and the A* search per arm configuration.
#include <algorithm>
#include <cmath>
#include <queue>

#include "planning/roadmap/joint_angles.hpp"
#include "planning/roadmap/query.hpp"

namespace bezga::roadmap {
namespace {

constexpr double kJointWeight = 0.02;  // m per rad in the edge cost

}  // namespace

Query::Query(const RoadmapGrid& grid, const Robot& robot, const Scenario& scenario,
             const std::array<bool, 2 * kJoints>& pinned, bool joint6_free)
    : grid_(grid),
      robot_(robot),
      boxes_(scenario.obstacles),
      cell_(scenario.cell && !scenario.cell->empty() ? scenario.cell.get() : nullptr),
      delta_(scenario.safe_distance),
      model_(robot),
      static_(pinned),
      fixed_(static_pieces(robot)),
      points_(scenario.points),
      joint6_free_(joint6_free),
      n_(grid.id_count()),
      page_of_block_(grid.block_count(), -1) {
  for (int j = 0; j < kJoints; ++j) full_turn_[j] = full_turn(robot, j);
  if (joint6_free_) full_turn_[kJoints - 1] = true;  // no band of joint 6 to blame: it turns with the tool
  set_end(0, scenario.start);
  set_end(1, scenario.goal);
}

void Query::set_end(int e, const Eigen::Vector3d& p) {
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
  int* lo = block_lo_[e].data();
  for (int a = 0; a < 3; ++a) lo[a] = static_cast<int>(std::floor(u[a])) - 1;
  for (int k = lo[2]; k < lo[2] + 4; ++k)
    for (int j = lo[1]; j < lo[1] + 4; ++j)
      for (int i = lo[0]; i < lo[0] + 4; ++i) {
        if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) continue;
        block_[e].push_back(grid_.point_id(i, j, k));
      }
}

Query::NodeState& Query::state(std::size_t id) {
  if (is_end(id)) return end_state_[id - n_ * 8];
  return point_states(id / 8)[id % 8];
}

Query::NodeState* Query::point_states(std::size_t p) {
  std::int32_t& page = page_of_block_[grid_.block_of(p)];
  if (page < 0) {
    page = static_cast<std::int32_t>(pages_.size());
    pages_.push_back(std::make_unique<NodeState[]>(kPageNodes));
  }
  return &pages_[static_cast<std::size_t>(page)][page_slot(p * 8)];
}

const Query::NodeState* Query::find_state(std::size_t id) const {
  if (is_end(id)) return &end_state_[id - n_ * 8];
  const std::int32_t page = page_of_block_[grid_.block_of(id / 8)];
  return page < 0 ? nullptr : &pages_[static_cast<std::size_t>(page)][page_slot(id)];
}

int Query::blocker(std::size_t id) const {
  const NodeState* s = find_state(id);
  return s ? s->blocker : -1;
}

Vector6d Query::angles_d(std::size_t id) const {
  if (is_end(id)) return end_ik_[(id - n_ * 8) / 8].q[id % 8];
  Vector6d q;
  for (int j = 0; j < kJoints; ++j) q[j] = angles(id)[j];
  return q;
}

Clearance Query::clearance_of(const Vector6d& q, const Eigen::Vector3d& tool) const {
  if (no_obstacles()) return Clearance{};
  return pieces_clearance(q, &tool, static_);
}

Clearance Query::exact_clearance_of(const Vector6d& q, const Eigen::Vector3d& tool) const {
  if (no_obstacles()) return Clearance{};
  return pieces_clearance(q, &tool, static_, true);
}

Clearance Query::left_out_clearance(const Vector6d& q) const {
  std::array<bool, 2 * kJoints> skip;
  for (int c = 0; c < 2 * kJoints; ++c) skip[c] = !static_[c] || fixed_[c];
  if (no_obstacles()) return Clearance{};
  return pieces_clearance(q, nullptr, skip);
}

std::vector<int> Query::left_out_links() const {
  std::vector<int> links;
  const ArmCapsules caps = model_.at(Vector6d::Zero());
  for (int c = 0; c < caps.count; ++c)
    if (static_[c] && !fixed_[c] && std::find(links.begin(), links.end(), caps.capsule[c].link) == links.end())
      links.push_back(caps.capsule[c].link);
  return links;
}

Clearance Query::pieces_clearance(const Vector6d& q, const Eigen::Vector3d* tool,
                                  const std::array<bool, 2 * kJoints>& skip, bool exact_cell) const {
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
  if (cell_ && exact_cell) {  // FCL on the pieces kept and the tool point (ties go to the boxes)
    ArmCapsules kept;
    for (int c = 0; c < caps.count; ++c)
      if (!skip[c]) kept.capsule[kept.count++] = caps.capsule[c];
    // Each from the best so far: what is found is what measuring from no bound finds.
    const CellClearance pieces = cell_->arm_clearance_exact(kept, best.value);
    if (pieces.shape >= 0 && pieces.clearance < best.value)
      best = Clearance{pieces.clearance, pieces.link, static_cast<int>(boxes_.size()) + pieces.shape};
    if (tool) {
      const CellClearance t = cell_->point_distance(*tool, best.value);
      if (t.shape >= 0 && t.clearance < best.value)
        best = Clearance{t.clearance, -1, static_cast<int>(boxes_.size()) + t.shape};
    }
  } else if (cell_) {  // the conservative bound from the cell's field (cell.hpp)
    const CellClearance c = cell_->arm_clearance_bound(caps, tool, &skip, best.value);
    if (c.clearance < best.value && c.shape >= 0)
      best = Clearance{c.clearance, c.link, static_cast<int>(boxes_.size()) + c.shape};
  }
  return best;
}

float Query::clearance(std::size_t id) {
  NodeState& s = state(id);
  if (std::isnan(s.clear)) {
    const bool exact = is_end(id);
    const Clearance x =
        exact ? exact_clearance_of(angles_d(id), position(id)) : clearance_of(angles_d(id), position(id));
    s.clear = static_cast<float>(std::max(x.value, -1e30));
    s.blocker = static_cast<std::int16_t>(x.box);
    s.exact = exact;
  }
  return s.clear;
}

bool Query::bounded(std::size_t id) const {
  const NodeState* s = find_state(id);
  return cell_ && s && !std::isnan(s->clear) && !s->exact && s->blocker >= static_cast<int>(boxes_.size());
}

float Query::measure_exactly(std::size_t id) {
  NodeState& s = state(id);
  if (!s.exact) {
    const Clearance x = exact_clearance_of(angles_d(id), position(id));
    s.clear = static_cast<float>(std::max(x.value, -1e30));
    s.blocker = static_cast<std::int16_t>(x.box);
    s.exact = 1;
  }
  return s.clear;
}

bool Query::open(std::size_t id, Tier tier) {
  if (tier == Tier::no_obstacles || no_obstacles()) return true;
  const float c = clearance(id);
  return tier == Tier::safe_distance ? c >= delta_ - 1e-9 : c > 0;
}

double Query::joint_step(const float* qa, const float* qb, double limit) const {
  double s = 0;
  for (int j = 0; j < compared_joints(); ++j) {
    double d = static_cast<double>(qb[j]) - qa[j];
    // Within half a turn the remainder is d itself: the call is left for the steps beyond it.
    if (full_turn_[j] && !(std::abs(d) <= kPi)) d = std::remainder(d, kTwoPi);
    if (!(std::abs(d) <= limit)) return -1;
    s += d * d;
  }
  return std::sqrt(s);
}

template <class F>
void Query::neighbour_points(std::size_t id, F&& f) const {
  if (is_end(id)) {
    for (std::size_t p : block_[(id - n_ * 8) / 8]) f(p);
    return;
  }
  const std::size_t p = id / 8;
  const int nx = grid_.nx(), ny = grid_.ny(), nz = grid_.nz();
  const int i = grid_.i_of(p), j = grid_.j_of(p), k = grid_.k_of(p);
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (!di && !dj && !dk) continue;
        const int a = i + di, b = j + dj, c = k + dk;
        if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
        f(grid_.point_id(a, b, c));
      }
  for (int e = 0; e < 2; ++e)
    if (i >= block_lo_[e][0] && i < block_lo_[e][0] + 4 && j >= block_lo_[e][1] && j < block_lo_[e][1] + 4 &&
        k >= block_lo_[e][2] && k < block_lo_[e][2] + 4)
      f(n_ + e);
}

void Query::reset_touched() {
  for (std::size_t id : touched_) {
    NodeState& s = state(id);
    s.g = std::numeric_limits<float>::infinity(), s.parent = -1, s.closed = 0;
  }
  touched_.clear();
}

// Both this and search expand a node's neighbours under the same rules (valid, not closed, the
// joint step within rate per metre): a search that does not reach B expands every node its A's
// nodes reach under them, whatever the order, so the flood fill here closes the same nodes.
bool Query::reaches_b_without_obstacles(Found& f, int k, double rate) {
  reset_touched();
  const auto close = [&](std::size_t id) {
    NodeState& s = state(id);
    if (std::isinf(s.g) && s.parent < 0 && !s.closed) touched_.push_back(id);
    s.closed = 1;
  };
  for (std::size_t id : f.closed) close(id);
  std::vector<std::size_t> stack(f.refused);
  for (int b = 2 * k; b < 2 * k + 2; ++b)
    if (valid(end_node(0, b))) stack.push_back(end_node(0, b));
  while (!stack.empty()) {
    const std::size_t id = stack.back();
    stack.pop_back();
    if (state(id).closed) continue;
    close(id);
    f.closed.push_back(id);
    ++f.expanded;
    if (is_end(id) && (id - n_ * 8) / 8 == 1) return true;
    const Eigen::Vector3d here = position(id);
    const float* here_angles = angles(id);
    const int b = branch(id);
    neighbour_points(id, [&](std::size_t p) {
      const bool end = p >= n_;
      const double length = ((end ? end_[p - n_] : grid_.position(p)) - here).norm();
      for (int c : {b, b ^ 1}) {
        const std::size_t next = end ? end_node(static_cast<int>(p - n_), c) : p * 8 + c;
        const float* next_angles = valid_angles(next);
        if (!next_angles || state(next).closed) continue;
        if (joint_step(here_angles, next_angles, rate * std::max(length, 1e-9)) >= 0) stack.push_back(next);
      }
    });
  }
  return false;
}

Found Query::search(int k, Tier tier, double rate, const Banned& banned, bool keep_closed) {
  Found out;
  reset_touched();
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  const Eigen::Vector3d goal = end_[1];
  const auto touch = [&](std::size_t id, NodeState& s, float g, std::int64_t parent) {
    if (std::isinf(s.g) && s.parent < 0 && !s.closed) touched_.push_back(id);
    s.g = g;
    s.parent = parent;
    heap.push({g + (position(id) - goal).norm(), id});
  };
  for (int b = 2 * k; b < 2 * k + 2; ++b) {
    const std::size_t a = end_node(0, b);
    if (!valid(a)) continue;
    if (open(a, tier))
      touch(a, state(a), 0.0f, -1);
    else
      ++out.closed_by_obstacles;
  }
  // The nodes refused on the cell's field bound, each with the parent and cost it was offered.
  struct Offer {
    std::size_t node;
    std::size_t parent;
    float g;
  };
  std::vector<Offer> offers;
  // The heap ran empty: measure the offered nodes exactly and admit those that pass the tier.
  const auto admit_measured = [&] {
    bool admitted = false;
    for (const Offer& o : offers) {
      measure_exactly(o.node);
      NodeState& s = state(o.node);
      if (s.closed || !open(o.node, tier) || !(o.g < s.g)) continue;
      touch(o.node, s, o.g, static_cast<std::int64_t>(o.parent));
      admitted = true;
    }
    offers.clear();
    return admitted;
  };
  while (!heap.empty() || (!offers.empty() && admit_measured())) {
    const auto [f, id] = heap.top();
    heap.pop();
    NodeState& here_state = state(id);
    if (here_state.closed) continue;
    here_state.closed = 1;
    ++out.expanded;
    if (keep_closed) out.closed.push_back(id);
    if (is_end(id) && (id - n_ * 8) / 8 == 1) {  // B reached
      for (std::int64_t x = static_cast<std::int64_t>(id); x >= 0; x = state(static_cast<std::size_t>(x)).parent)
        out.nodes.push_back(static_cast<std::size_t>(x));
      std::reverse(out.nodes.begin(), out.nodes.end());
      out.cost = here_state.g;
      return out;
    }
    const float g_here = here_state.g;
    const Eigen::Vector3d here = position(id);
    const float* here_angles = angles(id);
    const int b = branch(id);
    neighbour_points(id, [&](std::size_t p) {
      const bool end = p >= n_;
      const Eigen::Vector3d there = end ? end_[p - n_] : grid_.position(p);
      const double length = (there - here).norm();
      NodeState* states = nullptr;  // p's eight, looked up at its first valid branch
      for (int c : {b, b ^ 1}) {
        const std::size_t next = end ? end_node(static_cast<int>(p - n_), c) : p * 8 + c;
        const float* next_angles = valid_angles(next);
        if (!next_angles) continue;
        if (!states) states = end ? &end_state_[8 * (p - n_)] : point_states(p);
        NodeState& s = states[c];
        if (s.closed) continue;
        const double joints = joint_step(here_angles, next_angles, rate * std::max(length, 1e-9));
        if (joints < 0) continue;
        if (!banned.empty() && banned.count(edge_key(id, next))) continue;
        const double g = g_here + length + kJointWeight * joints;
        if (!open(next, tier)) {
          ++out.closed_by_obstacles;
          if (keep_closed) out.refused.push_back(next);
          if (bounded(next)) offers.push_back(Offer{next, id, static_cast<float>(g)});
          continue;
        }
        if (g < s.g) touch(next, s, static_cast<float>(g), static_cast<std::int64_t>(id));
      }
    });
  }
  // B not reached: every refused node was measured exactly; those admitted since are closed.
  const auto admitted = [&](std::size_t id) { return state(id).closed != 0; };
  out.refused.erase(std::remove_if(out.refused.begin(), out.refused.end(), admitted), out.refused.end());
  return out;
}

}  // namespace bezga::roadmap
