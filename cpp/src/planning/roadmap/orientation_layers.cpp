// The roadmap over orientation layers (steps.hpp, plan_orientation_layers): a finite set of tool
// rotations, each with its own cached grid, and the edges between them. The layers are the slerp
// from R(rpy) to R(goal_rpy) at fractions k / K, and with a tilt tolerance the axis tilted in a
// cone sample at each. A node is (layer, node of that layer's query); an edge moves within a layer
// or enters a layer joined to it (a tilt's neighbours both ways, the next slerp fraction but never
// the one before: the orientation progresses with the path), under the same joint-rate rule.
#include <algorithm>
#include <cmath>
#include <memory>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "bezga/analysis/executable.hpp"
#include "bezga/geometry/composite.hpp"
#include "bezga/geometry/orientation.hpp"
#include "detail/number_format.hpp"
#include "planning/roadmap/clock.hpp"
#include "planning/roadmap/joint_angles.hpp"
#include "planning/roadmap/steps.hpp"

namespace bezga::roadmap {
namespace {

using detail::degrees;

constexpr double kLayerJointWeight = 0.02;    // m per rad in the edge cost, as the fixed roadmap's
constexpr double kLayerBandTolerance = 0.05;  // rad, as diagnose.cpp's separation
constexpr double kLayerLimitTouch = 0.15;     // rad, as diagnose.cpp's separation

// One layer's tool rotation: the slerp from R(rpy) to R(goal_rpy) at fraction tau, its z axis
// tilted by (tilt_x, tilt_y) (free_orientation, the rotation about the axis 0).
struct LayerAt {
  double tau = 0, tilt_x = 0, tilt_y = 0;
};

// The layers and which an edge may enter from each.
struct LayerSet {
  std::vector<LayerAt> at;
  std::vector<std::vector<int>> next;  // per layer: the other layers an edge from it may enter
  std::vector<int> starts, goals;      // the layers A's and B's nodes are in
  int slerp_steps = 0;                 // K: tau = k / K (0: the orientation does not change)
  int tilt_directions = 0;             // the cone's directions (0: no tilt)
};

// A node of the layered graph: layer * stride + the node's id in that layer's query.
using LayerNode = std::uint64_t;

// The tilt directions sampled on the cone, as Scenario's end check samples them (scenario.cpp).
constexpr int kLayerTiltDirections = 8;

// The layers of a scenario: K + 1 slerp fractions (K = 0 without goal_rpy), each with the nominal
// axis and, with a tilt tolerance, the axis tilted by half of it and by all of it in 8 directions.
// Within a fraction the cone's neighbours are joined both ways (the nominal axis with each half
// tilt, each half tilt with its full tilt and with the half tilts beside it, each full tilt with
// the full tilts beside it); from fraction k, an edge may enter fraction k + 1 at the same tilt or
// a neighbouring one, never k - 1.
LayerSet layer_set(const Scenario& scenario, double angle) {
  LayerSet set;
  const bool changing = !orientation_path(scenario).fixed();
  set.slerp_steps = changing ? std::max(1, static_cast<int>(std::ceil(angle / kRoadmapAngleStep - 1e-9))) : 0;
  const double tol = scenario.tilt_tolerance;
  set.tilt_directions = tol > 0 ? kLayerTiltDirections : 0;
  const int d = set.tilt_directions;
  const int tilts = 1 + 2 * d;
  std::vector<std::pair<double, double>> tilt(1, {0.0, 0.0});
  for (int scale = 1; scale <= 2 && d > 0; ++scale)
    for (int k = 0; k < d; ++k)
      tilt.push_back({0.5 * scale * tol * std::cos(k * kTwoPi / d), 0.5 * scale * tol * std::sin(k * kTwoPi / d)});
  std::vector<std::vector<int>> cone(static_cast<std::size_t>(tilts));
  const auto join = [&](int a, int b) { cone[a].push_back(b), cone[b].push_back(a); };
  for (int k = 0; k < d; ++k) {
    join(0, 1 + k);
    join(1 + k, 1 + d + k);
    join(1 + k, 1 + (k + 1) % d);
    join(1 + d + k, 1 + d + (k + 1) % d);
  }
  const int steps = set.slerp_steps;
  for (int k = 0; k <= steps; ++k)
    for (int t = 0; t < tilts; ++t) {
      set.at.push_back(LayerAt{steps > 0 ? static_cast<double>(k) / steps : 0.0, tilt[t].first, tilt[t].second});
      std::vector<int> next;
      for (int u : cone[t]) next.push_back(k * tilts + u);
      if (k < steps) {
        next.push_back((k + 1) * tilts + t);
        for (int u : cone[t]) next.push_back((k + 1) * tilts + u);
      }
      set.next.push_back(std::move(next));
      if (k == 0) set.starts.push_back(t);
      if (k == steps) set.goals.push_back(k * tilts + t);
    }
  return set;
}

// The layers and their queries.
class Layers {
 public:
  Layers(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options, double h, bool joint6_free,
         bool& cached, const std::array<bool, 2 * kJoints>& pinned)
      : r_a_(tool_rotation(scenario)),
        r_b_(goal_rotation(scenario)),
        q_a_(r_a_),
        q_b_(r_b_),
        joint6_free_(joint6_free) {
    angle_ = Eigen::AngleAxisd(r_a_.transpose() * r_b_).angle();
    set_ = layer_set(scenario, angle_);
    is_goal_.assign(set_.at.size(), false);
    for (int g : set_.goals) is_goal_[static_cast<std::size_t>(g)] = true;
    for (const LayerAt& at : set_.at) {
      bool was_cached = false;
      const Eigen::Matrix3d r = rotation(at);
      grids_.push_back(options.use_cache ? RoadmapGrid::get(robot, r, h, &was_cached)
                                         : std::make_shared<const RoadmapGrid>(robot, r, h));
      cached = cached && was_cached;
      queries_.push_back(std::make_unique<Query>(*grids_.back(), robot, scenario, pinned, joint6_free));
      stride_ = std::max(stride_, grids_.back()->id_count() * 8 + 16);
    }
    for (int k = 0; k < count(); ++k) {
      around_a_.push_back(block_around(k, scenario.start, 4));
      const std::vector<std::size_t> b = block_around(k, scenario.goal, 4);
      near_b_.emplace_back(b.begin(), b.end());
    }
    for (int j = 0; j < kJoints; ++j) full_turn_[j] = full_turn(robot, j);
  }

