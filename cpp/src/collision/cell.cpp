// The cell's distance field and its exact FCL counterpart (cell.hpp).
#include "bezga/collision/cell.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "bezga/core/error.hpp"
#include "collision/capsule_mesh_distance.hpp"
#include "collision/mesh_bvh.hpp"
#include "collision/mesh_mesh_distance.hpp"
#include "collision/point_tree.hpp"
#include "collision/point_triangle.hpp"
#include "collision/support_planes.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

using Vec = Eigen::Vector3d;

// Distance from p to a solid cylinder given in its own frame (axis z, centred).
double point_cylinder_distance(const Vec& local, double radius, double length) {
  const double radial = std::max(0.0, std::hypot(local.x(), local.y()) - radius);
  const double axial = std::max(0.0, std::abs(local.z()) - 0.5 * length);
  return std::hypot(radial, axial);
}

// The largest float not above d (the field must never read above the true distance).
float float_below(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// Nodes within this many grid steps of a shape hold their exact distance; beyond, the field holds
// the lower bound from the distance transform.
constexpr double kBandCells = 3.0;

// Felzenszwalb and Huttenlocher's 1-D squared distance transform of f (n values, stride apart).
// site[q * stride] is carried along: the node each value comes from.
void transform_line(float* f, std::int32_t* site, long long n, long long stride, std::vector<double>& d,
                    std::vector<long long>& v, std::vector<double>& z, std::vector<std::int32_t>& from) {
  d.resize(n), v.resize(n), z.resize(n + 1), from.resize(n);
  long long k = 0;
  long long first = -1;
  for (long long q = 0; q < n; ++q)
    if (std::isfinite(f[q * stride])) {
      first = q;
      break;
    }
  if (first < 0) return;
  v[0] = first, z[0] = -std::numeric_limits<double>::infinity(), z[1] = std::numeric_limits<double>::infinity();
  for (long long q = first + 1; q < n; ++q) {
    const double fq = f[q * stride];
    if (!std::isfinite(fq)) continue;
    double s;
    for (;;) {
      const long long p = v[k];
      s = ((fq + double(q) * double(q)) - (double(f[p * stride]) + double(p) * double(p))) / (2.0 * double(q - p));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[k] = q, z[k] = s, z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (long long q = 0; q < n; ++q) {
    while (z[k + 1] < double(q)) ++k;
    const double dq = double(q - v[k]);
    d[q] = dq * dq + double(f[v[k] * stride]);
    from[q] = site[v[k] * stride];
  }
  for (long long q = 0; q < n; ++q) f[q * stride] = static_cast<float>(d[q]), site[q * stride] = from[q];
}

// The exact squared Euclidean distance transform, in grid steps, of g (0 at the sites, +inf elsewhere).
// site: per node, the value it comes from (carried to every node from its nearest site).
void squared_distance_transform(std::vector<float>& g, std::vector<std::int32_t>& site, long long nx, long long ny,
                                long long nz) {
  std::vector<double> d, z;
  std::vector<long long> v;
  std::vector<std::int32_t> from;
  for (long long k = 0; k < nz; ++k)
    for (long long j = 0; j < ny; ++j) {
      const long long o = (k * ny + j) * nx;
      transform_line(&g[o], &site[o], nx, 1, d, v, z, from);
    }
  for (long long k = 0; k < nz; ++k)
    for (long long i = 0; i < nx; ++i) {
      const long long o = k * ny * nx + i;
      transform_line(&g[o], &site[o], ny, nx, d, v, z, from);
    }
  for (long long j = 0; j < ny; ++j)
    for (long long i = 0; i < nx; ++i) {
      const long long o = j * nx + i;
      transform_line(&g[o], &site[o], nz, nx * ny, d, v, z, from);
    }
}

fcl::Transform3d segment_pose(const Vec& a, const Vec& b) {
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  pose.translation() = 0.5 * (a + b);
  const Vec axis = b - a;
  if (axis.norm() > 0) pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec::UnitZ(), axis).toRotationMatrix();
  return pose;
}

}  // namespace

// The exact side: spheres, cylinders and meshes as FCL objects in one dynamic AABB tree (user data
// = shape index), each point cloud as one PointTree (point_tree.hpp).
struct Cell::Exact {
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometries;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  struct Cloud {
    PointTree tree;
    double radius;
    int shape;
  };
  std::vector<Cloud> clouds;

  void add(std::shared_ptr<fcl::CollisionGeometryd> g, const fcl::Transform3d& pose, int shape) {
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(g, pose));
    objects.back()->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(shape)));
    geometries.push_back(std::move(g));
  }

  using Node = fcl::DynamicAABBTreeCollisionManagerd::DynamicAABBNode;

  // The smallest distance <= best.clearance from the FCL objects, into best (the lower shape on
  // ties; best.shape = kNone when none was that close). Depth first through the tree, nearer child
  // first; a node is skipped when lower_bound(its box) is above the best so far by more than
  // kMeshBoundSlack. measure(object, at_most) is the object's exact distance (>= 0) when it is at
  // most at_most, else some value above it. Reads only: callers may run it on many threads.
  template <class LowerBound, class Measure>
  void walk(LowerBound&& lower_bound, Measure&& measure, CellClearance& best) const {
    const Node* root = manager.getTree().getRoot();
    if (!root || objects.empty()) return;
    const auto bound = [&](const Node* node) { return lower_bound(Box{node->bv.min_, node->bv.max_}); };
    std::vector<std::pair<const Node*, double>> stack;
    stack.emplace_back(root, bound(root));
    while (!stack.empty()) {
      const auto [node, b] = stack.back();
      stack.pop_back();
      if (b - kMeshBoundSlack > best.clearance) continue;
      if (node->isLeaf()) {
        const auto* object = static_cast<const fcl::CollisionObjectd*>(node->data);
        const int shape = static_cast<int>(reinterpret_cast<std::intptr_t>(object->getUserData()));
        const double d = measure(*object, best.clearance);
        if (d < best.clearance || (d == best.clearance && shape < best.shape)) best.clearance = d, best.shape = shape;
        continue;
      }
      const double b0 = bound(node->children[0]), b1 = bound(node->children[1]);
      if (b0 <= b1)  // the nearer child on top
        stack.emplace_back(node->children[1], b1), stack.emplace_back(node->children[0], b0);
      else
        stack.emplace_back(node->children[0], b0), stack.emplace_back(node->children[1], b1);
    }
  }

  static constexpr int kNone = std::numeric_limits<int>::max();
  // A cloud's tree is asked for centres a little beyond the best so far, so that adding back the
  // radii cannot round a centre at exactly the best out of the search (keep_cloud decides).
  static constexpr double kTreeSlack = 1e-9;

  // Keeps a cloud's answer (distance d, row -1 when none within at_most) in best.
  static void keep_cloud(CellClearance& best, double d, bool found, int shape) {
    if (found && (d < best.clearance || (d == best.clearance && shape < best.shape)))
      best.clearance = d, best.shape = shape;
  }

  static CellClearance finish(const CellClearance& best) { return best.shape == kNone ? CellClearance{} : best; }

  // What every exact query asks of FCL.
  static fcl::DistanceRequestd request() {
    fcl::DistanceRequestd out;
    out.gjk_solver_type = fcl::GST_INDEP;
    out.distance_tolerance = 1e-9;
    return out;
  }

  // FCL's distance between one geometry and an object, 0 on contact, starting from at_most.
  static double fcl_distance(const fcl::CollisionGeometryd& g, const fcl::Transform3d& pose,
                             const fcl::CollisionObjectd& object, double at_most) {
    fcl::DistanceResultd result(std::nextafter(at_most, std::numeric_limits<double>::infinity()));
    return std::max(
        0.0, fcl::distance(&g, pose, object.collisionGeometry().get(), object.getTransform(), request(), result));
  }

  // The smallest distance <= at_most from the mesh at pose to a shape, 0 on contact (see
  // Cell::mesh_distance); bound: the mesh's bounding capsules in the world.
  CellClearance mesh_distance(const MeshBvh& mesh, const fcl::Transform3d& pose, const std::vector<Capsule>& bound,
                              double at_most) const {
    CellClearance best{at_most, -1, kNone};
    const auto lower_bound = [&](const Box& box) {
      double b = std::numeric_limits<double>::infinity();
      for (const Capsule& c : bound) b = std::min(b, segment_box_distance(box, c.a, c.b) - c.radius);
      return b;
    };
    const auto measure = [&](const fcl::CollisionObjectd& o, double most) {
      if (o.getObjectType() != fcl::OT_BVH) return fcl_distance(mesh.model, pose, o, most);
      // A mesh of the cell: FCL's answer, most bounding-volume tests answered by their spheres.
      fcl::DistanceResultd result(std::nextafter(most, std::numeric_limits<double>::infinity()));
      const auto& other = static_cast<const fcl::BVHModel<fcl::OBBRSSd>&>(*o.collisionGeometry());
      return std::max(0.0, mesh_mesh_distance(mesh.model, pose, other, o.getTransform(), request(), result));
    };
    walk(lower_bound, measure, best);
    for (const Cloud& cloud : clouds) {
      if (lower_bound(Box{cloud.tree.lower(), cloud.tree.upper()}) - cloud.radius - kMeshBoundSlack > best.clearance)
        continue;
      const NearestPoint p = cloud.tree.mesh_nearest(mesh.model, pose.linear(), pose.translation(),
                                                     best.clearance + cloud.radius + kTreeSlack);
      keep_cloud(best, std::max(0.0, p.distance - cloud.radius), p.row >= 0, cloud.shape);
    }
    return finish(best);
  }

  // The smallest distance <= at_most from the capsule around segment a-b of `radius` (>= 0) to a
  // shape, 0 on contact.
  CellClearance capsule_distance(const Vec& a, const Vec& b, double radius, double at_most) const {
    CellClearance best{at_most, -1, kNone};
    const double length = (b - a).norm();
    std::shared_ptr<fcl::CollisionGeometryd> shape;
    if (length == 0)
      shape = std::make_shared<fcl::Sphered>(radius);
    else
      shape = std::make_shared<fcl::Capsuled>(radius, length);
    const fcl::Transform3d pose = segment_pose(a, b);
    const auto* capsule = length == 0 ? nullptr : static_cast<const fcl::Capsuled*>(shape.get());
    const auto measure = [&](const fcl::CollisionObjectd& o, double most) {
      if (!capsule || o.getObjectType() != fcl::OT_BVH) return fcl_distance(*shape, pose, o, most);
      // A mesh: FCL's answer, GJK only where the closed form can still beat the best so far.
      fcl::DistanceResultd result(std::nextafter(most, std::numeric_limits<double>::infinity()));
      const auto& mesh = static_cast<const fcl::BVHModel<fcl::OBBRSSd>&>(*o.collisionGeometry());
      return std::max(0.0, capsule_mesh_distance(*capsule, pose, mesh, o.getTransform(), request(), result));
    };
    walk([&](const Box& box) { return segment_box_distance(box, a, b) - radius; }, measure, best);
    for (const Cloud& cloud : clouds) {
      const NearestPoint p = cloud.tree.segment_nearest(a, b, best.clearance + radius + cloud.radius + kTreeSlack);
      keep_cloud(best, std::max(0.0, p.distance - radius - cloud.radius), p.row >= 0, cloud.shape);
    }
    return finish(best);
  }

  // One capsule's clearance (cell.hpp arm_clearance_exact) when it is at most at_most: the FCL
  // distance, and on contact the segment's own distance minus the radius.
  CellClearance capsule_clearance(const Capsule& s, double at_most) const {
    CellClearance c = capsule_distance(s.a, s.b, s.radius, std::max(at_most, 0.0));
    if (c.shape < 0) return c;
    if (c.clearance <= 0) {  // contact: the depth from the segment itself
      const CellClearance core = capsule_distance(s.a, s.b, 0.0, std::numeric_limits<double>::infinity());
      c.clearance = core.clearance - s.radius;
      c.shape = core.shape;
      if (c.clearance > at_most) return CellClearance{};
    }
    c.link = s.link;
    return c;
  }
};

