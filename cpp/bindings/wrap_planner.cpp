// The planner: scenario and GA settings as plain structs with the core's own validate(), plan()
// with the GIL released, progress forwarded and Ctrl-C checked once per generation, the result
// handed back as the bound PlanResult (wrap_result.cpp).
#include <algorithm>
#include <array>
#include <atomic>
#include <memory>
#include <utility>

#include "bezga/planning/ga.hpp"
#include "bezga/planning/plan_size.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/redundant_plan.hpp"
#include "bezga/planning/status.hpp"
#include "common.hpp"
#include "report_dict.hpp"

namespace bezga::py {
namespace {

// A cancel flag Python can raise from any thread while a plan runs.
struct CancelFlag {
  std::atomic<bool> raised{false};
};

// Once per generation the GIL is taken back just long enough to check for Ctrl-C and to call the
// Python progress callback; an exception raised meanwhile stops the run and is kept in `pending`.
ProgressFn forwarding(const pyb::object& progress, pyb::object& pending) {
  return [&progress, &pending](int generation, double best, double mean) -> bool {
    pyb::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw pyb::error_already_set();
      if (!progress.is_none()) {
        const pyb::object answer = progress(generation, best, mean);
        if (answer.is(pyb::bool_(false))) return false;
      }
    } catch (pyb::error_already_set& e) {
      pending = e.value();
      return false;
    }
    return true;
  };
}

// Runs plan() without the GIL, progress forwarded (above). Returns (result, exception or None):
// an exception raised meanwhile (KeyboardInterrupt, or one from the callback) stops the run and
// comes back beside the partial result, for the Python layer to raise with it attached.
pyb::tuple plan(const Planner& planner, int order, int segments, const pyb::object& progress, CancelFlag& cancel) {
  pyb::object pending = pyb::none();
  const ProgressFn forward = forwarding(progress, pending);
  PlanResult result;
  {
    pyb::gil_scoped_release release;
    result = planner.plan(order, segments, forward, &cancel.raised);
  }
  return pyb::make_tuple(std::move(result), pending);
}

// plan_redundant (redundant_plan.hpp) as plan() runs the planner: (the result's fields as a dict,
// exception or None). The dict: plan (the bound PlanResult), analysis (report_dict), joints,
// redundancy, orientations (n, 3, 3), max_joint_step, largest_redundancy_step, status, reason, warnings.
pyb::tuple plan_redundant_py(const RedundantArm& arm, const Scenario& scenario, const GAConfig& config, int order,
                             int segments, const pyb::object& progress, CancelFlag& cancel) {
  pyb::object pending = pyb::none();
  const ProgressFn forward = forwarding(progress, pending);
  RedundantPlanResult r;
  {
    pyb::gil_scoped_release release;
    r = plan_redundant(arm, scenario, config, order, segments, forward, &cancel.raised);
  }
  pyb::dict d;
  const pyb::ssize_t n = r.joints.rows();
  d["analysis"] = report_dict(r.analysis);
  d["joints"] = as_double_array(r.joints);
  d["redundancy"] = as_double_array(r.redundancy);
  pyb::array_t<double> rotations({n, pyb::ssize_t(3), pyb::ssize_t(3)});
  std::copy(r.orientations.data(), r.orientations.data() + r.orientations.size(), rotations.mutable_data());
  d["orientations"] = rotations;
  d["max_joint_step"] = r.max_joint_step;
  d["largest_redundancy_step"] = r.largest_redundancy_step;
  d["status"] = std::string(to_string(r.status));
  d["reason"] = r.reason;
  d["warnings"] = r.warnings;
  d["plan"] = std::move(r.plan);
  return pyb::make_tuple(d, pending);
}

}  // namespace

