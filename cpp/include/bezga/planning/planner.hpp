#pragma once
// The seed's method end to end: a robot, a scenario and the GA settings; plan(order) runs the
// GA over the inner control points of a Bézier curve of that order with the objective that GAConfig::objective names
// and returns the best curve's full analysis.
//
//   bezga::Planner planner(bezga::Robot::preset("paper-limited"), bezga::Scenario{}, bezga::GAConfig{});
//   bezga::PlanResult best = planner.plan(3);
//   bezga::PlanResult line = planner.straight_line();
#include <atomic>
#include <chrono>

#include "bezga/geometry/bezier.hpp"
#include "bezga/kinematics/robot.hpp"
#include "bezga/planning/ga.hpp"
#include "bezga/planning/result.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga {

constexpr int kSegmentsDefault = -1;
constexpr int kSegmentsAuto = 0;

class Planner {
 public:
  // Validates the scenario against the robot and the GA settings; throws InvalidArgument.
  Planner(Robot robot, Scenario scenario, GAConfig config = {});

  const Robot& robot() const { return robot_; }
  const Scenario& scenario() const { return scenario_; }
  const GAConfig& config() const { return config_; }

  // Every result carries its scenario and the status of its path (status.hpp: executable or
  // not-found from the analysis of the returned path; infeasible only from the roadmap), with
  // its reason and warnings; the seed's objective's search and fitness are unchanged.
  // With GAConfig::objective == "executable" at a fixed orientation, plan() asks the roadmap
  // (roadmap.hpp) first: unsolvable -> status "infeasible" at once (the straight line's
  // analysis, no GA run; should that line be executable after all, it is "executable" with a
  // warning); solvable -> the GA starts from the least-squares fit of its polyline plus
  // perturbations (the gene bounds widened to hold that path when it leaves them) and stops
  // once the best path is in the objective's top tier and its status is "executable" (unless
  // GAConfig::refine); status "executable" or "not-found". With orientation freedom the
  // perturbations are first judged one by one, in order, by the same test, and the first that
  // passes is the answer before a generation runs (the fit's and the GA's stream, so the same
  // seed gives the same answer whatever the thread count).
  // A changing orientation (goal_rpy another rotation than rpy) with the executable objective asks
  // the roadmap's orientation layers the same way (docs/roadmap.md, "Orientation layers"): their
  // verdict, proved over every rising profile through the layers, ends the plan "infeasible";
  // their answer seeds the GA, whose path carries the slerp fraction as its own rising curve
  // (freedom_genes.hpp, decode_fraction; PlanResult::fraction), judged by the unchanged check
  // along the rotations it gives. When that finds nothing executable, the GA at the scenario's
  // own slerp (the plan before the layers, bit for bit) gets its turn.
  // Runs the GA for a curve of this order (1..10: "order must be between 1 and 10, got 11").
  // Order 1 has no genes: the result is the straight line's analysis (generations_run = 0).
  // progress and cancel: see run_ga. Thread-safe (const): plans may run concurrently.
  // plan(order) is plan(order, kSegmentsDefault).
  PlanResult plan(int order, const ProgressFn& progress = {}, const std::atomic<bool>* cancel = nullptr) const;

  // Composite paths (composite.hpp). segments:
  //   kSegmentsDefault (-1): kSegmentsAuto for the executable objective at a fixed orientation, else 1;
  //   kSegmentsAuto (0): one curve as above; when its status would be "not-found", C2 chains of
  //     2, 3, 4, 6, 8, 12, ... kMaxSegments cubic-or-higher segments (order max(order, 3)) through
  //     waypoints equally spaced in arc length on the roadmap's polyline (c2_spline), each sampled
  //     at scenario.points points by parameter and checked with the objective, until one is
  //     executable and clear (as the GA's stop); the best of them is returned when it is
  //     executable; then the roadmap's polyline itself (one straight segment per edge, its path
  //     the polyline sampled by arc length, as the roadmap's check walks it: a passage straight
  //     through the wrist singularity that no smooth curve keeps); else the single curve's
  //     "not-found". With the seed's objective, or without
  //     a roadmap (orientation not fixed), auto is 1;
  //   1: one curve (the behaviour before composite paths, bit for bit);
  //   2..kMaxSegments (at most scenario.points - 1): that chain of order-`order` segments
  //     (order >= 3) through the roadmap's polyline, no GA run; executable objective at a fixed
  //     orientation only.
  // A composite result has segments > 1, order = its segments' order, control_points stacked
  // (segments * (order + 1) rows), and no GA history (generations_run 0; evaluations counts the
  // GA's and the chains'). Bad values throw InvalidArgument naming segments and the value.
  PlanResult plan(int order, int segments, const ProgressFn& progress = {},
                  const std::atomic<bool>* cancel = nullptr) const;

  // The analysis of a given curve ((order + 1) x 3, any order 1..10, any endpoints) under this
  // scenario with the configured objective; best_fitness is its fitness, the search fields are empty.
  PlanResult evaluate(const Eigen::Ref<const Points>& control_points) const;

  // The straight line from start to goal (order 1).
  PlanResult straight_line() const;

  // The configured objective's GA from a random population, at the scenario's own orientation (a
  // changing one at its slerp from rpy to goal_rpy), without asking the roadmap and without chains:
  // the plan a changing orientation had before the orientation layers, bit for bit, and what a
  // cross-check of a roadmap verdict runs (bezga.roadmap.counterexample). Order 2..10.
  PlanResult plan_without_roadmap(int order, const ProgressFn& progress = {},
                                  const std::atomic<bool>* cancel = nullptr) const;

 private:
  // plan() without the nominal rotation's second chance (see plan's definition).
  PlanResult plan_searched(int order, int segments, const ProgressFn& progress, const std::atomic<bool>* cancel) const;

  // known: the status check of the GA's best path when the caller made it already (the accept test).
  PlanResult finish(const class Objective& objective, const GAResult& ga, std::chrono::steady_clock::time_point t0,
                    const PathCheck* known = nullptr) const;
  // r.scenario, and r's status, reason and warnings from the analysis of its path (status.hpp);
  // known: that check when it was made already for the same path, so it is not made twice.
  void label(PlanResult& r, const PathCheck* known = nullptr) const;

  Robot robot_;
  Scenario scenario_;
  GAConfig config_;
};

}  // namespace bezga