  int count() const { return static_cast<int>(set_.at.size()); }
  const LayerSet& set() const { return set_; }
  double angle() const { return angle_; }
  bool joint6_free() const { return joint6_free_; }
  const LayerAt& at(int k) const { return set_.at[static_cast<std::size_t>(k)]; }
  // The rotation at a (tau, tilt) between layers; a layer's own at tau 0 and 1 without tilt is
  // R(rpy) or R(goal_rpy) exactly.
  Eigen::Matrix3d rotation(const LayerAt& at) const {
    const Eigen::Matrix3d slerp = at.tau <= 0   ? r_a_
                                  : at.tau >= 1 ? r_b_
                                                : Eigen::Matrix3d(q_a_.slerp(at.tau, q_b_).toRotationMatrix());
    return free_orientation(slerp, 0, at.tilt_x, at.tilt_y);
  }
  Query& query(int k) { return *queries_[static_cast<std::size_t>(k)]; }
  const Query& query(int k) const { return *queries_[static_cast<std::size_t>(k)]; }
  const RoadmapGrid& grid(int k) const { return *grids_[static_cast<std::size_t>(k)]; }

  LayerNode node(int k, std::size_t id) const { return static_cast<LayerNode>(k) * stride_ + id; }
  int layer(LayerNode n) const { return static_cast<int>(n / stride_); }
  std::size_t id(LayerNode n) const { return static_cast<std::size_t>(n % stride_); }
  LayerNode a(int k, int b) const { return node(k, query(k).end_node(0, b)); }
  LayerNode b(int k, int b) const { return node(k, query(k).end_node(1, b)); }
  bool is_b(LayerNode n) const {
    const int k = layer(n);
    return is_goal_[static_cast<std::size_t>(k)] && id(n) == query(k).end_node(1, branch(n));
  }
  int branch(LayerNode n) const { return static_cast<int>(id(n) % 8); }
  Eigen::Vector3d position(LayerNode n) const { return query(layer(n)).position(id(n)); }
  const float* valid_angles(LayerNode n) const { return query(layer(n)).valid_angles(id(n)); }

  // The joint distance from qa to qb (a full turn's the shorter way; joint 6 left out when it is
  // free), -1 past `limit` on a joint.
  double joint_step(const float* qa, const float* qb, double limit) const {
    double s = 0;
    for (int j = 0; j < (joint6_free_ ? kJoints - 1 : kJoints); ++j) {
      double d = static_cast<double>(qb[j]) - qa[j];
      if (full_turn_[j] && !(std::abs(d) <= kPi)) d = std::remainder(d, kTwoPi);
      if (!(std::abs(d) <= limit)) return -1;
      s += d * d;
    }
    return std::sqrt(s);
  }