Cell::Cell(std::vector<Shape> shapes, double resolution, double cap)
    : shapes_(std::move(shapes)), resolution_(resolution), cap_(cap) {
  if (!std::isfinite(resolution) || resolution <= 0)
    throw_invalid("cell resolution must be finite and > 0, got ", detail::shortest(resolution));
  if (!std::isfinite(cap) || cap <= resolution)
    throw_invalid("cell cap must be finite and above the resolution ", detail::shortest(resolution), ", got ",
                  detail::shortest(cap));
  for (std::size_t i = 0; i < shapes_.size(); ++i) validate(shapes_[i], detail::concat("shapes[", i, "]"));
  exact_ = std::make_unique<Exact>();
  for (std::size_t i = 0; i < shapes_.size(); ++i) {
    const int index = static_cast<int>(i);
    if (const auto* s = std::get_if<Sphere>(&shapes_[i])) {
      fcl::Transform3d pose = fcl::Transform3d::Identity();
      pose.translation() = s->center;
      exact_->add(std::make_shared<fcl::Sphered>(s->radius), pose, index);
    } else if (const auto* c = std::get_if<Cylinder>(&shapes_[i])) {
      fcl::Transform3d pose(c->pose);
      exact_->add(std::make_shared<fcl::Cylinderd>(c->radius, c->length), pose, index);
    } else if (const auto* m = std::get_if<MeshObstacle>(&shapes_[i])) {
      auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(m->mesh->triangles.size());
      for (const Eigen::Vector3i& t : m->mesh->triangles) triangles.emplace_back(t[0], t[1], t[2]);
      model->beginModel();
      model->addSubModel(m->mesh->vertices, triangles);
      model->endModel();
      exact_->add(model, fcl::Transform3d::Identity(), index);
    } else if (const auto* p = std::get_if<PointCloud>(&shapes_[i])) {
      exact_->clouds.push_back(Exact::Cloud{PointTree(*p->points), p->radius, index});
    }
  }
  std::vector<fcl::CollisionObjectd*> raw;
  raw.reserve(exact_->objects.size());
  for (auto& o : exact_->objects) raw.push_back(o.get());
  if (!raw.empty()) exact_->manager.registerObjects(raw);
  exact_->manager.setup();
  planes_ = std::make_unique<const SupportPlanes>(shapes_);
  build_field();
}

