// The arm's exact distances and self-collision (collision/mesh_distance.hpp), its allowed pairs
// (kinematics/srdf.hpp), the URDF link names behind its parts, and link and tool meshes from
// arrays. Module functions on a Robot.
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bezga/collision/cell.hpp"
#include "bezga/collision/mesh_distance.hpp"
#include "bezga/core/error.hpp"
#include "bezga/kinematics/srdf.hpp"
#include "common.hpp"

namespace bezga::py {
namespace {

using MeshArrays = std::tuple<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>,
                              Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>;

std::shared_ptr<const TriangleMesh> mesh_from(const std::optional<MeshArrays>& arrays) {
  if (!arrays) return nullptr;
  auto mesh = std::make_shared<TriangleMesh>();
  const auto& [vertices, triangles] = *arrays;
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) mesh->vertices.emplace_back(vertices.row(i).transpose());
  for (Eigen::Index i = 0; i < triangles.rows(); ++i) mesh->triangles.emplace_back(triangles.row(i).transpose());
  return mesh;
}

// q (N, 6) -> (N,) exact smallest distance of links and tool to the boxes and the cell's shapes.
pyb::array_t<double> clearance(const Robot& robot, const DoubleArray& q, const std::vector<Box>& boxes,
                               const std::shared_ptr<Cell>& cell) {
  require_shape(q, "q", {6}, 2);
  for (std::size_t k = 0; k < boxes.size(); ++k) validate(boxes[k], detail::concat("obstacles[", k, "]"));
  pyb::array_t<double> out(q.shape(0));
  double* o = out.mutable_data();
  const double* in = q.data();
  const auto n = static_cast<std::size_t>(q.shape(0));
  pyb::gil_scoped_release release;
  const ArmMeshModel model(robot);
  clearance_batch(model, in, n, boxes, cell.get(), o);
  return out;
}

// q (N, 6) -> (N, 7): each part's own smallest distance to the boxes.
pyb::array_t<double> part_clearances(const Robot& robot, const DoubleArray& q, const std::vector<Box>& boxes) {
  require_shape(q, "q", {6}, 2);
  for (std::size_t k = 0; k < boxes.size(); ++k) validate(boxes[k], detail::concat("obstacles[", k, "]"));
  const auto n = static_cast<std::ptrdiff_t>(q.shape(0));
  pyb::array_t<double> out({q.shape(0), pyb::ssize_t(kArmParts)});
  double* o = out.mutable_data();
  const double* in = q.data();
  pyb::gil_scoped_release release;
  const ArmMeshModel model(robot);
  for (std::ptrdiff_t i = 0; i < n; ++i) {  // one thread: for studies, not the hot path
    const std::array<double, kArmParts> d = model.part_clearances(Eigen::Map<const Vector6d>(in + kJoints * i), boxes);
    std::copy(d.begin(), d.end(), o + kArmParts * i);
  }
  return out;
}

// q (N, 6) -> (N,) bool: some checked pair of parts in contact.
pyb::array_t<bool> self_collision(const Robot& robot, const DoubleArray& q) {
  require_shape(q, "q", {6}, 2);
  const auto n = static_cast<std::size_t>(q.shape(0));
  std::vector<std::uint8_t> flags(n);
  {
    pyb::gil_scoped_release release;
    const ArmMeshModel model(robot);
    self_collision_batch(model, q.data(), n, flags.data());
  }
  pyb::array_t<bool> out(q.shape(0));
  bool* o = out.mutable_data();
  for (std::size_t i = 0; i < n; ++i) o[i] = flags[i] != 0;
  return out;
}

// The first colliding pair at one q: (first, second), (-1, -1) when none.
std::pair<int, int> self_contact(const Robot& robot, const Vector6d& q) {
  const SelfContact c = ArmMeshModel(robot).self_contact(q);
  return {c.first, c.second};
}

using AllowedMatrix = Eigen::Matrix<bool, kArmParts, kArmParts, Eigen::RowMajor>;

AllowedMatrix to_matrix(const AllowedCollisions& a) {
  AllowedMatrix m;
  for (int i = 0; i < kArmParts; ++i)
    for (int j = 0; j < kArmParts; ++j) m(i, j) = a[i][j];
  return m;
}

AllowedCollisions from_matrix(const AllowedMatrix& m) {
  AllowedCollisions a{};
  for (int i = 0; i < kArmParts; ++i)
    for (int j = 0; j < kArmParts; ++j) a[i][j] = m(i, j);
  return a;
}

std::vector<std::pair<int, int>> checked_pairs(const Robot& robot) {
  std::vector<std::pair<int, int>> out;
  const ArmMeshModel model(robot);  // alive while its pairs are read
  for (const SelfCollisionPair& p : model.checked_pairs()) out.emplace_back(p.first, p.second);
  return out;
}

}  // namespace

