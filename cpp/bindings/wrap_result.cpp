// PlanResult as a Python class: read-only properties named as bezga.PlanResult's fields
// (python/bezga/result.py), arrays as read-only NumPy views of the result's own Eigen storage,
// kept alive by the result object; the status and the objective as their names.
#include "bezga/planning/result.hpp"
#include "common.hpp"

namespace bezga::py {
namespace {

const PlanResult& of(const pyb::object& self) { return self.cast<const PlanResult&>(); }

// A read-only C-contiguous view of `data` with this shape, owned by `owner` (no copy). Bool
// views read 0/1 bytes (the core's flag matrices are uint8 0/1), which NumPy's bool is.
pyb::array readonly_view(const pyb::object& owner, const pyb::dtype& dtype, std::vector<pyb::ssize_t> shape,
                         const void* data) {
  pyb::array view = data != nullptr ? pyb::array(dtype, shape, {}, data, owner) : pyb::array(dtype, shape, {});
  view.attr("setflags")(pyb::arg("write") = false);
  return view;
}

template <class Matrix>
pyb::array view_of(const pyb::object& self, const Matrix& m, const pyb::dtype& dtype) {
  std::vector<pyb::ssize_t> shape{pyb::ssize_t(m.rows())};
  if (Matrix::ColsAtCompileTime != 1) shape.push_back(pyb::ssize_t(m.cols()));
  return readonly_view(self, dtype, shape, m.size() ? m.data() : nullptr);
}

template <class Matrix>
pyb::array doubles(const pyb::object& self, const Matrix& m) {
  return view_of(self, m, pyb::dtype::of<double>());
}

template <class Matrix>
pyb::array flags(const pyb::object& self, const Matrix& m) {
  static_assert(sizeof(typename Matrix::Scalar) == sizeof(bool), "a flag matrix holds one byte per entry");
  return view_of(self, m, pyb::dtype::of<bool>());
}

// One curve: (order + 1, 3); a composite path: (segments, order + 1, 3), the same storage.
pyb::array control_points(const pyb::object& self) {
  const PlanResult& r = of(self);
  if (r.segments <= 1) return doubles(self, r.control_points);
  return readonly_view(self, pyb::dtype::of<double>(), {r.segments, r.order + 1, 3}, r.control_points.data());
}

// (k, 3) int64 rows: configuration, first point, last point.
pyb::array route(const PlanResult& r) {
  pyb::array_t<std::int64_t> out({pyb::ssize_t(r.route.size()), pyb::ssize_t(3)});
  auto rows = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < r.route.size(); ++k) {
    rows(k, 0) = r.route[k].configuration;
    rows(k, 1) = r.route[k].first;
    rows(k, 2) = r.route[k].last;
  }
  out.attr("setflags")(pyb::arg("write") = false);
  return out;
}

// (n,) int64: the route's configuration per point, -1 in a gap.
pyb::array route_configuration(const PlanResult& r) {
  pyb::array_t<std::int64_t> out(pyb::ssize_t(r.route_configuration.size()));
  for (Eigen::Index i = 0; i < r.route_configuration.size(); ++i) out.mutable_at(i) = r.route_configuration[i];
  out.attr("setflags")(pyb::arg("write") = false);
  return out;
}

pyb::tuple strings(const std::vector<std::string>& texts) {
  pyb::tuple out(texts.size());
  for (std::size_t k = 0; k < texts.size(); ++k) out[k] = pyb::str(texts[k]);
  return out;
}

}  // namespace