Cell::~Cell() = default;

double Cell::bound_slack() const { return 2.0 * std::sqrt(3.0) * resolution_; }

std::size_t Cell::triangle_count() const {
  std::size_t n = 0;
  for (const Shape& s : shapes_)
    if (const auto* m = std::get_if<MeshObstacle>(&s)) n += m->mesh->triangles.size();
  return n;
}

std::size_t Cell::point_count() const {
  std::size_t n = 0;
  for (const Shape& s : shapes_)
    if (const auto* p = std::get_if<PointCloud>(&s)) n += static_cast<std::size_t>(p->points->rows());
  return n;
}

void Cell::build_field() {
  if (shapes_.empty()) return;
  // Every primitive's bounding box, and the cell's.
  Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto grow = [&](const Vec& a, const Vec& b) { lo = lo.cwiseMin(a), hi = hi.cwiseMax(b); };
  for (const Shape& s : shapes_) {
    if (const auto* sp = std::get_if<Sphere>(&s))
      grow(sp->center.array() - sp->radius, sp->center.array() + sp->radius);
    if (const auto* c = std::get_if<Cylinder>(&s)) {
      const double reach = std::hypot(c->radius, 0.5 * c->length);
      const Vec o = c->pose.topRightCorner<3, 1>();
      grow(o.array() - reach, o.array() + reach);
    }
    if (const auto* m = std::get_if<MeshObstacle>(&s))
      for (const Vec& v : m->mesh->vertices) grow(v, v);
    if (const auto* p = std::get_if<PointCloud>(&s))
      for (Eigen::Index r = 0; r < p->points->rows(); ++r) {
        const Vec v = p->points->row(r).transpose();
        grow(v.array() - p->radius, v.array() + p->radius);
      }
  }
  lo.array() -= cap_;
  hi.array() += cap_;
  origin_ = lo;
  const Vec extent = (hi - lo) / resolution_;
  nx_ = static_cast<long long>(std::ceil(extent.x())) + 1;
  ny_ = static_cast<long long>(std::ceil(extent.y())) + 1;
  nz_ = static_cast<long long>(std::ceil(extent.z())) + 1;
  const double nodes = static_cast<double>(nx_) * static_cast<double>(ny_) * static_cast<double>(nz_);
  if (nodes > static_cast<double>(kMaxCellNodes))
    throw_invalid("cell: a field of ", nx_, " x ", ny_, " x ", nz_, " nodes at resolution ",
                  detail::shortest(resolution_), " m exceeds ", kMaxCellNodes, " nodes; coarsen the resolution");
  const double band = std::min(cap_, kBandCells * resolution_);
  field_.assign(static_cast<std::size_t>(nodes), std::numeric_limits<float>::infinity());  // not splatted
  nearest_.assign(field_.size(), -1);

  // Visits every node within the cap of the box [a, b] with distance(node) = f(node position).
  const auto splat = [&](const Vec& a, const Vec& b, int shape, auto&& f) {
    long long i0[3], i1[3];
    const long long n[3] = {nx_, ny_, nz_};
    for (int k = 0; k < 3; ++k) {
      i0[k] = std::max(0LL, static_cast<long long>(std::floor((a[k] - band - origin_[k]) / resolution_)));
      i1[k] = std::min(n[k] - 1, static_cast<long long>(std::ceil((b[k] + band - origin_[k]) / resolution_)));
    }
    for (long long z = i0[2]; z <= i1[2]; ++z)
      for (long long y = i0[1]; y <= i1[1]; ++y)
        for (long long x = i0[0]; x <= i1[0]; ++x) {
          const Vec node = origin_ + resolution_ * Vec(double(x), double(y), double(z));
          const double d = f(node);
          if (d >= band) continue;
          const std::size_t id = static_cast<std::size_t>((z * ny_ + y) * nx_ + x);
          const float v = float_below(d);
          if (v < field_[id] || (v == field_[id] && nearest_[id] > shape)) field_[id] = v, nearest_[id] = shape;
        }
  };
  for (std::size_t i = 0; i < shapes_.size(); ++i) {
    const int shape = static_cast<int>(i);
    const Shape& s = shapes_[i];
    if (const auto* sp = std::get_if<Sphere>(&s)) {
      splat(sp->center.array() - sp->radius, sp->center.array() + sp->radius, shape,
            [&](const Vec& x) { return std::max(0.0, (x - sp->center).norm() - sp->radius); });
    } else if (const auto* c = std::get_if<Cylinder>(&s)) {
      const double reach = std::hypot(c->radius, 0.5 * c->length);
      const Vec o = c->pose.topRightCorner<3, 1>();
      const Eigen::Matrix3d rt = c->pose.topLeftCorner<3, 3>().transpose();
      splat(o.array() - reach, o.array() + reach, shape,
            [&](const Vec& x) { return point_cylinder_distance(rt * (x - o), c->radius, c->length); });
    } else if (const auto* m = std::get_if<MeshObstacle>(&s)) {
      const auto& v = m->mesh->vertices;
      for (const Eigen::Vector3i& t : m->mesh->triangles) {
        const Vec &a = v[t[0]], &b = v[t[1]], &cc = v[t[2]];
        splat(a.cwiseMin(b).cwiseMin(cc), a.cwiseMax(b).cwiseMax(cc), shape,
              [&](const Vec& x) { return std::sqrt(squared_point_triangle_distance(x, a, b, cc)); });
      }
    } else if (const auto* p = std::get_if<PointCloud>(&s)) {
      for (Eigen::Index r = 0; r < p->points->rows(); ++r) {
        const Vec centre = p->points->row(r).transpose();
        splat(centre.array() - p->radius, centre.array() + p->radius, shape,
              [&](const Vec& x) { return std::max(0.0, (x - centre).norm() - p->radius); });
      }
    }
  }
  if (band >= cap_) {
    for (float& f : field_) f = std::min(f, float_below(cap_));
    return;
  }
  // Beyond the band: every shape point's nearest node is within half a diagonal of it, so it is
  // a core node (field <= half diagonal); distance(n) >= |n - nearest core node| - half diagonal.
  const double half_diagonal = 0.5 * std::sqrt(3.0) * resolution_;
  std::vector<float> g(field_.size());
  for (std::size_t i = 0; i < g.size(); ++i)
    g[i] = field_[i] <= half_diagonal ? 0.0f : std::numeric_limits<float>::infinity();
  std::vector<std::int32_t> site = nearest_;  // the far nodes take the shape of their nearest core node
  squared_distance_transform(g, site, nx_, ny_, nz_);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (field_[i] < band) continue;
    nearest_[i] = site[i];
    const double far = std::sqrt(static_cast<double>(g[i])) * resolution_ - half_diagonal;
    field_[i] = float_below(std::min(cap_, std::max(band, far)));
  }
}

