#include "bezga/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <utility>

#include <omp.h>

#include "bezga/core/error.hpp"
#include "bezga/geometry/composite.hpp"
#include "bezga/planning/freedom_genes.hpp"
#include "bezga/planning/objective.hpp"
#include "bezga/planning/objective_executable.hpp"
#include "bezga/planning/plan_size.hpp"
#include "bezga/planning/roadmap.hpp"
#include "bezga/planning/status.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

// The rounding a rotation's axis may carry beyond the tilt tolerance, rad.
constexpr double kTiltSlack = 1e-9;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The straight line from A to B as a curve of this order (control points evenly spaced on it).
Points line_of_order(const Scenario& scenario, int order) {
  Points cp(order + 1, 3);
  for (int j = 0; j <= order; ++j)
    cp.row(j) = (scenario.start + (scenario.goal - scenario.start) * (static_cast<double>(j) / order)).transpose();
  return cp;
}

// Appends the warnings not there yet (each once).
void add_warnings(std::vector<std::string>& to, const std::vector<std::string>& more) {
  for (const std::string& w : more)
    if (std::find(to.begin(), to.end(), w) == to.end()) to.push_back(w);
}

// The orientation a result was analysed along: one rotation per point with orientation freedom.
OrientationPath orientation_of(const PlanResult& r, const Scenario& scenario) {
  if (r.freedom.rows() == 0 && r.fraction.size() == 0) return orientation_path(scenario);
  std::vector<Eigen::Matrix3d> samples(static_cast<std::size_t>(r.orientations.rows()));
  for (Eigen::Index i = 0; i < r.orientations.rows(); ++i)
    samples[static_cast<std::size_t>(i)] =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.orientations.row(i).data());
  return OrientationPath::sampled(std::move(samples));
}

// Does the task's freedom allow the nominal rotation (angle 0 within [lo, hi], or no free angle)?
bool allows_nominal_rotation(const Scenario& s) {
  return !s.free_axis_rotation || ((*s.free_axis_rotation)[0] <= 0 && 0 <= (*s.free_axis_rotation)[1]);
}

// Does the executable objective's plan of this changing orientation ask the roadmap's orientation
// layers (and carry the slerp fraction as a curve)? Not with a free rotation about the tool axis
// the layers do not search (roadmap_searches_tilt).
bool plans_over_layers(const Robot& robot, const Scenario& s, ObjectiveKind kind) {
  return kind == ObjectiveKind::executable && !orientation_path(s).fixed() && roadmap_searches_tilt(robot, s);
}

std::vector<double> inner_genes(const Points& cp) {
  std::vector<double> genes;
  for (Eigen::Index j = 1; j + 1 < cp.rows(); ++j)
    for (int c = 0; c < 3; ++c) genes.push_back(cp(j, c));
  return genes;
}

}  // namespace

Planner::Planner(Robot robot, Scenario scenario, GAConfig config)
    : robot_(std::move(robot)), scenario_(std::move(scenario)), config_(std::move(config)) {
  validate(scenario_, robot_);
  validate(config_);
}

PlanResult Planner::plan(int order, const ProgressFn& progress, const std::atomic<bool>* cancel) const {
  return plan(order, kSegmentsDefault, progress, cancel);
}