void wrap_result(pyb::module_& m) {
  using R = PlanResult;
  pyb::class_<R>(m, "PlanResult", "One plan's result as the core made it; bezga.PlanResult reads it field by field.")
      // the curve
      .def_readonly("order", &R::order)
      .def_readonly("segments", &R::segments)
      .def_property_readonly("control_points", &control_points)
      .def_property_readonly("path", [](const pyb::object& s) { return doubles(s, of(s).path); })
      .def_property_readonly("orientations",
                             [](const pyb::object& s) {
                               const PlanResult& r = of(s);
                               return readonly_view(s, pyb::dtype::of<double>(), {r.orientations.rows(), 3, 3},
                                                    r.orientations.size() ? r.orientations.data() : nullptr);
                             })
      .def_property_readonly("freedom", [](const pyb::object& s) { return doubles(s, of(s).freedom); })
      .def_property_readonly("freedom_control_points",
                             [](const pyb::object& s) { return doubles(s, of(s).freedom_control_points); })
      .def_property_readonly("fraction", [](const pyb::object& s) { return doubles(s, of(s).fraction); })
      .def_property_readonly("fraction_control_points",
                             [](const pyb::object& s) { return doubles(s, of(s).fraction_control_points); })
      // the search
      .def_property_readonly("fitness_history",
                             [](const pyb::object& s) { return doubles(s, of(s).best_fitness_history); })
      .def_property_readonly("mean_fitness_history",
                             [](const pyb::object& s) { return doubles(s, of(s).mean_fitness_history); })
      .def_readonly("best_fitness", &R::best_fitness)
      .def_readonly("best_generation", &R::best_generation)
      .def_readonly("generations_run", &R::generations_run)
      .def_readonly("interrupted", &R::interrupted)
      .def_readonly("evaluations", &R::evaluations)
      // the configurations along the path
      .def_property_readonly("available", [](const pyb::object& s) { return flags(s, of(s).available); })
      .def_property_readonly("available8", [](const pyb::object& s) { return flags(s, of(s).available8); })
      .def_readonly("total_available", &R::total_available)
      .def_readonly("switches", &R::switches)
      .def_readonly("gaps", &R::gaps)
      .def_readonly("feasible", &R::feasible)
      .def_property_readonly("route", &route)
      .def_property_readonly("route_configuration", &route_configuration)
      .def_property_readonly("joint_angles", [](const pyb::object& s) { return doubles(s, of(s).joint_angles); })
      // obstacles
      .def_property_readonly("min_clearance", [](const pyb::object& s) { return doubles(s, of(s).min_clearance); })
      .def_property_readonly("near_obstacle", [](const pyb::object& s) { return flags(s, of(s).near_obstacle); })
      .def_readonly("points_near_obstacles", &R::points_near_obstacles)
      // the status and the figures it was decided from
      .def_property_readonly("status", [](const R& r) { return std::string(to_string(r.status)); })
      .def_readonly("reason", &R::reason)
      .def_property_readonly("verdict_code", [](const R& r) { return r.verdict_code; })
      .def_property_readonly("warnings", [](const R& r) { return strings(r.warnings); })
      .def_readonly("roadmap_time", &R::roadmap_s)
      .def_property_readonly("best_branch", [](const R& r) { return r.check.best_branch; })
      .def_property_readonly("coverage", [](const R& r) { return r.check.coverage; })
      .def_property_readonly("within_precision", [](const R& r) { return r.check.within_precision; })
      .def_property_readonly("clearance", [](const R& r) { return r.check.clearance; })
      .def_property_readonly("clearance_index", [](const R& r) { return r.check.clearance_index; })
      .def_property_readonly("clearance_link", [](const R& r) { return r.check.clearance_link; })
      .def_property_readonly("clearance_box", [](const R& r) { return r.check.clearance_box; })
      .def_property_readonly("tool_clearance", [](const R& r) { return r.check.tool_clearance; })
      .def_property_readonly("capsule_clearance", [](const R& r) { return r.check.capsule_clearance; })
      .def_property_readonly("self_collision_index", [](const R& r) { return r.check.self_collision_index; })
      .def_property_readonly("self_collision_first", [](const R& r) { return r.check.self_collision_first; })
      .def_property_readonly("self_collision_second", [](const R& r) { return r.check.self_collision_second; })
      .def_property_readonly("wrist_margin", [](const R& r) { return r.check.wrist_margin; })
      .def_property_readonly("wrist_margin_index", [](const R& r) { return r.check.wrist_margin_index; })
      .def_property_readonly("min_wrist_margin", [](const R& r) { return r.check.min_wrist_margin; })
      // the run
      .def_property_readonly("objective", [](const R& r) { return std::string(to_string(r.objective)); })
      .def_readonly("wall_time", &R::wall_time_s)
      .def_readonly("threads", &R::threads)
      .def_readonly("seed", &R::seed);
}

}  // namespace bezga::py