long long Cell::node_index(const double* p) const noexcept {
  long long i[3];
  const long long n[3] = {nx_, ny_, nz_};
  for (int k = 0; k < 3; ++k) {
    const double u = std::nearbyint((p[k] - origin_[k]) / resolution_);
    i[k] = u < 0 ? 0 : (u > double(n[k] - 1) ? n[k] - 1 : static_cast<long long>(u));
  }
  return (i[2] * ny_ + i[1]) * nx_ + i[0];
}

double Cell::point_bound(const double* p) const noexcept {
  if (field_.empty()) return cap_;
  for (int k = 0; k < 3; ++k)  // beyond the grid every shape is more than the cap away
    if (p[k] < origin_[k] || p[k] > origin_[k] + resolution_ * double((k == 0 ? nx_ : k == 1 ? ny_ : nz_) - 1))
      return cap_;
  const long long id = node_index(p);
  const long long x = id % nx_, y = (id / nx_) % ny_, z = id / (nx_ * ny_);
  const double dx = p[0] - (origin_[0] + resolution_ * double(x)), dy = p[1] - (origin_[1] + resolution_ * double(y)),
               dz = p[2] - (origin_[2] + resolution_ * double(z));
  return static_cast<double>(field_[static_cast<std::size_t>(id)]) - std::sqrt(dx * dx + dy * dy + dz * dz);
}