namespace {

struct Chain {
  int segments = 0;
  Points control_points, path;
};

// k segments of the objective's order through k + 1 waypoints equally spaced in arc length on
// the polyline, sampled at the scenario's points by parameter (the status judges it, not the fitness).
Chain chain_through(const Objective& objective, const Points& polyline, int k) {
  Chain c;
  c.segments = k;
  c.control_points = c2_spline(resample_polyline(polyline, k + 1), objective.order());
  c.path = sample_composite(c.control_points, k, objective.points());
  return c;
}

// The polyline itself as a chain of straight segments of this order (one per edge, the control
// points evenly spaced on it), its path the polyline sampled by arc length at `points` points, as
// the roadmap's check walks it; none when it has more edges than a chain holds or an edge of length 0.
std::optional<Chain> polyline_itself(const Points& polyline, int order, int points) {
  const Eigen::Index edges = polyline.rows() - 1;
  if (edges < 2 || edges > kMaxSegments || edges > points - 1) return std::nullopt;
  Chain c;
  c.segments = static_cast<int>(edges);
  c.control_points.resize(edges * (order + 1), 3);
  for (Eigen::Index s = 0; s < edges; ++s) {
    if (!((polyline.row(s + 1) - polyline.row(s)).norm() > 0)) return std::nullopt;
    for (int j = 0; j <= order; ++j)
      c.control_points.row(s * (order + 1) + j) =
          polyline.row(s) + (polyline.row(s + 1) - polyline.row(s)) * (static_cast<double>(j) / order);
  }
  c.path = resample_polyline(polyline, points);
  return c;
}

}  // namespace

// With orientation freedom that allows the nominal rotation, a path at that one rotation is an
// answer too, and the fixed-orientation planner has what the search over the freedom lacks (C2
// chains through the roadmap's polyline). So when the search over the freedom finds nothing, the
// fixed-orientation plan gets its turn, and an executable path it finds is the answer, its angle
// (and tilt) held at 0 and checked again under the task's own scenario.
PlanResult Planner::plan(int order, int segments, const ProgressFn& progress, const std::atomic<bool>* cancel) const {
  PlanResult searched = plan_searched(order, segments, progress, cancel);
  // A changing orientation the layers' search did not plan: the GA at the scenario's own slerp,
  // as before the layers, so that no path that plan found is lost.
  if (searched.status == Status::not_found && !searched.interrupted && order > 1 &&
      plans_over_layers(robot_, scenario_, config_.objective)) {
    PlanResult slerp = plan_without_roadmap(order, progress, cancel);
    if (slerp.status != Status::executable) return searched;
    slerp.verdict_code = searched.verdict_code;
    slerp.roadmap_s = searched.roadmap_s;
    add_warnings(slerp.warnings, searched.warnings);
    slerp.evaluations += searched.evaluations;
    slerp.wall_time_s += searched.wall_time_s;
    slerp.reason +=
        "; found by the GA at the scenario's own slerp from rpy to goal_rpy: the search over the "
        "orientation layers' corridor found no executable path";
    return slerp;
  }
  if (searched.status != Status::not_found || searched.interrupted || !has_orientation_freedom(scenario_) ||
      !allows_nominal_rotation(scenario_) || config_.objective != ObjectiveKind::executable ||
      !orientation_path(scenario_).fixed())
    return searched;
  Scenario nominal = scenario_;
  nominal.free_axis_rotation.reset();
  nominal.tilt_tolerance = 0;
  PlanResult held =
      Planner(robot_, nominal, config_).plan_searched(order, segments == 1 ? 1 : kSegmentsDefault, progress, cancel);
  if (held.status != Status::executable) return searched;
  const std::size_t how_at = held.reason.find(';');  // how it was found, after the check's own words
  const std::string how = how_at == std::string::npos ? "" : held.reason.substr(how_at);
  held.freedom = Points::Zero(held.path.rows(), 3);
  held.freedom_control_points = Points::Zero(held.order + 1, 3);
  held.evaluations += searched.evaluations;
  held.wall_time_s += searched.wall_time_s;
  label(held);
  if (held.status != Status::executable) return searched;
  held.reason += how +
                 "; the rotation about the tool axis held at the nominal (0 in the free interval): the search "
                 "over the orientation freedom found no executable path";
  return held;
}

PlanResult Planner::plan_without_roadmap(int order, const ProgressFn& progress, const std::atomic<bool>* cancel) const {
  check_order(order);
  if (order < 2) throw_invalid("plan_without_roadmap needs order 2 to 10 (order 1 has no genes), got ", order);
  const auto t0 = std::chrono::steady_clock::now();
  check_plan_memory(config_, scenario_, order, resolve_threads(config_));
  const std::unique_ptr<Objective> objective = make_objective(config_.objective, robot_, scenario_, order);
  return finish(*objective, run_ga(*objective, config_, progress, cancel), t0);
}