  // The neighbouring points of node n: f(layer, point id) for grid points, f(layer, -1) for B there.
  // A's: the 4 x 4 x 4 points around it in its layer and in each layer it may enter; a grid
  // point's: its 26 neighbours in its layer, and in each layer it may enter the point nearest it
  // and that point's 26 neighbours (a step there of length 0 moves no joint at a finite rate, so
  // the orientation changes only as the path moves); B where it is in the 4 x 4 x 4 points around B.
  template <class F>
  void neighbours(LayerNode n, F&& f) const {
    const int k = layer(n);
    const Query& q = query(k);
    const std::size_t i = id(n);
    const std::vector<int>& next = set_.next[static_cast<std::size_t>(k)];
    if (q.is_end(i)) {
      for (std::size_t p : around_a_[static_cast<std::size_t>(k)]) f(k, static_cast<std::int64_t>(p));
      for (int l : next)
        for (std::size_t p : around_a_[static_cast<std::size_t>(l)]) f(l, static_cast<std::int64_t>(p));
      return;
    }
    const RoadmapGrid& g = grid(k);
    const std::size_t p = i / 8;
    const int x = g.i_of(p), y = g.j_of(p), z = g.k_of(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const int u = x + dx, v = y + dy, w = z + dz;
          if (u < 0 || v < 0 || w < 0 || u >= g.nx() || v >= g.ny() || w >= g.nz()) continue;
          f(k, static_cast<std::int64_t>(g.point_id(u, v, w)));
        }
    if (!next.empty()) {
      const Eigen::Vector3d here = g.position(p);
      for (int l : next)
        for (std::size_t m : block_around(l, here, 3)) f(l, static_cast<std::int64_t>(m));
    }
    if (near_b_[static_cast<std::size_t>(k)].count(p)) {
      if (is_goal_[static_cast<std::size_t>(k)]) f(k, -1);
      for (int l : next)
        if (is_goal_[static_cast<std::size_t>(l)]) f(l, -1);
    }
  }

 private:
  // The grid points of layer k's side x side x side block around a world point: side 4 the
  // 4 x 4 x 4 around it, as the query's ends; side 3 the nearest point and its 26 neighbours.
  std::vector<std::size_t> block_around(int k, const Eigen::Vector3d& point, int side) const {
    const RoadmapGrid& g = grid(k);
    const Eigen::Vector3d u = (g.to_lattice(point) - g.origin()) / g.resolution();
    std::vector<std::size_t> out;
    int lo[3];
    for (int a = 0; a < 3; ++a)
      lo[a] = side == 4 ? static_cast<int>(std::floor(u[a])) - 1 : static_cast<int>(std::lround(u[a])) - 1;
    for (int z = lo[2]; z < lo[2] + side; ++z)
      for (int y = lo[1]; y < lo[1] + side; ++y)
        for (int x = lo[0]; x < lo[0] + side; ++x)
          if (x >= 0 && y >= 0 && z >= 0 && x < g.nx() && y < g.ny() && z < g.nz()) out.push_back(g.point_id(x, y, z));
    return out;
  }