int Cell::nearest_shape(const double* p) const noexcept {
  if (field_.empty()) return -1;
  return nearest_[static_cast<std::size_t>(node_index(p))];
}

namespace {

// The march of cell.hpp; `at` receives the sample with the smallest bound.
template <class Bound>
double march(const Vec& a, const Vec& b, double target, double h, Bound&& bound, Vec* at) {
  const double length = (b - a).norm();
  double l = bound(a), best = l;
  if (at) *at = a;
  if (length == 0) return std::min(best, target);
  const Vec dir = (b - a) / length;
  double t = 0;
  while (t < length) {
    const double step = std::min(std::max(l - target, h), length - t);
    const Vec next = t + step >= length ? b : Vec(a + (t + step) * dir);
    const double l2 = bound(next);
    const double between = std::max({l - step, l2 - step, 0.5 * (l + l2 - step)});
    if (l2 < best && at) *at = next;
    best = std::min({best, between, l2});
    t += step;
    l = l2;
  }
  return std::min(best, target);
}

}  // namespace

double Cell::segment_bound(const Vec& a, const Vec& b, double target) const noexcept {
  return march(
      a, b, target, resolution_, [&](const Vec& x) { return point_bound(x.data()); }, nullptr);
}

double Cell::arm_clearance_capped(const ArmCapsules& capsules, double cap,
                                  const std::array<bool, kMaxArmCapsules>* skip) const noexcept {
  double c = cap;
  if (shapes_.empty()) return c;
  for (int k = 0; k < capsules.count; ++k) {
    if (skip && (*skip)[k]) continue;
    const Capsule& s = capsules.capsule[k];
    const Vec mid = 0.5 * (s.a + s.b);
    const double half = 0.5 * (s.b - s.a).norm();
    if (point_bound(mid.data()) - half - s.radius >= c) continue;
    c = std::min(c, segment_bound(s.a, s.b, c + s.radius) - s.radius);
  }
  return c;
}