PlanResult Planner::plan_searched(int order, int segments, const ProgressFn& progress,
                                  const std::atomic<bool>* cancel) const {
  check_order(order);
  if (segments < kSegmentsDefault || segments > kMaxSegments)
    throw_invalid("segments must be \"auto\" (", kSegmentsAuto, "), the default (", kSegmentsDefault,
                  ") or between 1 and ", kMaxSegments, ", got ", segments);
  const bool freedom = has_orientation_freedom(scenario_);
  // Composite chains follow the roadmap's polyline at the scenario's one rotation.
  const bool has_chains =
      config_.objective == ObjectiveKind::executable && orientation_path(scenario_).fixed() && !freedom;
  if (segments == kSegmentsDefault) segments = has_chains ? kSegmentsAuto : 1;
  if (segments == kSegmentsAuto && !has_chains) segments = 1;
  if (segments > 1) {
    if (!has_chains)
      throw_invalid("segments = ", segments,
                    " needs the executable objective at a fixed orientation without orientation freedom (a "
                    "composite path follows the roadmap), got objective \"",
                    to_string(config_.objective), "\"",
                    config_.objective != ObjectiveKind::executable ? ""
                    : freedom                                      ? " with orientation freedom"
                                                                   : " with an orientation that changes");
    if (order < 3) throw_invalid("segments = ", segments, " needs order >= 3 (segments joined C2), got order ", order);
    if (segments > scenario_.points - 1)
      throw_invalid("segments must be at most scenario.points - 1 = ", scenario_.points - 1, ", got ", segments);
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (order == 1 && !freedom) {
    PlanResult r = straight_line();
    r.seed = config_.seed;
    r.wall_time_s = seconds_since(t0);
    return r;
  }
  // Refused before anything is allocated: a plan that cannot fit is bad input, not std::bad_alloc.
  check_plan_memory(config_, scenario_, order, resolve_threads(config_));
  const bool layered = plans_over_layers(robot_, scenario_, config_.objective);
  const std::unique_ptr<Objective> chosen = make_objective(config_.objective, robot_, scenario_, order, layered);
  const Objective& objective = *chosen;
  const bool answer =
      config_.objective == ObjectiveKind::executable && (orientation_path(scenario_).fixed() || layered);
  if (!answer) return finish(objective, run_ga(objective, config_, progress, cancel), t0);

  // The executable objective asks the roadmap first (roadmap.hpp).
  const auto t_roadmap = std::chrono::steady_clock::now();
  // A tilt: the roadmap answers for the untilted axis first (one grid per orientation, where the
  // tilt layers have 17; a path it finds is one the tilt allows). Where that finds none, the tilt
  // layers where the roadmap searches them (roadmap_searches_tilt): a tilted path, or a verdict
  // proved over every profile through the cone's layers. Elsewhere the untilted verdict stands,
  // covering only that part of the freedom.
  Scenario untilted = scenario_;
  untilted.tilt_tolerance = 0;
  RoadmapResult map = plan_roadmap(robot_, untilted);
  if (scenario_.tilt_tolerance > 0 && !map.solvable) {
    if (roadmap_searches_tilt(robot_, scenario_)) {
      map = plan_roadmap(robot_, scenario_);
    } else {
      map.covers_freedom = false;
      map.reason = "without the tilt tolerance: " + map.reason;
    }
  }
  const double roadmap_s = seconds_since(t_roadmap);
  // The roadmap's part of a result: its code, time and warnings; the status is the path's.
  const auto from_roadmap = [&](PlanResult& r) {
    r.verdict_code = to_string(map.code);
    r.roadmap_s = roadmap_s;
    add_warnings(r.warnings, map.warnings);
    r.seed = config_.seed;
    r.threads = config_.threads > 0 ? config_.threads : r.threads;
    r.wall_time_s = seconds_since(t0);
  };
  // "unresolved": the roadmap proved nothing (its paths all failed the check); the GA then starts
  // from the last of them, and the answer is "executable" or "not-found", never "infeasible".
  // With orientation freedom a verdict counts only when it covers the whole freedom
  // (RoadmapResult::covers_freedom); else the GA searches from the straight line and the best angle.
  const bool verdict_over_freedom = !freedom || map.covers_freedom;
  if (!map.solvable && !verdict_over_freedom) {
    map.path = line_of_order(scenario_, 1);
    map.freedom.resize(0, 3);
    map.reason =
        "the roadmap's verdict holds at its sampled fixed rotations only, not for a rotation that changes "
        "along the path: " +
        map.reason;
  }
  if (!map.solvable && map.code != VerdictCode::unresolved && verdict_over_freedom) {
    PlanResult r = objective.analyse(line_of_order(scenario_, order));
    label(r);
    from_roadmap(r);
    if (r.status == Status::executable)  // the analysis overrules a proof its own path refutes
      r.warnings.push_back("the roadmap answered infeasible (" + map.reason + "), but the straight line is executable");
    else
      r.status = Status::infeasible, r.reason = map.reason;
    return r;
  }
  const std::string corridor = map.solvable ? "the roadmap found a corridor (" + map.reason + ")"
                                            : "the roadmap could not decide (" + map.reason + ")";
  const std::string from_where = map.solvable || verdict_over_freedom ? "the roadmap's corridor" : "the straight line";
  const auto found_by = [&](PlanResult& r, const std::string& how) {
    from_roadmap(r);
    r.reason = r.status == Status::executable ? r.reason + "; " + how : r.reason + "; " + corridor + ", but " + how;
  };
  const std::string segment_text = " order-" + std::to_string(order) + " segments through its polyline";
  if (segments > 1) {
    const Chain c = chain_through(objective, map.path, segments);
    PlanResult r = objective.analyse_path(c.path, c.control_points, c.segments);
    r.evaluations = 1;
    label(r);
    found_by(r, r.status == Status::executable
                    ? "a C2 chain of " + std::to_string(segments) + segment_text
                    : "the C2 chain of " + std::to_string(segments) + segment_text + " is not executable");
    return r;
  }
  // Stop once the best path is in the objective's top tier (clearance >= delta, wrist margin >=
  // the minimum) and the status takes it (the check between samples); else the GA keeps searching.
  const double stop_at = config_.refine ? std::numeric_limits<double>::infinity() : 2.0;
  struct Accepted {  // the last genes the accept test took, and its check (kept for finish)
    std::vector<double> genes;
    PathCheck check;
  } accepted;
  const auto executable_genes = [&](const std::vector<double>& genes) {
    const PlanResult analysed = objective.analyse_genes(genes.data());
    PathCheck check = check_path(robot_, scenario_, analysed.path, orientation_of(analysed, scenario_));
    const bool executable = check.status == Status::executable;
    if (executable) accepted = Accepted{genes, std::move(check)};
    return executable;
  };
  // Seeds: the least-squares fit of the roadmap's polyline, then perturbations of it.
  const Points fit = fit_bezier(map.path, order);
  std::vector<std::vector<double>> seeds{inner_genes(fit)};
  if (freedom) {
    // A corridor the roadmap found without a profile holds at the nominal rotation (angle 0).
    const Points profile = map.solvable && map.freedom.rows() == 0 && allows_nominal_rotation(scenario_)
                               ? Points(Points::Zero(map.path.rows(), 3))
                               : Points(map.freedom);
    const std::vector<double> angle_genes =
        encode_freedom(scenario_, seed_freedom(robot_, scenario_, order, map.path, profile));
    seeds[0].insert(seeds[0].end(), angle_genes.begin(), angle_genes.end());
  }
  if (objective.has_fraction()) {  // the layers' fraction per vertex (none: the scenario's slerp)
    const std::vector<double> fraction_genes = encode_fraction(seed_fraction(order, map.path, map.fractions));
    seeds[0].insert(seeds[0].end(), fraction_genes.begin(), fraction_genes.end());
  }
  {
    const std::unique_ptr<Workspace> ws = objective.make_workspace();
    const double f = objective.evaluate(seeds[0].data(), *ws);
    if (f >= stop_at) {
      PlanResult r = objective.analyse_genes(seeds[0].data());
      label(r);
      if (r.status == Status::executable) {
        r.evaluations = 1;
        found_by(r, "the least-squares fit of " + from_where);
        return r;
      }
    }
  }
  GaRandom rng(config_.seed ^ 0x9e3779b97f4a7c15ULL);  // apart from the GA's own stream
  const int perturbed = std::max(0, config_.population / 2 - 1);
  for (int s = 0; s < perturbed; ++s) {
    std::vector<double> genes = seeds[0];
    const double sigma = 0.005 * (1 + s % 8);  // m: 5 mm to 4 cm
    for (double& g : genes) g += sigma * rng.normal();
    seeds.push_back(std::move(genes));
  }
  // With orientation freedom a perturbation of the fit is often executable where the fit is not:
  // each is tried in turn, under the GA's own accept test, before a whole generation is spent.
  if (freedom) {
    const std::unique_ptr<Workspace> ws = objective.make_workspace();
    for (std::size_t s = 1; s < seeds.size() && !(cancel && cancel->load()); ++s) {
      if (objective.evaluate(seeds[s].data(), *ws) < stop_at || !executable_genes(seeds[s])) continue;
      PlanResult r = objective.analyse_genes(seeds[s].data());
      label(r, &accepted.check);
      r.evaluations = static_cast<std::int64_t>(s) + 1;
      found_by(r, "a perturbation of the least-squares fit of " + from_where);
      return r;
    }
  }
  // The gene box must hold the roadmap's corridor, or the seeds would be clipped off it.
  GAConfig config = config_;
  config.bounds = std::max({config.bounds, map.path.cwiseAbs().maxCoeff() + 0.05,
                            freedom || objective.has_fraction() ? kFreedomGeneScale : 0.0});
  const GAResult ga = run_ga_from(objective, config, seeds, stop_at, progress, cancel, executable_genes);
  const bool known = !accepted.genes.empty() && accepted.genes == ga.best_genes;
  PlanResult r = finish(objective, ga, t0, known ? &accepted.check : nullptr);
  if (r.status == Status::executable || segments == 1 || ga.interrupted) {
    found_by(r, r.status == Status::executable
                    ? "found by the GA from " + from_where
                    : "the best Bezier curve of order " + std::to_string(order) + " the GA found is not executable");
    return r;
  }
  // auto: the one curve is not executable; C2 chains through the roadmap's polyline.
  const int chain_order = std::max(order, 3);
  const std::unique_ptr<Objective> chain_made =
      chain_order == order ? nullptr : make_objective(config_.objective, robot_, scenario_, chain_order);
  const Objective& chain_objective = chain_made ? *chain_made : objective;
  int tried = 0, last = 0;
  for (const int k : {2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256}) {
    if (k > scenario_.points - 1) break;
    const Chain c = chain_through(chain_objective, map.path, k);
    ++tried;
    last = k;
    const PathCheck check = check_path(robot_, scenario_, c.path);
    if (check.status != Status::executable) continue;
    PlanResult chain = chain_objective.analyse_path(c.path, c.control_points, c.segments);
    chain.evaluations = r.evaluations + tried;
    chain.threads = r.threads;
    label(chain, &check);
    found_by(chain, "one curve of order " + std::to_string(order) + " was not executable, a C2 chain of " +
                        std::to_string(c.segments) + " order-" + std::to_string(chain_order) +
                        " segments through the roadmap's polyline is");
    return chain;
  }
  if (const std::optional<Chain> line =
          map.solvable ? polyline_itself(map.path, chain_order, scenario_.points) : std::nullopt) {
    // What the roadmap's check walked: a path through the wrist singularity on a straight line
    // through a point of it, which no smooth curve near it keeps (the wrist would turn by pi).
    const PathCheck check = check_path(robot_, scenario_, line->path);
    ++tried;
    if (check.status == Status::executable) {
      PlanResult chain = chain_objective.analyse_path(line->path, line->control_points, line->segments);
      chain.evaluations = r.evaluations + tried;
      chain.threads = r.threads;
      label(chain, &check);
      found_by(chain, "neither one curve of order " + std::to_string(order) +
                          " nor a C2 chain was executable, the roadmap's polyline itself is (" +
                          std::to_string(line->segments) + " straight segments, sampled by arc length)");
      return chain;
    }
  }
  r.evaluations += tried;
  found_by(r, "neither the best Bezier curve of order " + std::to_string(order) +
                  " the GA found nor a C2 chain of up to " + std::to_string(last) +
                  " segments through its polyline is executable");
  return r;
}

PlanResult Planner::finish(const Objective& objective, const GAResult& ga, std::chrono::steady_clock::time_point t0,
                           const PathCheck* known) const {
  PlanResult r = objective.analyse_genes(ga.best_genes.data());
  // r.best_fitness is recomputed from the same control points by the same code: it equals
  // ga.best_fitness bit for bit (the tests check it).
  r.best_fitness_history =
      Eigen::Map<const Eigen::VectorXd>(ga.best_history.data(), static_cast<Eigen::Index>(ga.best_history.size()));
  r.mean_fitness_history =
      Eigen::Map<const Eigen::VectorXd>(ga.mean_history.data(), static_cast<Eigen::Index>(ga.mean_history.size()));
  r.best_generation = ga.best_generation;
  r.generations_run = ga.generations_run;
  r.interrupted = ga.interrupted;
  r.evaluations = ga.evaluations;
  r.threads = ga.threads;
  r.seed = config_.seed;
  label(r, known);
  r.wall_time_s = seconds_since(t0);
  return r;
}

PlanResult Planner::evaluate(const Eigen::Ref<const Points>& control_points) const {
  const auto t0 = std::chrono::steady_clock::now();
  const int order = check_control_points(control_points);
  PlanResult r = make_objective(config_.objective, robot_, scenario_, order)->analyse(control_points);
  r.evaluations = 1;
  r.seed = config_.seed;
  label(r);
  r.wall_time_s = seconds_since(t0);
  return r;
}

void Planner::label(PlanResult& r, const PathCheck* known) const {
  r.scenario = scenario_;
  r.check = known ? *known
            : r.freedom.rows() > 0 || r.fraction.size() > 0
                ? check_path(robot_, scenario_, r.path, orientation_of(r, scenario_))
                : check_path(robot_, scenario_, r.path);
  r.status = r.check.status;
  r.reason = r.check.reason;
  add_warnings(r.warnings, r.check.warnings);
  // A path with its own rotations must keep the tool axis within the task's tilt tolerance, at the
  // samples and between them (freedom_genes.hpp, largest_axis_tilt).
  if (r.status == Status::executable && (r.freedom.rows() > 0 || r.fraction.size() > 0)) {
    const AxisTilt tilt = largest_axis_tilt(scenario_, r.orientations, r.fraction);
    if (tilt.largest > scenario_.tilt_tolerance + kTiltSlack) {
      r.status = Status::not_found;
      r.reason = "the tool axis tilts " + detail::significant(tilt.largest, 3) +
                 " rad from its nominal direction at point " + std::to_string(tilt.index) +
                 ", beyond the tilt tolerance of " + detail::shortest(scenario_.tilt_tolerance) + " rad";
    }
  }
}

PlanResult Planner::straight_line() const {
  Points line(2, 3);
  line.row(0) = scenario_.start.transpose();
  line.row(1) = scenario_.goal.transpose();
  return evaluate(line);
}

}  // namespace bezga