void wrap_mesh_distance(pyb::module_& m) {
  m.attr("ARM_PARTS") = kArmParts;
  m.attr("TOOL_PART") = kToolPart;
  m.attr("DEFAULT_ALLOWED_COLLISION_SAMPLES") = kDefaultAllowedCollisionSamples;
  m.def("robot_clearance", &clearance, pyb::arg("robot"), pyb::arg("q"), pyb::arg("boxes"), pyb::arg("cell") = nullptr);
  m.def("robot_part_clearances", &part_clearances, pyb::arg("robot"), pyb::arg("q"), pyb::arg("boxes"));
  m.def("robot_self_collision", &self_collision, pyb::arg("robot"), pyb::arg("q"));
  m.def("robot_self_contact", &self_contact, pyb::arg("robot"), pyb::arg("q"));
  m.def("robot_checked_pairs", &checked_pairs, pyb::arg("robot"));
  m.def(
      "robot_allowed_collisions", [](const Robot& r) { return to_matrix(r.allowed_collisions()); }, pyb::arg("robot"));
  m.def(
      "robot_with_allowed_collisions",
      [](const Robot& r, const AllowedMatrix& allowed) { return r.with_allowed_collisions(from_matrix(allowed)); },
      pyb::arg("robot"), pyb::arg("allowed"));
  m.def(
      "robot_with_srdf",
      [](const Robot& r, const std::string& path) {
        return r.with_allowed_collisions(allowed_collisions_from_srdf(path, r.link_names()));
      },
      pyb::arg("robot"), pyb::arg("path"));
  m.def(
      "sample_allowed_collisions",
      [](const Robot& r, int samples, std::uint64_t seed) {
        pyb::gil_scoped_release release;
        return to_matrix(sample_allowed_collisions(r, samples, seed));
      },
      pyb::arg("robot"), pyb::arg("samples"), pyb::arg("seed"));
  m.def(
      "robot_link_names",
      [](const Robot& r) {
        const LinkNames& names = r.link_names();
        return std::make_pair(names.base,
                              std::vector<std::vector<std::string>>(names.moving.begin(), names.moving.end()));
      },
      pyb::arg("robot"));
  m.def(
      "robot_with_link_names",
      [](const Robot& r, const std::vector<std::string>& base, const std::vector<std::vector<std::string>>& moving) {
        if (moving.size() != kJoints) throw_invalid("robot.link_names.moving must have 6 entries, got ", moving.size());
        LinkNames names;
        names.base = base;
        std::copy(moving.begin(), moving.end(), names.moving.begin());
        return r.with_link_names(names);
      },
      pyb::arg("robot"), pyb::arg("base"), pyb::arg("moving"));
  m.def(
      "robot_with_mesh_arrays",
      [](const Robot& r, const std::vector<std::optional<MeshArrays>>& links, const std::optional<MeshArrays>& tool) {
        if (links.size() != kJoints) throw_invalid("robot.link_meshes must have 6 entries, got ", links.size());
        LinkMeshes meshes;
        for (int j = 0; j < kJoints; ++j) meshes[j] = mesh_from(links[j]);
        return r.with_link_meshes(meshes).with_tool_mesh(mesh_from(tool));
      },
      pyb::arg("robot"), pyb::arg("links"), pyb::arg("tool"));
}

}  // namespace bezga::py