CellClearance Cell::arm_clearance_bound(const ArmCapsules& capsules, const Vec* tool,
                                        const std::array<bool, kMaxArmCapsules>* skip, double cap) const {
  CellClearance best{std::min(cap, cap_), -1, -1};
  if (shapes_.empty()) return best;
  const auto shape_at = [&](const Vec& x) { return nearest_shape(x.data()); };
  if (tool) {
    const double t = point_bound(tool->data());
    if (t < best.clearance) best = CellClearance{t, -1, shape_at(*tool)};
  }
  const auto bound = [&](const Vec& x) { return point_bound(x.data()); };
  for (int k = 0; k < capsules.count; ++k) {
    if (skip && (*skip)[k]) continue;
    const Capsule& s = capsules.capsule[k];
    const Vec mid = 0.5 * (s.a + s.b);
    const double half = 0.5 * (s.b - s.a).norm();
    if (point_bound(mid.data()) - half - s.radius >= best.clearance) continue;
    Vec at;
    const double c = march(s.a, s.b, best.clearance + s.radius, resolution_, bound, &at) - s.radius;
    if (c < best.clearance) best = CellClearance{c, s.link, shape_at(at)};
  }
  return best;
}

CellClearance Cell::point_distance(const Vec& p) const {
  return point_distance(p, std::numeric_limits<double>::infinity());
}