  Eigen::Matrix3d r_a_, r_b_;
  Eigen::Quaterniond q_a_, q_b_;
  bool joint6_free_;
  double angle_ = 0;
  LayerSet set_;
  std::vector<bool> is_goal_;
  std::size_t stride_ = 0;
  std::vector<std::shared_ptr<const RoadmapGrid>> grids_;
  std::vector<std::unique_ptr<Query>> queries_;
  std::vector<std::vector<std::size_t>> around_a_;       // per layer: the points joined to A
  std::vector<std::unordered_set<std::size_t>> near_b_;  // per layer: the points joined to B
  std::array<bool, kJoints> full_turn_{};
};

// What one layered search found.
struct LayerFound {
  std::vector<LayerNode> nodes;  // A ... B, empty when B was not reached
  double cost = 0;
  long long expanded = 0;
  std::vector<LayerNode> closed, refused;  // with keep_closed
};

using LayerBanned = std::unordered_set<std::uint64_t>;
std::uint64_t layer_edge(LayerNode a, LayerNode b) { return a * 0x9E3779B97F4A7C15ULL ^ (b + (a << 7)); }

// A* over arm configuration k at this tier, as Query::search does within one layer (a node
// refused on a cell's field bound is measured exactly before the search gives up).
LayerFound search_layered(Layers& L, int k, Tier tier, double rate, const LayerBanned& banned, bool keep_closed) {
  struct State {
    float g = std::numeric_limits<float>::infinity();
    LayerNode parent = ~LayerNode{0};
    bool closed = false;
  };
  std::unordered_map<LayerNode, State> states;
  LayerFound out;
  using Item = std::pair<double, LayerNode>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  const Eigen::Vector3d goal = L.query(0).end_point(1);
  const auto open = [&](LayerNode n) { return L.query(L.layer(n)).open(L.id(n), tier); };
  const auto touch = [&](LayerNode n, float g, LayerNode parent) {
    State& s = states[n];
    s.g = g, s.parent = parent;
    heap.push({g + (L.position(n) - goal).norm(), n});
  };
  for (int l : L.set().starts)
    for (int b = 2 * k; b < 2 * k + 2; ++b)
      if (L.valid_angles(L.a(l, b)) && open(L.a(l, b))) touch(L.a(l, b), 0.0f, ~LayerNode{0});
  struct Offer {
    LayerNode node, parent;
    float g;
  };
  std::vector<Offer> offers;
  const auto admit_measured = [&] {
    bool admitted = false;
    for (const Offer& o : offers) {
      L.query(L.layer(o.node)).measure_exactly(L.id(o.node));
      State& s = states[o.node];
      if (s.closed || !open(o.node) || !(o.g < s.g)) continue;
      touch(o.node, o.g, o.parent);
      admitted = true;
    }
    offers.clear();
    return admitted;
  };
  while (!heap.empty() || (!offers.empty() && admit_measured())) {
    const LayerNode n = heap.top().second;
    heap.pop();
    State& here = states[n];
    if (here.closed) continue;
    here.closed = true;
    ++out.expanded;
    if (keep_closed) out.closed.push_back(n);
    if (L.is_b(n)) {
      for (LayerNode x = n; x != ~LayerNode{0}; x = states[x].parent) out.nodes.push_back(x);
      std::reverse(out.nodes.begin(), out.nodes.end());
      out.cost = here.g;
      return out;
    }
    const float g_here = here.g;
    const Eigen::Vector3d at = L.position(n);
    const float* angles = L.valid_angles(n);
    const int b = L.branch(n);
    L.neighbours(n, [&](int layer, std::int64_t p) {
      for (int c : {b, b ^ 1}) {
        const LayerNode next = p < 0 ? L.b(layer, c) : L.node(layer, static_cast<std::size_t>(p) * 8 + c);
        const float* next_angles = L.valid_angles(next);
        if (!next_angles) continue;
        const auto it = states.find(next);
        if (it != states.end() && it->second.closed) continue;
        const double length = (L.position(next) - at).norm();
        const double joints = L.joint_step(angles, next_angles, rate * std::max(length, 1e-9));
        if (joints < 0) continue;
        if (!banned.empty() && banned.count(layer_edge(n, next))) continue;
        const double g = g_here + length + kLayerJointWeight * joints;
        if (!open(next)) {
          if (keep_closed) out.refused.push_back(next);
          if (L.query(layer).bounded(L.id(next))) offers.push_back(Offer{next, n, static_cast<float>(g)});
          continue;
        }
        if (it == states.end() || g < it->second.g) touch(next, static_cast<float>(g), n);
      }
    });
  }
  const auto admitted = [&](LayerNode x) { return states[x].closed; };
  out.refused.erase(std::remove_if(out.refused.begin(), out.refused.end(), admitted), out.refused.end());
  return out;
}

// A layered path resampled by arc length for the check: its samples, the polyline edge of each
// and the rotation at each (its edge's layer parameters interpolated along the edge).
struct Resampled {
  ArcLengthSamples samples;
  std::vector<Eigen::Matrix3d> rotations;
};

Resampled resample_layered(const Layers& L, const std::vector<LayerNode>& nodes, int n) {
  Points polyline(static_cast<Eigen::Index>(nodes.size()), 3);
  for (std::size_t i = 0; i < nodes.size(); ++i) polyline.row(static_cast<Eigen::Index>(i)) = L.position(nodes[i]);
  Resampled r{arc_length_samples(polyline, n), {}};
  for (int i = 0; i < n; ++i) {
    const std::size_t e = static_cast<std::size_t>(r.samples.edge[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d a = polyline.row(static_cast<Eigen::Index>(e)),
                          b = polyline.row(static_cast<Eigen::Index>(e) + 1), p = r.samples.points.row(i);
    const double span = (b - a).norm();
    const double t = i == 0 ? 0.0 : i == n - 1 ? 1.0 : span > 0 ? std::clamp((p - a).norm() / span, 0.0, 1.0) : 0.0;
    const LayerAt& x = L.at(L.layer(nodes[e]));
    const LayerAt& y = L.at(L.layer(nodes[e + 1]));
    const LayerAt mix = t == 0   ? x
                        : t == 1 ? y
                                 : LayerAt{x.tau + t * (y.tau - x.tau), x.tilt_x + t * (y.tilt_x - x.tilt_x),
                                           x.tilt_y + t * (y.tilt_y - x.tilt_y)};
    r.rotations.push_back(L.rotation(mix));
  }
  return r;
}

// The executable check of a layered path (Query::check's, at the rotation of each sample); the
// walked joints into `walked` when it passes.
Check check_layered(Layers& L, const std::vector<LayerNode>& nodes, Tier tier, int n, JointPath* walked = nullptr) {
  Check out;
  const Resampled r = resample_layered(L, nodes, n);
  const Points& path = r.samples.points;
  out.length = r.samples.length;
  const OrientationPath orientation = OrientationPath::sampled(r.rotations);
  PathIk ik(n);
  const Robot& robot = L.grid(0).robot();
  solve_path_ik_batch(robot, path.data(), n, orientation, ik);
  JointPath angles(n, kJoints);
  const int b = L.branch(nodes[0]);
  int at = -1;
  bool started = true;
  if (L.joint6_free()) {
    at = walk_joint6_held(robot, ik, n, b, L.valid_angles(nodes[0])[kJoints - 1], default_max_joint_step(n), angles);
  } else {
    const BranchStretch s =
        walk_branch(robot, path.data(), n, orientation, ik, b, default_max_joint_step(n), angles.data(), 0, true);
    if (s.size() < n) at = s.first > 0 ? s.first : std::min(n - 1, s.last + 1);
    started = s.first >= 0;
  }
  if (at >= 0) {
    const int i0 = std::max(0, at - 1);
    out.broken_edge = r.samples.edge[static_cast<std::size_t>(at)];
    const std::size_t k0 = static_cast<std::size_t>(i0) * 8, k1 = static_cast<std::size_t>(at) * 8;
    out.step_break = started && at > 0 && (ik.valid[k0 + b] || ik.valid[k0 + (b ^ 1)]) &&
                     (ik.valid[k1 + b] || ik.valid[k1 + (b ^ 1)]);
    return out;
  }
  if (walked) *walked = angles;
  const Query& q = L.query(0);
  if (q.no_obstacles()) return out;
  const int boxes = static_cast<int>(q.boxes().size());
  for (int i = 0; i < n; ++i) {
    const Vector6d joints = angles.row(i).transpose();
    const Eigen::Vector3d p = path.row(i).transpose();
    Clearance c = q.clearance_of(joints, p);
    if (q.cell() && c.box >= boxes && c.value < q.delta()) c = q.exact_clearance_of(joints, p);
    out.clearance = std::min(out.clearance, c.value);
    const Clearance l = q.left_out_clearance(joints);
    if (l.value < out.left_out.value) out.left_out = l;
    const bool ok =
        tier == Tier::safe_distance ? c.value >= q.delta() : (tier == Tier::touch_free ? c.value > 0 : true);
    if (!ok) {
      out.broken_edge = r.samples.edge[static_cast<std::size_t>(i)];
      return out;
    }
  }
  return out;
}

struct LayerChecked {
  std::vector<LayerNode> nodes;
  Check check;
  int configuration = -1;
};

// The search and check rounds on every shared configuration, tier by tier (repair.cpp's rules).
struct LayerSearched {
  std::optional<LayerChecked> best;
  int refused = 0;
  LayerChecked last_refused;
  int rounds = 0;
  long long expanded = 0;
};

LayerSearched search_rounds(Layers& L, const std::vector<int>& shared, const RoadmapOptions& options, int points) {
  LayerSearched out;
  for (Tier tier : {Tier::safe_distance, Tier::touch_free}) {
    if (out.best || (L.query(0).no_obstacles() && tier == Tier::touch_free)) break;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k : shared) {
      LayerBanned banned;
      double rate = options.rate;
      int failed = 0;
      for (int round = 0; round < options.max_rounds; ++round) {
        ++out.rounds;
        LayerFound f = search_layered(L, k, tier, rate, banned, false);
        out.expanded += f.expanded;
        if (f.nodes.empty()) break;
        const Check c = check_layered(L, f.nodes, tier, points);
        if (c.broken_edge < 0) {
          if (f.cost < best_cost) best_cost = f.cost, out.best = LayerChecked{std::move(f.nodes), c, k};
          break;
        }
        ++failed, ++out.refused;
        out.last_refused = LayerChecked{f.nodes, c, k};
        const double allowed = default_max_joint_step(points) * (points - 1) / std::max(c.length, 1e-9);
        if (c.step_break && rate > 0.9 * allowed) {
          rate = 0.9 * allowed;
          continue;
        }
        const int m = static_cast<int>(f.nodes.size());
        const int widen = failed > 10;
        for (int e = c.broken_edge - widen; e <= c.broken_edge + widen; ++e)
          if (e >= 0 && e + 1 < m) {
            banned.insert(layer_edge(f.nodes[e], f.nodes[e + 1]));
            banned.insert(layer_edge(f.nodes[e + 1], f.nodes[e]));
          }
      }
    }
  }
  return out;
}

// Configuration k's piece of the layered graph around A (closed) does not hold B: the first joint
// (not a full turn) whose range over the piece, every layer, touches a limit and holds none of
// B's angles at any of B's layers (diagnose.cpp's rule). ik_a / ik_b: per branch, the end's IK in
// the first of its layers where that branch is usable.
Separation layer_separation(const Layers& L, const Robot& robot, int k, const std::vector<LayerNode>& closed,
                            const std::array<const IkSolution*, kBranches>& ik_a,
                            const std::array<const IkSolution*, kBranches>& ik_b, const Usable& usable_a,
                            const Usable& usable_b) {
  Separation s;
  s.configuration = k;
  Joints lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (LayerNode n : closed) {
    const float* a = L.valid_angles(n);
    for (int j = 0; j < kJoints; ++j)
      lo[j] = std::min(lo[j], static_cast<double>(a[j])), hi[j] = std::max(hi[j], static_cast<double>(a[j]));
  }
  for (int j = 0; j < kJoints; ++j) {
    if (full_turn(robot, j) || (L.joint6_free() && j == kJoints - 1)) continue;
    bool outside = true;
    double b_angle = 0;
    for (int b = 2 * k; b < 2 * k + 2; ++b)
      if (usable_b[b])
        for (int g : L.set().goals) {
          const IkSolution& x = L.query(g).end_ik(1);
          if (!x.valid[b]) continue;
          const double v = x.q[b][j];
          outside &= v < lo[j] - kLayerBandTolerance || v > hi[j] + kLayerBandTolerance;
        }
    for (int b = 2 * k; b < 2 * k + 2; ++b)
      if (usable_b[b] && ik_b[b]) b_angle = ik_b[b]->q[b][j];
    const bool touches = std::abs(hi[j] - robot.limits().upper[j]) < kLayerLimitTouch ||
                         std::abs(lo[j] - robot.limits().lower[j]) < kLayerLimitTouch;
    if (!outside || !touches) continue;
    s.joint = j;
    s.at_b = b_angle;
    for (int b = 2 * k; b < 2 * k + 2; ++b)
      if (usable_a[b] && ik_a[b]) s.at_a = ik_a[b]->q[b][j];
    s.reached_lo = lo[j], s.reached_hi = hi[j];
    s.lower = robot.limits().lower[j], s.upper = robot.limits().upper[j];
    break;
  }
  return s;
}

// The layers in words, as the reasons quote them.
std::string layer_words(const Layers& L, const Scenario& scenario) {
  const LayerSet& set = L.set();
  std::string words;
  if (set.slerp_steps > 0)
    words = "the tool orientation turning from rpy to goal_rpy (" + degrees(L.angle()) +
            " deg) as the path goes, never back, sampled in " + std::to_string(set.slerp_steps + 1) +
            " orientations every " + degrees(L.angle() / set.slerp_steps) + " deg";
  if (set.tilt_directions > 0)
    words += (words.empty() ? "the tool axis" : ", and at each the tool axis") + std::string(" tilted up to ") +
             degrees(scenario.tilt_tolerance) + " deg, sampled upright and at " +
             degrees(0.5 * scenario.tilt_tolerance) + " and " + degrees(scenario.tilt_tolerance) + " deg in " +
             std::to_string(set.tilt_directions) + " directions (" + std::to_string(1 + 2 * set.tilt_directions) +
             " axes, neighbours joined)";
  if (L.joint6_free())
    words +=
        ", the rotation about the tool axis free over a full turn (it turns joint 6 alone, which the search left free)";
  return words;
}

// Per end: each layer's usable branches, whether every layer has an end verdict, and the first.
struct EndAcross {
  Usable usable{};
  std::optional<EndFacts> facts;                  // the first layer's, when no layer has a usable branch
  std::array<const IkSolution*, kBranches> ik{};  // per branch: the first layer's IK where it is usable
};

EndAcross end_across(const Robot& robot, Layers& L, int e) {
  EndAcross out;
  bool any = false;
  const std::vector<int>& layers = e == 0 ? L.set().starts : L.set().goals;
  for (int k : layers) {
    Usable usable{};
    std::optional<EndFacts> facts = end_facts(robot, L.query(k), L.rotation(L.at(k)), e, usable);
    if (!facts) any = true;
    if (k == layers.front() && facts) out.facts = std::move(facts);
    for (int b = 0; b < kBranches; ++b)
      if (usable[b] && !out.usable[b]) out.usable[b] = true, out.ik[b] = &L.query(k).end_ik(e);
  }
  if (any) out.facts.reset();
  return out;
}

}  // namespace

RoadmapResult plan_orientation_layers(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options,
                                      bool joint6_free) {
  const auto t0 = Clock::now();
  const double h = options.resolution > 0 ? options.resolution : default_roadmap_resolution(robot);
  RoadmapResult r;
  r.resolution = h;
  r.cached = true;
  const PinnedPieces pinned = pinned_pieces_at(robot, scenario, tool_rotation(scenario));
  r.warnings = pinned.warnings;
  Layers L(robot, scenario, options, h, joint6_free, r.cached, pinned.piece);
  const std::string layers = layer_words(L, scenario);
  const bool one_per_end = L.set().starts.size() == 1;
  const auto answer = [&](VerdictCode code, std::string reason) {
    r.code = code;
    r.reason = std::move(reason);
    r.covers_freedom = true;
    r.total_s = seconds_since(t0);
    r.search_s = r.total_s;
    r.grid_points = L.grid(0).size();
    r.grid_blocks = L.grid(0).block_count();
    return r;
  };
  // Each end at its own layers: a verdict only where every one of them has it.
  const std::string every_end = one_per_end ? "" : "at every sampled orientation of the end (" + layers + "): ";
  const EndAcross at_a = end_across(robot, L, 0);
  if (at_a.facts) return answer(at_a.facts->code, every_end + describe(*at_a.facts, L.query(L.set().starts[0])));
  const EndAcross at_b = end_across(robot, L, 1);
  if (at_b.facts) return answer(at_b.facts->code, every_end + describe(*at_b.facts, L.query(L.set().goals[0])));
  // The pinned contacts at an end, where every layer of that end has them.
  std::vector<EndContact> contacts;
  for (int e = 0; e < 2; ++e) {
    const std::vector<int>& ends = e == 0 ? L.set().starts : L.set().goals;
    std::vector<EndContact> first;
    bool every = true;
    for (int k : ends) {
      const PinnedPieces p = pinned_pieces_at(robot, scenario, L.rotation(L.at(k)));
      std::vector<EndContact> here;
      for (const EndContact& c : p.end_contacts)
        if (c.end == e) here.push_back(c);
      if (here.empty()) every = false;
      if (k == ends.front()) first = here;
      for (const std::string& w : p.warnings)
        if (std::find(r.warnings.begin(), r.warnings.end(), w) == r.warnings.end()) r.warnings.push_back(w);
      if (!every) break;
    }
    if (every) contacts.insert(contacts.end(), first.begin(), first.end());
  }
  if (!contacts.empty())
    return answer(contacts.front().end == 0 ? VerdictCode::start_in_collision : VerdictCode::goal_in_collision,
                  every_end + describe_end_contacts(contacts, scenario));
  Query& qa = L.query(L.set().starts[0]);
  Query& qb = L.query(L.set().goals[0]);
  // The configurations no layer of an end can use, and why at that end's first layer.
  const auto excluded = [&](const std::vector<int>& shared) {
    std::vector<ExcludedConfiguration> out = excluded_configurations(robot, qa, shared);
    const std::vector<ExcludedConfiguration> by_b = excluded_configurations(robot, qb, shared);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const int k = out[i].configuration;
      const auto unusable = [&](const Usable& u) { return !u[2 * k] && !u[2 * k + 1]; };
      std::vector<EndExclusion> ends;
      for (const EndExclusion& x : out[i].ends)
        if (x.end == 0 && unusable(at_a.usable)) ends.push_back(x);
      for (const EndExclusion& x : by_b[i].ends)
        if (x.end == 1 && unusable(at_b.usable)) ends.push_back(x);
      out[i].ends = std::move(ends);
    }
    return out;
  };
  const std::vector<int> shared = shared_configurations(at_a.usable, at_b.usable);
  if (shared.empty())
    return answer(VerdictCode::no_shared_branch,
                  "with " + layers + ": " + describe_no_shared_branch(at_a.usable, at_b.usable, excluded(shared), qa));

