// The workspace roadmap (roadmap.hpp) with the GIL released; python/bezga/roadmap.py builds the answer.
#include <memory>

#include "bezga/planning/roadmap.hpp"
#include "common.hpp"

namespace bezga::py {
namespace {

pyb::dict roadmap(const Robot& robot, const Scenario& scenario, double resolution, double rate, int max_rounds,
                  bool use_cache, bool cross_singularity) {
  RoadmapOptions options;
  options.resolution = resolution;
  options.rate = rate;
  options.max_rounds = max_rounds;
  options.use_cache = use_cache;
  options.cross_singularity = cross_singularity;
  RoadmapResult r;
  {
    pyb::gil_scoped_release release;
    r = plan_roadmap(robot, scenario, options);
  }
  pyb::dict d;
  d["solvable"] = r.solvable;
  d["code"] = to_string(r.code);
  d["reason"] = r.reason;
  d["branch"] = r.branch;
  d["path"] = as_double_array(r.path);
  d["joints"] = as_double_array(r.joints);
  d["freedom"] = as_double_array(r.freedom);
  d["orientations"] = as_double_array(r.orientations);
  d["fractions"] = as_double_array(r.fractions);
  d["covers_freedom"] = r.covers_freedom;
  d["clear"] = r.clear;
  d["clearance"] = r.clearance;
  d["arm_clearance"] = r.arm_clearance;
  d["warnings"] = r.warnings;
  d["resolution"] = r.resolution;
  d["cached"] = r.cached;
  d["build_time"] = r.build_s;
  d["search_time"] = r.search_s;
  d["time"] = r.total_s;
  d["rounds"] = r.rounds;
  d["expanded"] = r.expanded;
  d["grid_points"] = r.grid_points;
  d["grid_blocks"] = r.grid_blocks;
  d["blocks_filled"] = r.blocks_filled;
  d["grid_bytes"] = r.grid_bytes;
  return d;
}

// A new grid of this robot at this tool rotation and step, every block filled (the cache not
// used): its size, its memory and the time the whole build takes, for the benchmarks.
pyb::dict build_roadmap_grid(const Robot& robot, const Eigen::Matrix3d& rotation, double resolution) {
  std::unique_ptr<RoadmapGrid> grid;
  {
    pyb::gil_scoped_release release;
    grid = std::make_unique<RoadmapGrid>(robot, rotation, resolution);
    grid->fill_all();
  }
  pyb::dict d;
  d["points"] = grid->size();
  d["blocks"] = grid->block_count();
  d["valid_nodes"] = grid->valid_nodes();
  d["bytes"] = grid->bytes();
  d["build_time"] = grid->build_seconds();
  return d;
}

}  // namespace

void wrap_roadmap(pyb::module_& m) {
  m.def("roadmap", &roadmap, pyb::arg("robot"), pyb::arg("scenario"), pyb::arg("resolution"), pyb::arg("rate"),
        pyb::arg("max_rounds"), pyb::arg("use_cache"), pyb::arg("cross_singularity") = true);
  m.attr("DEFAULT_ROADMAP_RESOLUTION") = kDefaultRoadmapResolution;
  m.def("default_roadmap_resolution", &default_roadmap_resolution, pyb::arg("robot"));
  m.def("build_roadmap_grid", &build_roadmap_grid, pyb::arg("robot"), pyb::arg("rotation"), pyb::arg("resolution"));
}

}  // namespace bezga::py