void wrap_planner(pyb::module_& m) {
  m.attr("MAX_POINTS") = kMaxPoints;
  m.attr("MAX_THREADS") = kMaxThreads;
  m.attr("DEFAULT_MIN_WRIST_MARGIN") = kDefaultMinWristMargin;
  pyb::tuple names(3);
  for (const Status s : {Status::executable, Status::infeasible, Status::not_found})
    names[static_cast<std::size_t>(s)] = pyb::str(to_string(s));
  m.attr("STATUSES") = names;  // the status names, from the core's one table
  pyb::tuple objectives(2);
  for (const ObjectiveKind k : {ObjectiveKind::paper, ObjectiveKind::executable})
    objectives[static_cast<std::size_t>(k)] = pyb::str(to_string(k));
  m.attr("OBJECTIVES") = objectives;  // the objective names, from the core's one table
  // The estimate Planner::plan checks before allocating (plan_size.hpp), for the CLI's early refusal.
  m.def("plan_memory_bytes", &plan_memory_bytes, pyb::arg("population"), pyb::arg("order"), pyb::arg("points"),
        pyb::arg("threads"));
  m.def(
      "resolve_threads",
      [](int threads) {
        GAConfig c;
        c.threads = threads;
        return resolve_threads(c);
      },
      pyb::arg("threads"),
      "The GA threads a run uses: threads, or OpenMP's default (OMP_NUM_THREADS) for 0, at most 1024.");

  m.attr("MAX_OBSTACLE_COORDINATE") = kMaxObstacleCoordinate;
  pyb::class_<Box>(m, "Box")
      .def(pyb::init([](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
             return Box{lo, hi};
           }),
           pyb::arg("min"), pyb::arg("max"))
      .def_readwrite("min", &Box::min)
      .def_readwrite("max", &Box::max)
      .def(
          "validate", [](const Box& b) { validate(b); },
          "ValueError naming the corner unless every coordinate is finite, at most MAX_OBSTACLE_COORDINATE "
          "in magnitude, and min <= max on every axis.");

  pyb::class_<Scenario>(m, "Scenario")
      .def(pyb::init<>())
      .def_readwrite("start", &Scenario::start)
      .def_readwrite("goal", &Scenario::goal)
      .def_readwrite("rpy", &Scenario::rpy)
      .def_readwrite("goal_rpy", &Scenario::goal_rpy)
      .def_readwrite("points", &Scenario::points)
      .def_readwrite("arc_length", &Scenario::arc_length)
      .def_readwrite("obstacles", &Scenario::obstacles)
      .def_property(
          "cell", [](const Scenario& s) { return std::const_pointer_cast<Cell>(s.cell); },
          [](Scenario& s, std::shared_ptr<Cell> c) { s.cell = std::move(c); })
      .def_readwrite("safe_distance", &Scenario::safe_distance)
      .def_readwrite("reduction", &Scenario::reduction)
      .def_readwrite("min_wrist_margin", &Scenario::min_wrist_margin)
      .def_readwrite("free_axis_rotation", &Scenario::free_axis_rotation)
      .def_readwrite("tilt_tolerance", &Scenario::tilt_tolerance)
      .def("has_orientation_freedom", [](const Scenario& s) { return has_orientation_freedom(s); })
      .def(
          "validate", [](const Scenario& s) { validate(s); },
          "ValueError naming the field (scenario.points, ...) unless the scenario is valid; the checks that need "
          "no robot (Planner checks start and goal against the robot).");

  pyb::class_<GAConfig>(m, "GAConfig")
      .def(pyb::init<>())
      .def_readwrite("population", &GAConfig::population)
      .def_readwrite("generations", &GAConfig::generations)
      .def_readwrite("crossover", &GAConfig::crossover)
      .def_readwrite("mutation", &GAConfig::mutation)
      .def_readwrite("tournament", &GAConfig::tournament)
      .def_readwrite("elite", &GAConfig::elite)
      .def_readwrite("bounds", &GAConfig::bounds)
      .def_readwrite("seed", &GAConfig::seed)
      .def_readwrite("early_stop", &GAConfig::early_stop)
      .def_readwrite("mutation_sigma", &GAConfig::mutation_sigma)
      .def_readwrite("threads", &GAConfig::threads)
      .def_property(
          "objective", [](const GAConfig& c) { return std::string(to_string(c.objective)); },
          [](GAConfig& c, const std::string& name) { c.objective = parse_objective_kind(name); })
      .def_readwrite("refine", &GAConfig::refine)
      .def_property(
          "mutation_operator", [](const GAConfig& c) { return std::string(to_string(c.mutation_operator)); },
          [](GAConfig& c, const std::string& name) { c.mutation_operator = parse_mutation_operator(name); })
      .def(
          "validate", [](const GAConfig& c) { validate(c); }, "ValueError naming the field (ga.population, ...).");

  pyb::class_<CancelFlag>(m, "CancelFlag")
      .def(pyb::init<>())
      .def("set", [](CancelFlag& f) { f.raised = true; })
      .def("clear", [](CancelFlag& f) { f.raised = false; })
      .def("is_set", [](const CancelFlag& f) { return f.raised.load(); });

  m.def("plan_redundant", &plan_redundant_py, pyb::arg("arm"), pyb::arg("scenario"), pyb::arg("config"),
        pyb::arg("order"), pyb::arg("segments"), pyb::arg("progress"), pyb::arg("cancel"));
  m.def(
      "joint7_turn_interval",
      [](double lower, double upper, double turn) {
        const std::array<double, 2> r = joint7_turn_interval(lower, upper, turn);
        return pyb::make_tuple(r[0], r[1]);
      },
      pyb::arg("lower"), pyb::arg("upper"), pyb::arg("turn"));

  pyb::class_<Planner>(m, "Planner")
      .def(pyb::init<Robot, Scenario, GAConfig>(), pyb::arg("robot"), pyb::arg("scenario"), pyb::arg("config"))
      .def("plan", &plan, pyb::arg("order"), pyb::arg("segments"), pyb::arg("progress"), pyb::arg("cancel"))
      .def(
          "evaluate",
          [](const Planner& p, const Eigen::Ref<const Points>& control_points) {
            PlanResult r;
            {
              pyb::gil_scoped_release release;
              r = p.evaluate(control_points);
            }
            return r;
          },
          pyb::arg("control_points"))
      .def("straight_line",
           [](const Planner& p) {
             PlanResult r;
             {
               pyb::gil_scoped_release release;
               r = p.straight_line();
             }
             return r;
           })
      .def(
          "plan_without_roadmap",
          [](const Planner& p, int order) {
            PlanResult r;
            {
              pyb::gil_scoped_release release;
              r = p.plan_without_roadmap(order);
            }
            return r;
          },
          pyb::arg("order"));
}

}  // namespace bezga::py