  const LayerSearched searched = search_rounds(L, shared, options, scenario.points);
  r.rounds = searched.rounds;
  r.expanded = searched.expanded;
  const bool freedom = has_orientation_freedom(scenario);
  const auto set_path = [&](const std::vector<LayerNode>& nodes) {
    const Eigen::Index m = static_cast<Eigen::Index>(nodes.size());
    r.path.resize(m, 3);
    r.joints.resize(m, kJoints);
    r.orientations.resize(m, 9);
    if (L.set().slerp_steps > 0) r.fractions.resize(m);
    if (freedom) r.freedom.setZero(m, 3);
    const double joint6 = L.query(L.layer(nodes[0])).angles_d(L.id(nodes[0]))[kJoints - 1];
    double previous = 0;
    for (Eigen::Index i = 0; i < m; ++i) {
      const LayerNode n = nodes[static_cast<std::size_t>(i)];
      const LayerAt& at = L.at(L.layer(n));
      r.path.row(i) = L.position(n).transpose();
      r.joints.row(i) = L.query(L.layer(n)).angles_d(L.id(n)).transpose();
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rot = L.rotation(at);
      if (joint6_free) {  // joint 6 held: the rotation about the tool axis is what the joints give
        r.joints(i, kJoints - 1) = joint6;
        const Eigen::Matrix3d fk = robot.fk(r.joints.row(i).transpose()).topLeftCorner<3, 3>();
        const Eigen::Matrix3d m3 = Eigen::Matrix3d(rot).transpose() * fk;
        double angle = std::atan2(m3(1, 0), m3(0, 0));
        const double lo = (*scenario.free_axis_rotation)[0];
        angle = i == 0 ? lo + std::fmod(std::fmod(angle - lo, kTwoPi) + kTwoPi, kTwoPi)
                       : previous + std::remainder(angle - previous, kTwoPi);
        previous = angle;
        r.freedom(i, 0) = angle;
        rot = fk;
      }
      if (freedom) r.freedom(i, 1) = at.tilt_x, r.freedom(i, 2) = at.tilt_y;
      if (L.set().slerp_steps > 0) r.fractions[i] = at.tau;
      r.orientations.row(i) = Eigen::Map<const Eigen::Matrix<double, 1, 9>>(rot.data());
    }
  };
  if (searched.best) {
    const Check& c = searched.best->check;
    r.solvable = true;
    r.branch = L.branch(searched.best->nodes[0]);
    r.clearance = c.clearance;
    r.clear = qa.no_obstacles() || c.clearance >= qa.delta();
    r.arm_clearance = std::min(c.clearance, c.left_out.value);
    set_path(searched.best->nodes);
    // No crossing of the wrist singularity by a line (crossing.cpp): the layers' paths are lattice paths.
    const Corridor facts{
        r.branch,    qa.left_out_links(), r.clear, qa.delta(), r.clearance, c.left_out, measures_fitted_capsules(robot),
        std::nullopt};
    return answer(VerdictCode::solvable, describe(facts, qa) + " (with " + layers + ")");
  }
  if (searched.refused > 0) {
    const LayerChecked& last = searched.last_refused;
    set_path(last.nodes);
    const Eigen::Vector3d at = L.position(last.nodes[static_cast<std::size_t>(last.check.broken_edge)]);
    return answer(VerdictCode::unresolved,
                  "with " + layers + ": " +
                      describe(Unresolved{h, searched.refused, last.configuration, at, refusal(last.check)}, qa));
  }
  // Why not: per shared configuration, with the obstacles ignored and then with them, over every layer.
  Unsolvable facts;
  facts.resolution = h;
  facts.fitted = measures_fitted_capsules(robot);
  std::vector<int> blocking(qa.obstacle_count(), 0);
  const LayerBanned none;
  for (int k : shared) {
    const LayerFound free = search_layered(L, k, Tier::no_obstacles, options.rate, none, true);
    r.expanded += free.expanded;
    if (free.nodes.empty()) {
      facts.separated.push_back(layer_separation(L, robot, k, free.closed, at_a.ik, at_b.ik, at_a.usable, at_b.usable));
      continue;
    }
    const LayerFound blocked = search_layered(L, k, Tier::touch_free, options.rate, none, true);
    r.expanded += blocked.expanded;
    for (LayerNode n : blocked.refused) {
      const int box = L.query(L.layer(n)).blocker(L.id(n));
      if (box >= 0) ++blocking[static_cast<std::size_t>(box)];
    }
  }
  for (std::size_t k = 0; k < blocking.size(); ++k)
    if (blocking[k] > 0) facts.blocking.push_back(static_cast<int>(k));
  facts.excluded = excluded(shared);
  const VerdictCode code = unsolvable_code(facts, shared);
  return answer(code,
                "no path with " + layers + ", at the resolution of those orientations: " + describe(code, facts, qa));
}

}  // namespace bezga::roadmap