CellClearance Cell::point_distance(const Vec& p, double at_most) const {
  if (shapes_.empty()) return CellClearance{};
  return exact_->capsule_distance(p, p, 0.0, at_most);
}

bool Cell::point_within(const Vec& p, double distance) const {
  if (shapes_.empty() || point_bound(p.data()) - kMeshBoundSlack > distance) return false;
  return point_distance(p, distance).shape >= 0;
}

std::vector<double> Cell::min_point_distances(const double* points, std::size_t n) const {
  std::vector<double> best(shapes_.size(), std::numeric_limits<double>::infinity());
  const auto probe = std::make_shared<fcl::Sphered>(0.0);
  const auto at = [&](std::size_t i) {
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.translation() = Eigen::Map<const Vec>(points + 3 * i);
    return pose;
  };
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  for (const auto& object : exact_->objects) {  // a sphere, a cylinder or a mesh: one object each
    const auto s = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(object->getUserData()));
    for (std::size_t i = 0; i < n && best[s] > 0; ++i) {
      // From the best so far: FCL leaves out what cannot be nearer, and what it finds nearer is
      // the distance it finds from no bound.
      fcl::DistanceResultd result(std::nextafter(best[s], std::numeric_limits<double>::infinity()));
      const fcl::CollisionObjectd point(probe, at(i));
      best[s] = std::min(best[s], std::max(0.0, fcl::distance(object.get(), &point, request, result)));
    }
  }
  for (const Exact::Cloud& cloud : exact_->clouds) {  // a point cloud: its centres found through its tree
    double& b = best[static_cast<std::size_t>(cloud.shape)];
    for (std::size_t i = 0; i < n && b > 0; ++i) {
      const Vec p = Eigen::Map<const Vec>(points + 3 * i);
      const NearestPoint nearest = cloud.tree.segment_nearest(p, p, b + cloud.radius + Exact::kTreeSlack);
      if (nearest.row >= 0) b = std::min(b, std::max(0.0, nearest.distance - cloud.radius));
    }
  }
  return best;
}

CellClearance Cell::capsule_clearance(const Capsule& capsule, double at_most) const {
  if (shapes_.empty()) return CellClearance{};
  return exact_->capsule_clearance(capsule, at_most);
}

double Cell::capsule_bound(const Capsule& capsule) const {
  if (shapes_.empty()) return std::numeric_limits<double>::infinity();
  return segment_bound(capsule.a, capsule.b, cap_) - capsule.radius;
}

double Cell::capsule_plane_bound(const Capsule& capsule) const {
  if (shapes_.empty()) return std::numeric_limits<double>::infinity();
  Eigen::VectorXd lowest(planes_->count());
  planes_->capsule_lowest(capsule.a, capsule.b, capsule.radius, lowest.data());
  return planes_->bound(lowest.data());
}

