// The planner: scenario and GA settings as plain structs, plan() with the GIL released, progress
// forwarded and Ctrl-C checked once per generation, the result handed back as numpy arrays.
#include <atomic>
#include <memory>

#include "bezga/planning/ga.hpp"
#include "bezga/planning/plan_size.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/status.hpp"
#include "common.hpp"

namespace bezga::py {
namespace {

// A cancel flag Python can raise from any thread while a plan runs.
struct CancelFlag {
  std::atomic<bool> raised{false};
};

// The fields of bezga.PlanResult (python/bezga/result.py), as a dict.
pyb::dict to_dict(const PlanResult& r) {
  pyb::dict d;
  d["order"] = r.order;
  d["segments"] = r.segments;
  // A composite path's stacked control points as (segments, order + 1, 3).
  d["control_points"] = r.segments > 1 ? as_double_array(r.control_points).attr("reshape")(r.segments, r.order + 1, 3)
                                       : pyb::object(as_double_array(r.control_points));
  d["path"] = as_double_array(r.path);
  d["fitness_history"] = as_double_array(r.best_fitness_history);
  d["mean_fitness_history"] = as_double_array(r.mean_fitness_history);
  d["best_fitness"] = r.best_fitness;
  d["best_generation"] = r.best_generation;
  d["generations_run"] = r.generations_run;
  d["interrupted"] = r.interrupted;
  d["available"] = as_bool_array(r.available);
  d["available8"] = as_bool_array(r.available8);
  d["total_available"] = r.total_available;
  d["switches"] = r.switches;
  d["gaps"] = r.gaps;
  d["feasible"] = r.feasible;
  pyb::array_t<std::int64_t> route({pyb::ssize_t(r.route.size()), pyb::ssize_t(3)});
  auto rv = route.mutable_unchecked<2>();
  for (std::size_t k = 0; k < r.route.size(); ++k) {
    rv(k, 0) = r.route[k].configuration;
    rv(k, 1) = r.route[k].first;
    rv(k, 2) = r.route[k].last;
  }
  d["route"] = route;
  pyb::array_t<std::int64_t> per_point(pyb::ssize_t(r.route_configuration.size()));
  for (Eigen::Index i = 0; i < r.route_configuration.size(); ++i) per_point.mutable_at(i) = r.route_configuration[i];
  d["route_configuration"] = per_point;
  d["joint_angles"] = as_double_array(r.joint_angles);
  d["min_clearance"] = as_double_array(r.min_clearance);
  d["near_obstacle"] = as_bool_array(r.near_obstacle);
  d["points_near_obstacles"] = r.points_near_obstacles;
  d["objective"] = std::string(to_string(r.objective));
  d["evaluations"] = r.evaluations;
  d["wall_time"] = r.wall_time_s;
  d["threads"] = r.threads;
  d["seed"] = r.seed;
  d["status"] = to_string(r.status);
  d["reason"] = r.reason;
  d["verdict_code"] = r.verdict_code;
  pyb::tuple warnings(r.warnings.size());
  for (std::size_t k = 0; k < r.warnings.size(); ++k) warnings[k] = pyb::str(r.warnings[k]);
  d["warnings"] = warnings;
  const PathCheck& c = r.check;
  d["best_branch"] = c.best_branch;
  d["coverage"] = c.coverage;
  d["within_precision"] = c.within_precision;
  d["clearance"] = c.clearance;
  d["clearance_index"] = c.clearance_index;
  d["clearance_link"] = c.clearance_link;
  d["clearance_box"] = c.clearance_box;
  d["tool_clearance"] = c.tool_clearance;
  d["wrist_margin"] = c.wrist_margin;
  d["wrist_margin_index"] = c.wrist_margin_index;
  d["min_wrist_margin"] = c.min_wrist_margin;
  d["roadmap_time"] = r.roadmap_s;
  return d;
}

// Runs plan() without the GIL. Once per generation the GIL is taken back just long enough to
// check for Ctrl-C and to call the Python progress callback. Returns (result, exception or
// None): an exception raised meanwhile (KeyboardInterrupt, or one from the callback) stops the
// run and comes back beside the partial result, for the Python layer to raise with it attached.
pyb::tuple plan(const Planner& planner, int order, int segments, const pyb::object& progress, CancelFlag& cancel) {
  pyb::object pending = pyb::none();
  const ProgressFn forward = [&](int generation, double best, double mean) -> bool {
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
  PlanResult result;
  {
    pyb::gil_scoped_release release;
    result = planner.plan(order, segments, forward, &cancel.raised);
  }
  return pyb::make_tuple(to_dict(result), pending);
}

}  // namespace

void wrap_planner(pyb::module_& m) {
  m.attr("MAX_POINTS") = kMaxPoints;
  m.attr("DEFAULT_MIN_WRIST_MARGIN") = kDefaultMinWristMargin;
  pyb::tuple names(3);
  for (const Status s : {Status::executable, Status::infeasible, Status::not_found})
    names[static_cast<std::size_t>(s)] = pyb::str(to_string(s));
  m.attr("STATUSES") = names;  // the status names, from the core's one table  // Scenario.points and straight_line()
                               // check it before allocating
  // The estimate Planner::plan checks before allocating (cpp/src/memory.cpp), for the CLI's early refusal.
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
      .def_readwrite("max", &Box::max);

  pyb::class_<Scenario>(m, "Scenario")
      .def(pyb::init<>())
      .def_readwrite("start", &Scenario::start)
      .def_readwrite("goal", &Scenario::goal)
      .def_readwrite("rpy", &Scenario::rpy)
      .def_readwrite("goal_rpy", &Scenario::goal_rpy)
      .def_readwrite("points", &Scenario::points)
      .def_readwrite("arc_length", &Scenario::arc_length)
      .def_readwrite("obstacles", &Scenario::obstacles)
      .def_readwrite("safe_distance", &Scenario::safe_distance)
      .def_readwrite("reduction", &Scenario::reduction)
      .def_readwrite("min_wrist_margin", &Scenario::min_wrist_margin);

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
          [](GAConfig& c, const std::string& name) { c.mutation_operator = parse_mutation_operator(name); });

  pyb::class_<CancelFlag>(m, "CancelFlag")
      .def(pyb::init<>())
      .def("set", [](CancelFlag& f) { f.raised = true; })
      .def("clear", [](CancelFlag& f) { f.raised = false; })
      .def("is_set", [](const CancelFlag& f) { return f.raised.load(); });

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
            return to_dict(r);
          },
          pyb::arg("control_points"))
      .def("straight_line", [](const Planner& p) {
        PlanResult r;
        {
          pyb::gil_scoped_release release;
          r = p.straight_line();
        }
        return to_dict(r);
      });
}

}  // namespace bezga::py
