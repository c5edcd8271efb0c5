// The roadmap's verdicts in words (verdict.hpp): the names of the codes, and every reason and
// warning the roadmap gives, from the facts its steps gathered.
#include "planning/roadmap/verdict.hpp"

#include <string_view>
#include <utility>

#include "bezga/core/error.hpp"
#include "detail/enum_names.hpp"
#include "detail/number_format.hpp"
#include "planning/roadmap/joint_angles.hpp"

namespace bezga {
namespace {

// The one table of the verdict names.
constexpr detail::NameTable<VerdictCode, 12> kVerdictNames{{
    {VerdictCode::start_out_of_reach, "start-out-of-reach"},
    {VerdictCode::goal_out_of_reach, "goal-out-of-reach"},
    {VerdictCode::start_outside_limits, "start-outside-limits"},
    {VerdictCode::goal_outside_limits, "goal-outside-limits"},
    {VerdictCode::start_in_collision, "start-in-collision"},
    {VerdictCode::goal_in_collision, "goal-in-collision"},
    {VerdictCode::no_shared_branch, "no-shared-branch"},
    {VerdictCode::joint_limit_band, "joint-limit-band"},
    {VerdictCode::no_kinematic_corridor, "no-kinematic-corridor"},
    {VerdictCode::obstacles_cut, "obstacles-cut"},
    {VerdictCode::solvable, "solvable"},
    {VerdictCode::unresolved, "unresolved"},
}};

}  // namespace

const char* to_string(VerdictCode code) noexcept { return detail::name_of(kVerdictNames, code, "unresolved"); }

VerdictCode parse_verdict_code(std::string_view name) {
  return detail::parse_name(kVerdictNames, name, "verdict code");
}

namespace roadmap {
namespace {

// The verdicts' numbers: metres to the millimetre, coordinates and sizes to three digits, degrees to a tenth.
std::string mm(double metres) { return detail::fixed(metres, 3); }
std::string three_digits(double v) { return detail::significant(v, 3); }
std::string deg(double rad) { return detail::degrees(rad); }
std::string vec3(const Eigen::Vector3d& v) {
  return "(" + three_digits(v.x()) + ", " + three_digits(v.y()) + ", " + three_digits(v.z()) + ")";
}
// Obstacle k: "box 0 (x, y, z)-(x, y, z)", or past the boxes the cell's shape as the status names
// it (shape_label: "mesh 0 ('torus.stl')", "sphere 1").
std::string obstacle_name(const ObstacleNames& obstacles, int k) {
  const std::vector<Box>& boxes = obstacles.boxes;
  if (k < static_cast<int>(boxes.size()))
    return "box " + std::to_string(k) + " " + vec3(boxes[k].min) + "-" + vec3(boxes[k].max);
  const auto i = static_cast<std::size_t>(k) - boxes.size();
  if (obstacles.cell && i < obstacles.cell->shapes().size()) return shape_label(obstacles.cell->shapes()[i], i);
  return "obstacle " + std::to_string(k);
}
// "box" in a scene of boxes only (the words the roadmap has always used there), else "obstacle".
const char* obstacle_word(const ObstacleNames& obstacles) { return obstacles.cell ? "obstacle" : "box"; }
std::string link_name(int link) {
  if (link < 0) return "the tool";
  return link == 0 ? "link 1 (the base column)" : "link " + std::to_string(link + 1);
}
const char* end_name(int e) { return e == 0 ? "start" : "goal"; }
const char* end_letter(int e) { return e == 0 ? "A" : "B"; }
std::string joined(const std::vector<std::string>& parts, const char* separator) {
  std::string text;
  for (const std::string& part : parts) text += (text.empty() ? "" : separator) + part;
  return text;
}

// "the tool is inside box 0 ...", "link 3 penetrates box 0 ... by 0.031 m".
std::string contact_phrase(const Clearance& contact, const ObstacleNames& obstacles) {
  if (contact.link < 0) return "the tool is inside " + obstacle_name(obstacles, contact.box);
  return link_name(contact.link) + " penetrates " + obstacle_name(obstacles, contact.box) + " by " +
         mm(-contact.value) + " m";
}

std::string describe(const EndExclusion& x, const ObstacleNames& obstacles) {
  const std::string end = end_letter(x.end);
  switch (x.why) {
    case EndExclusion::Why::out_of_reach:
      return "out of reach at " + end;
    case EndExclusion::Why::outside_limits:
      if (!x.breach) return "outside the joint limits at " + end;
      return "outside the joint limits at " + end + " (joint " + std::to_string(x.breach->joint + 1) + " at " +
             deg(x.breach->angle) + " deg on " + kBranchNames[x.breach->branch] + ", limits [" + deg(x.breach->lower) +
             ", " + deg(x.breach->upper) + "] deg)";
    case EndExclusion::Why::in_collision:
      return "in collision at " + end + " on every valid branch (" + contact_phrase(x.contact, obstacles) + ")";
  }
  return "";
}

// "front-down: in collision at A on every valid branch (...); back-up: outside the joint limits at B (...)".
std::string describe(const std::vector<ExcludedConfiguration>& excluded, const ObstacleNames& obstacles) {
  std::vector<std::string> parts;
  for (const ExcludedConfiguration& c : excluded) {
    std::vector<std::string> why;
    for (const EndExclusion& x : c.ends) why.push_back(describe(x, obstacles));
    parts.push_back(std::string(kArmConfigurationNames[c.configuration]) + ": " + joined(why, ", and "));
  }
  return joined(parts, "; ");
}

std::string describe(const Separation& s) {
  const std::string config = kArmConfigurationNames[s.configuration];
  if (s.joint < 0) return config + ": the region this configuration reaches from A without a jump does not contain B";
  return config + ": joint " + std::to_string(s.joint + 1) + " is at " + deg(s.at_a) + " deg at A and " + deg(s.at_b) +
         " deg at B, and no continuous motion from A takes it beyond [" + deg(s.reached_lo) + ", " + deg(s.reached_hi) +
         "] deg (limits [" + deg(s.lower) + ", " + deg(s.upper) + "] deg: the band (" + deg(s.upper) + ", " +
         deg(s.lower + kTwoPi) + ") deg is excluded)";
}

// What a claim about the links is measured on when they are the capsules fitted to their meshes.
std::string fitted_model(bool fitted) {
  return fitted ? " for the links as the capsules fitted around their meshes" : "";
}

std::string describe(Refusal cause, const ObstacleNames& obstacles) {
  switch (cause) {
    case Refusal::joint_step:
      return "a joint step over the limit";
    case Refusal::near_box:
      return std::string("too close to ") + (obstacles.cell ? "an obstacle" : "a box");
    case Refusal::no_valid_branch:
      return "no branch valid along it";
  }
  return "";
}

}  // namespace

std::string describe(const EndFacts& f, const ObstacleNames& obstacles) {
  const std::string end = std::string("the ") + end_name(f.end) + " " + vec3(f.point);
  switch (f.code) {
    case VerdictCode::start_out_of_reach:
    case VerdictCode::goal_out_of_reach:
      return end + " is out of reach: its wrist centre is " + mm(f.reach_excess) + " m beyond the arm's reach";
    case VerdictCode::start_outside_limits:
    case VerdictCode::goal_outside_limits: {
      std::vector<std::string> parts;
      for (const LimitBreach& b : f.breaches)
        parts.push_back(std::string(kBranchNames[b.branch]) + ": joint " + std::to_string(b.joint + 1) + " = " +
                        deg(b.angle) + " deg outside [" + deg(b.lower) + ", " + deg(b.upper) + "]");
      return end + " is within reach, but no IK branch is within the joint limits (" + joined(parts, "; ") + ")";
    }
    default: {
      std::string contact = contact_phrase(f.contact, obstacles);
      if (f.deepest_link >= 0)
        contact += ", and " + link_name(f.deepest_link) + " penetrates it by " + mm(-f.deepest) + " m";
      return end + " is in collision on every valid branch: even on " + kBranchNames[f.branch] +
             ", the least colliding, " + contact;
    }
  }
}

std::string describe_end_contacts(const std::vector<EndContact>& contacts, const Scenario& scenario) {
  std::vector<std::string> ends;
  for (int e = 0; e < 2; ++e) {
    std::vector<std::string> links;
    for (const EndContact& c : contacts) {
      if (c.end != e) continue;
      links.push_back(link_name(c.link) +
                      (c.clearance <= 0
                           ? " overlaps "
                           : " is within the safe distance " + three_digits(scenario.safe_distance) + " m of ") +
                      obstacle_name(scenario, c.box) + " (clearance " + mm(c.clearance) +
                      " m on the branch that keeps it farthest)");
    }
    if (links.empty()) continue;
    ends.push_back(std::string("at ") + (e == 0 ? "the start " : "the goal ") +
                   vec3(e == 0 ? scenario.start : scenario.goal) + " on every valid IK branch " +
                   joined(links, ", and "));
  }
  return joined(ends, "; ") + ": every path starts or ends on one of those branches, so none keeps the arm the safe " +
         "distance from the " + obstacle_word(scenario) + (ObstacleNames(scenario).cell ? "s" : "es");
}

std::string describe_no_shared_branch(const std::array<bool, kBranches>& usable_a,
                                      const std::array<bool, kBranches>& usable_b,
                                      const std::vector<ExcludedConfiguration>& excluded,
                                      const ObstacleNames& obstacles) {
  const auto list = [](const std::array<bool, kBranches>& usable) {
    std::vector<std::string> names;
    for (int b = 0; b < kBranches; ++b)
      if (usable[b]) names.emplace_back(kBranchNames[b]);
    return joined(names, ", ");
  };
  return "no arm configuration is valid (and clear) at both ends: at A only " + list(usable_a) + ", at B only " +
         list(usable_b) + " (" + describe(excluded, obstacles) + ")";
}

std::string describe(VerdictCode code, const Unsolvable& f, const ObstacleNames& obstacles) {
  std::vector<std::string> separated;
  for (const Separation& s : f.separated) separated.push_back(describe(s));
  const std::string kinematic = joined(separated, "; ");
  const std::string excluded = describe(f.excluded, obstacles);
  const std::string at_the_ends =
      excluded.empty() ? "" : "; the other arm configurations are ruled out at the ends: " + excluded;
  const std::string resolution = three_digits(f.resolution);
  if (code != VerdictCode::obstacles_cut)
    return "no continuous motion joins A and B at resolution " + resolution +
           " m on any arm configuration valid at both ends: " + kinematic + at_the_ends;
  std::vector<std::string> names;
  for (int k : f.blocking) names.push_back(obstacle_name(obstacles, k));
  return "the obstacles cut every corridor from A to B at resolution " + resolution + " m" + fitted_model(f.fitted) +
         " (closed by " +
         (names.empty() ? std::string(obstacles.cell ? "the obstacles" : "the boxes") : joined(names, ", ")) + ")" +
         (kinematic.empty() ? "" : "; without them, " + kinematic) + at_the_ends;
}

// What the checked path keeps, in the terms its check measured: the tool and the pieces not
// pinned, and apart from them the pinned links a joint moves (said to be left out, with how
// close they come), so the claim never contradicts the warnings or an analysis of the whole arm.
std::string describe(const Corridor& f, const ObstacleNames& obstacles) {
  std::string on = "a path on branch " + std::string(kBranchNames[f.branch]);
  if (f.crossing)
    on += " (through the wrist singularity on a straight line at (" + mm(f.crossing->x()) + ", " + mm(f.crossing->y()) +
          ", " + mm(f.crossing->z()) + ") m)";
  if (obstacles.boxes.empty() && !obstacles.cell) return on + " joins A and B (no boxes)";
  const std::vector<int>& links = f.left_out_links;
  std::string measured = "the tool and the moving links";
  if (!links.empty()) {
    measured += " other than ";
    for (std::size_t i = 0; i < links.size(); ++i)
      measured += (i == 0 ? "" : i + 1 == links.size() ? " and " : ", ") + link_name(links[i]);
  }
  const std::string delta = three_digits(f.delta);
  const std::string every = std::string("every ") + obstacle_word(obstacles);
  std::string claim = f.clear
                          ? on + " keeps " + measured + " at least " + delta + " m from " + every +
                                " (smallest clearance " + mm(f.clearance) + " m)"
                          : on + " keeps " + measured + " off " + every + ", but no corridor keeps " + delta + " m" +
                                fitted_model(f.fitted) + ": their smallest clearance is " + mm(f.clearance) + " m";
  if (!links.empty() && f.left_out.box >= 0)
    claim += "; of the links left out (see the warnings), " + link_name(f.left_out.link) +
             (f.left_out.value <= 0
                  ? " overlaps " + obstacle_name(obstacles, f.left_out.box) + " by " + mm(-f.left_out.value) + " m"
                  : " comes within " + mm(f.left_out.value) + " m of " + obstacle_name(obstacles, f.left_out.box)) +
             " along it";
  return claim;
}

std::string describe(const Unresolved& f, const ObstacleNames& obstacles) {
  return "corridors join A and B at resolution " + three_digits(f.resolution) + " m, but none of the " +
         std::to_string(f.refused) + " paths the search found passed the executable check; the last broke on " +
         kArmConfigurationNames[f.configuration] + " near (" + mm(f.at.x()) + ", " + mm(f.at.y()) + ", " +
         mm(f.at.z()) + ") m, " + describe(f.cause, obstacles) + "; nothing is proved either way";
}

std::string pin_warning(int link, const Pin& pin, double delta, const ObstacleNames& obstacles) {
  const double d = pin.clearance;
  const char* where = pin.where == PinPlace::whole_piece ? ", which no joint moves"
                                                         : " at its end on the base axis, which no joint moves";
  // A shape's pin is decided on the cell's conservative bound: it may hold a piece whose exact
  // clearance is just above delta, within the bound's slack.
  const char* how = d <= 0      ? " overlaps "
                    : d < delta ? " is within the safe distance of "
                                : " is, by the cell's conservative distance bound, within the safe distance of ";
  return obstacle_name(obstacles, pin.box) + how + link_name(link) + where + " (clearance " + mm(d) +
         " m): whole-arm clearance >= " + three_digits(delta) +
         " m is impossible there, so that link is left out of the clearance and the other links and the tool "
         "are kept clear";
}

}  // namespace roadmap
}  // namespace bezga