double Cell::mesh_plane_bound(const MeshBvh& mesh, const Pose& pose, Vec* witness) const {
  const Eigen::Matrix3d rotation = pose.topLeftCorner<3, 3>();
  const Vec origin = pose.topRightCorner<3, 1>();
  if (shapes_.empty()) {
    if (witness) *witness = rotation * mesh.vertices.col(0) + origin;
    return std::numeric_limits<double>::infinity();
  }
  const SupportPlanes::Directions& u = planes_->directions();
  // Row k of `local` is direction k in the mesh's frame: u_k . (R v + t) = (R^T u_k) . v + u_k . t.
  const Eigen::Matrix<double, Eigen::Dynamic, 3> local = u * rotation;
  const Eigen::MatrixXd reach = local * mesh.vertices;  // directions x vertices
  Eigen::VectorXd lowest(u.rows());
  std::vector<Eigen::Index> lowest_vertex(static_cast<std::size_t>(u.rows()));
  for (Eigen::Index k = 0; k < u.rows(); ++k) lowest[k] = reach.row(k).minCoeff(&lowest_vertex[k]);
  lowest += u * origin;
  int direction = -1;
  const double bound = planes_->bound(lowest.data(), &direction);
  if (witness) *witness = rotation * mesh.vertices.col(lowest_vertex[static_cast<std::size_t>(direction)]) + origin;
  return bound;
}

CellClearance Cell::arm_clearance_exact(const ArmCapsules& capsules, double at_most) const {
  CellClearance best{at_most, -1, -1};
  if (shapes_.empty()) return CellClearance{};
  // The capsules in increasing order of their field bound, each from the best so far, until the
  // next bound is above it: the answer of measuring them all in order (the first on ties).
  std::array<std::pair<double, int>, kMaxArmCapsules> order;
  for (int k = 0; k < capsules.count; ++k)
    order[k] = {std::max(capsule_bound(capsules.capsule[k]), capsule_plane_bound(capsules.capsule[k])), k};
  std::sort(order.begin(), order.begin() + capsules.count);
  int best_k = -1;
  for (int i = 0; i < capsules.count; ++i) {
    const auto [bound, k] = order[i];
    if (bound - kMeshBoundSlack > best.clearance) break;
    const CellClearance c = exact_->capsule_clearance(capsules.capsule[k], best.clearance);
    if (c.shape >= 0 &&
        (best.shape < 0 || c.clearance < best.clearance || (c.clearance == best.clearance && k < best_k)))
      best = c, best_k = k;
  }
  return best.shape < 0 ? CellClearance{} : best;
}

namespace {

// The mesh's bounding capsules carried to the world by pose.
std::vector<Capsule> world_bound(const MeshBvh& mesh, const Pose& pose) {
  std::vector<Capsule> bound;
  bound.reserve(mesh.bound.size());
  const Eigen::Matrix3d rotation = pose.topLeftCorner<3, 3>();
  const Vec origin = pose.topRightCorner<3, 1>();
  for (const LinkCapsule& c : mesh.bound)
    bound.push_back(Capsule{rotation * c.a + origin, rotation * c.b + origin, c.radius, -1});
  return bound;
}

}  // namespace

double Cell::mesh_bound(const MeshBvh& mesh, const Pose& pose) const {
  if (shapes_.empty()) return std::numeric_limits<double>::infinity();
  const std::vector<Capsule> bound = world_bound(mesh, pose);
  const auto to_box = [&](const Box& box) {
    double b = std::numeric_limits<double>::infinity();
    for (const Capsule& c : bound) b = std::min(b, segment_box_distance(box, c.a, c.b) - c.radius);
    return b;
  };
  double boxes = std::numeric_limits<double>::infinity();
  if (const auto* root = exact_->manager.getTree().getRoot(); root && !exact_->objects.empty())
    boxes = to_box(Box{root->bv.min_, root->bv.max_});
  for (const Exact::Cloud& cloud : exact_->clouds)
    boxes = std::min(boxes, to_box(Box{cloud.tree.lower(), cloud.tree.upper()}) - cloud.radius);
  double field = std::numeric_limits<double>::infinity();
  for (const Capsule& c : bound) field = std::min(field, segment_bound(c.a, c.b, cap_) - c.radius);
  return std::max(boxes, field);
}

CellClearance Cell::mesh_distance(const MeshBvh& mesh, const Pose& pose, double at_most) const {
  if (shapes_.empty()) return CellClearance{};
  const std::vector<Capsule> bound = world_bound(mesh, pose);
  const Eigen::Matrix3d rotation = pose.topLeftCorner<3, 3>();
  const Vec origin = pose.topRightCorner<3, 1>();
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = rotation;
  t.translation() = origin;
  return exact_->mesh_distance(mesh, t, bound, at_most);
}

}  // namespace bezga
