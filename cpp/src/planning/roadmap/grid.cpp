// The roadmap's grid (roadmap.hpp, RoadmapGrid): the eight branches' validity and joint angles at
// every lattice point, from the SIMD batch kernel one block at a time as queries first read it,
// and the cache of the last few grids.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string_view>

#include "bezga/core/error.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"
#include "planning/roadmap/clock.hpp"
#include "planning/roadmap/joint_angles.hpp"

namespace bezga {
namespace {

constexpr std::size_t kMaxGridPoints = 20'000'000;
// The cache's bound on the grids it keeps, bytes (RoadmapGrid::bytes): the least recently used
// go first; the grid just asked for is kept even when it alone is larger.
constexpr std::size_t kCacheBytes = std::size_t{1} << 30;
// Edge keys (query.hpp) hold two node ids in 32 bits each.
constexpr std::size_t kMaxNodeIds = std::size_t{1} << 32;

// Everything a grid's joint angles depend on: the table, the limits, the joint signs and the frames.
bool same_robot(const Robot& a, const Robot& b) {
  const auto eq = [](const Joints& x, const Joints& y) { return std::memcmp(x.data(), y.data(), sizeof(Joints)) == 0; };
  return eq(a.dh().alpha, b.dh().alpha) && eq(a.dh().a, b.dh().a) && eq(a.dh().d, b.dh().d) &&
         eq(a.dh().offset, b.dh().offset) && eq(a.limits().lower, b.limits().lower) &&
         eq(a.limits().upper, b.limits().upper) && eq(a.signs(), b.signs()) && a.base() == b.base() &&
         a.mount() == b.mount() && a.flange() == b.flange() && a.tool() == b.tool();
}

int bits_for(int n) {
  int bits = RoadmapGrid::kBlockBits;
  while ((1 << bits) < n) ++bits;
  return bits;
}

// The lanes of the kernel branch_angles runs on (simd_variant), 0 for the scalar build.
int kernel_lanes() {
  const std::string_view v = simd_variant();
  if (v == "avx512") return 8;
  if (v == "avx2") return 4;
  if (v == "sse2") return 2;
  return 0;
}

// One block with no valid node, shared by every such block of every grid.
const RoadmapGrid::Block& empty_block() {
  static const RoadmapGrid::Block* block = [] {
    auto* b = new RoadmapGrid::Block;
    std::memset(b->valid, 0, sizeof b->valid);
    std::fill(std::begin(b->angles), std::end(b->angles), 0.0f);
    return b;
  }();
  return *block;
}

}  // namespace

struct RoadmapGrid::Store {
  std::mutex mutex;  // held while a block fills
  std::vector<std::unique_ptr<Block>> blocks;
  std::atomic<std::size_t> filled{0}, valid_nodes{0}, bytes{0};
  std::atomic<long long> fill_ns{0};
};

double RoadmapGrid::reach(const Robot& robot) {
  const Robot::Geometry& g = robot.geometry();
  const double arm = g.a2 + g.forearm;  // summed first: the lattice's origin depends on the rounding
  return std::hypot(std::abs(g.a1) + arm, g.lateral);
}

RoadmapGrid::RoadmapGrid(const Robot& robot, const Eigen::Matrix3d& rotation, double resolution)
    : robot_(robot), rotation_(rotation), h_(resolution), store_(std::make_unique<Store>()) {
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
  const double rho = reach(robot);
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
  bits_[0] = bits_for(n_[0]), bits_[1] = bits_for(n_[1]);
  if (id_count() * 8 + 16 > kMaxNodeIds)
    throw_invalid("roadmap resolution ", h_, " m gives ", total, " grid points, too many node ids");
  for (int a = 0; a < 3; ++a) blocks_[a] = (static_cast<std::size_t>(n_[a]) + (1 << kBlockBits) - 1) >> kBlockBits;
  origin_ = lo;
  lanes_ = kernel_lanes();
  table_ = std::make_unique<std::atomic<const Block*>[]>(block_count());
  for (std::size_t b = 0; b < block_count(); ++b) table_[b].store(nullptr, std::memory_order_relaxed);
}

RoadmapGrid::~RoadmapGrid() = default;

// The block's points in one batch through the kernel's lanes, except those that the slab-by-slab
// build (one z slab of nx * ny points per kernel call) left to the kernel's scalar tail: each of
// those alone, which takes the scalar path too. A point's lanes do not depend on the other points
// in its batch. The points of a block beyond the lattice's edge are not computed.
const RoadmapGrid::Block& RoadmapGrid::fill(std::size_t block) const {
  std::lock_guard<std::mutex> lock(store_->mutex);
  if (const Block* done = table_[block].load(std::memory_order_acquire)) return *done;
  const auto t0 = roadmap::Clock::now();
  const int bi = static_cast<int>(block % blocks_[0]), bj = static_cast<int>((block / blocks_[0]) % blocks_[1]),
            bk = static_cast<int>(block / (blocks_[0] * blocks_[1]));
  constexpr int edge = 1 << kBlockBits;
  const std::size_t slab = static_cast<std::size_t>(n_[0]) * n_[1];
  const std::size_t tail_from = lanes_ > 0 ? slab - slab % static_cast<std::size_t>(lanes_) : 0;
  std::vector<int> batch, alone;  // offsets in the block
  std::vector<double> positions;
  for (int k = bk * edge; k < std::min(n_[2], (bk + 1) * edge); ++k)
    for (int j = bj * edge; j < std::min(n_[1], (bj + 1) * edge); ++j)
      for (int i = bi * edge; i < std::min(n_[0], (bi + 1) * edge); ++i) {
        const int o = offset_in_block(i, j, k);
        const std::size_t in_slab = static_cast<std::size_t>(j) * n_[0] + i;
        if (in_slab >= tail_from) {
          alone.push_back(o);
        } else {
          batch.push_back(o);
          const Eigen::Vector3d x = position(point_id(i, j, k));
          positions.insert(positions.end(), {x[0], x[1], x[2]});
        }
      }
  auto filled = std::make_unique<Block>();
  std::memset(filled->valid, 0, sizeof filled->valid);
  std::fill(std::begin(filled->angles), std::end(filled->angles), 0.0f);
  // The batch padded with copies of its first point to a whole number of lanes (8 is one for every
  // kernel), so that none of its own points falls to the kernel's tail.
  const std::size_t padded = (batch.size() + 7) / 8 * 8;
  for (std::size_t n = batch.size(); n < padded; ++n)
    positions.insert(positions.end(), {positions[0], positions[1], positions[2]});
  std::vector<double> q(std::max<std::size_t>(padded, 1) * 8 * kJoints);
  std::vector<std::uint8_t> valid(std::max<std::size_t>(padded, 1) * 8), singular(valid.size());
  const auto keep = [&](int o, const double* qs, const std::uint8_t* vs) {
    for (int s = 0; s < 8; ++s) filled->valid[o * 8 + s] = vs[s];
    for (int s = 0; s < 8 * kJoints; ++s)
      filled->angles[o * 8 * kJoints + s] = static_cast<float>(roadmap::on_upper_side(robot_, s % kJoints, qs[s]));
  };
  if (!batch.empty()) {
    branch_angles(robot_, rotation_, positions.data(), padded, q.data(), valid.data(), singular.data());
    for (std::size_t n = 0; n < batch.size(); ++n) keep(batch[n], q.data() + n * 8 * kJoints, valid.data() + n * 8);
  }
  for (int o : alone) {
    const int i = bi * edge + (o & (edge - 1)), j = bj * edge + ((o >> kBlockBits) & (edge - 1)),
              k = bk * edge + (o >> (2 * kBlockBits));
    const Eigen::Vector3d x = position(point_id(i, j, k));
    branch_angles(robot_, rotation_, x.data(), 1, q.data(), valid.data(), singular.data());
    keep(o, q.data(), valid.data());
  }
  std::size_t count = 0;
  for (std::uint8_t v : filled->valid) count += v;
  const Block* result = &empty_block();
  if (count > 0) {
    result = filled.get();
    store_->blocks.push_back(std::move(filled));
    store_->bytes += sizeof(Block);
  }
  store_->valid_nodes += count;
  ++store_->filled;
  store_->fill_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(roadmap::Clock::now() - t0).count();
  table_[block].store(result, std::memory_order_release);
  return *result;
}

void RoadmapGrid::fill_all() const {
  for (std::size_t b = 0; b < block_count(); ++b)
    if (!table_[b].load(std::memory_order_acquire)) fill(b);
}

double RoadmapGrid::build_seconds() const { return 1e-9 * static_cast<double>(store_->fill_ns.load()); }
std::size_t RoadmapGrid::blocks_filled() const { return store_->filled.load(); }
std::size_t RoadmapGrid::valid_nodes() const { return store_->valid_nodes.load(); }
std::size_t RoadmapGrid::bytes() const { return store_->bytes.load(); }

Eigen::Vector3d RoadmapGrid::lattice_point(std::size_t p) const {
  return origin_ +
         h_ * Eigen::Vector3d(static_cast<double>(i_of(p)), static_cast<double>(j_of(p)), static_cast<double>(k_of(p)));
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
  static std::mutex mutex;
  static std::vector<std::shared_ptr<const RoadmapGrid>> cache;  // most recent last, at most kCacheBytes
  std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<const RoadmapGrid> grid;
  for (std::size_t i = 0; i < cache.size() && !grid; ++i) {
    const RoadmapGrid& g = *cache[i];
    if (g.h_ == resolution && g.rotation_ == rotation && same_robot(g.robot_, robot)) {
      grid = cache[i];
      cache.erase(cache.begin() + static_cast<std::ptrdiff_t>(i));
    }
  }
  if (was_cached) *was_cached = grid != nullptr;
  if (!grid) grid = std::make_shared<const RoadmapGrid>(robot, rotation, resolution);
  cache.push_back(grid);
  // The grids fill as queries read them: the bound is applied to what they hold now.
  std::size_t bytes = 0;
  for (const auto& g : cache) bytes += g->bytes();
  while (cache.size() > 1 && bytes > kCacheBytes) {
    bytes -= cache.front()->bytes();
    cache.erase(cache.begin());
  }
  return grid;
}

double default_roadmap_resolution(const Robot& robot) {
  const double reach = RoadmapGrid::reach(robot);
  return reach > kRoadmapUnscaledReach ? kDefaultRoadmapResolution * reach / kRoadmapUnscaledReach
                                       : kDefaultRoadmapResolution;
}

}  // namespace bezga
