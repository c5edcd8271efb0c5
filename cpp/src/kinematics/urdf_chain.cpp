// The arm's chain in a URDF tree (urdf_chain.hpp): the tip link picked from the tree's leaves,
// and the refusals of a chain that is not six revolute joints, each saying what the chain is and
// which option fixes it.
#include "kinematics/urdf_chain.hpp"

#include <algorithm>
#include <kdl/tree.hpp>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

// A joint that turns (revolute or continuous), by urdfdom's type where it knows the joint.
bool is_revolute(const KDL::Joint& j, const urdf::ModelInterface& model) {
  const urdf::JointConstSharedPtr uj = model.getJoint(j.getName());
  if (uj) return uj->type == urdf::Joint::REVOLUTE || uj->type == urdf::Joint::CONTINUOUS;
  return j.getType() == KDL::Joint::RotAxis || j.getType() == KDL::Joint::RotX || j.getType() == KDL::Joint::RotY ||
         j.getType() == KDL::Joint::RotZ;
}

// What one leaf's chain from the base holds.
struct Leaf {
  std::string name;
  std::vector<std::string> segments;  // the chain's links, base side first
  int moving = 0, revolute = 0;
  std::string last_moving_link;  // the link the chain's last moving joint moves
  bool slider_after = false;     // a moving joint that does not turn after the last one that does
  bool bare = false;             // no visual and no collision: a frame such as tool0 or a flange
};

std::vector<Leaf> leaves_from(const ParsedUrdf& parsed, const std::string& base) {
  std::vector<Leaf> out;
  for (const auto& [name, element] : parsed.tree.getSegments()) {
    if (!GetTreeElementChildren(element).empty()) continue;
    KDL::Chain c;
    if (!parsed.tree.getChain(base, name, c)) continue;
    Leaf leaf;
    leaf.name = name;
    for (unsigned i = 0; i < c.getNrOfSegments(); ++i) {
      const KDL::Segment& s = c.getSegment(i);
      leaf.segments.push_back(s.getName());
      if (!is_moving(s.getJoint())) continue;
      ++leaf.moving;
      leaf.last_moving_link = s.getName();
      if (is_revolute(s.getJoint(), *parsed.model))
        ++leaf.revolute, leaf.slider_after = false;
      else
        leaf.slider_after = leaf.revolute > 0;
    }
    const urdf::LinkConstSharedPtr link = parsed.model->getLink(name);
    leaf.bare =
        link && link->visual_array.empty() && link->collision_array.empty() && !link->visual && !link->collision;
    out.push_back(std::move(leaf));
  }
  return out;
}

bool passes_through(const Leaf& leaf, const std::string& link) {
  for (const std::string& s : leaf.segments)
    if (s == link) return true;
  return false;
}

// Leaf a is a better guess of the arm's end than b: more revolute joints, then no slider after
// them (a finger), then deeper, then a bare frame.
bool better_end(const Leaf& a, const Leaf& b) {
  if (a.revolute != b.revolute) return a.revolute > b.revolute;
  if (a.slider_after != b.slider_after) return !a.slider_after;
  if (a.segments.size() != b.segments.size()) return a.segments.size() > b.segments.size();
  return a.bare && !b.bare;
}

// "five" for 5, for the arms with fewer joints than six; null for others.
const char* count_word(std::size_t n) {
  static const char* const words[] = {nullptr, "one", "two", "three", "four", "five"};
  return n < sizeof(words) / sizeof(words[0]) ? words[n] : nullptr;
}

std::string kind_of(const urdf::Joint& j) {
  switch (j.type) {
    case urdf::Joint::PRISMATIC:
      return "prismatic (it slides)";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FLOATING:
      return "floating";
    default:
      return "revolute";
  }
}

// ", a mimic joint (it follows 'k' times 1 plus 0)" for a mimic joint, else "".
std::string mimic_words(const urdf::Joint& j) {
  if (!j.mimic) return "";
  return detail::concat(", a mimic joint (it follows joint '", j.mimic->joint_name, "' times ",
                        detail::shortest(j.mimic->multiplier), " plus ", detail::shortest(j.mimic->offset),
                        ", so it has no angle of its own)");
}

}  // namespace

std::string pick_tip_link(const ParsedUrdf& parsed, const std::string& base, const std::string& where, int arm_joints) {
  const std::vector<Leaf> leaves = leaves_from(parsed, base);
  // arm_joints moving joints, and no leaf past the last with more revolute joints (the Panda's
  // panda_link6_sc hangs off its link 6, before its seventh joint).
  std::vector<std::string> six;
  for (const Leaf& leaf : leaves) {
    if (leaf.moving != arm_joints) continue;
    bool continued = false;
    for (const Leaf& other : leaves)
      continued = continued || (other.revolute > leaf.revolute && passes_through(other, leaf.last_moving_link));
    if (!continued) six.push_back(leaf.name);
  }
  if (six.size() > 1 && std::count(six.begin(), six.end(), "tool0") == 1) six = {"tool0"};
  if (six.size() > 1 && arm_joints == 7) {
    // Several links on the last joint (a collision helper beside the flange): the one bare frame.
    std::vector<std::string> bare;
    std::string last;
    bool same_joint = true;
    for (const Leaf& leaf : leaves) {
      if (std::find(six.begin(), six.end(), leaf.name) == six.end()) continue;
      same_joint = same_joint && (last.empty() || last == leaf.last_moving_link);
      last = leaf.last_moving_link;
      if (leaf.bare) bare.push_back(leaf.name);
    }
    if (same_joint && bare.size() == 1) six = bare;
  }
  if (six.size() == 1) return six[0];
  if (six.size() > 1) {
    std::string list;
    for (const auto& s : six) list += (list.empty() ? "" : ", ") + s;
    throw_invalid(where, ": several chains from '", base, "' have ", arm_joints == 7 ? "seven" : "six",
                  " moving joints (tips: ", list, "); name one with tip_link");
  }
  const Leaf* end = nullptr;
  for (const Leaf& leaf : leaves)
    if (!end || better_end(leaf, *end)) end = &leaf;
  if (!end) throw_invalid(where, ": no chain from '", base, "' to a leaf link");
  return end->name;  // check_arm_chain says what is wrong with it
}

void check_arm_chain(const KDL::Chain& chain, const urdf::ModelInterface& model, const std::string& base,
                     const std::string& tip, const std::string& where, int arm_joints) {
  struct Moving {
    const KDL::Segment* segment;
    urdf::JointConstSharedPtr joint;  // null for a joint urdfdom does not know (none in practice)
    std::string parent_link;
    bool revolute;
  };
  std::vector<Moving> moving;
  std::string names;
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    const KDL::Segment& s = chain.getSegment(i);
    const urdf::JointConstSharedPtr uj = model.getJoint(s.getJoint().getName());
    // urdfdom's planar and floating joints are fixed to KDL; they are still not the arm's.
    const bool free = uj && (uj->type == urdf::Joint::PLANAR || uj->type == urdf::Joint::FLOATING);
    if (!is_moving(s.getJoint()) && !free) continue;
    moving.push_back({&s, uj, i == 0 ? base : chain.getSegment(i - 1).getName(), is_revolute(s.getJoint(), model)});
    if (is_moving(s.getJoint())) names += (names.empty() ? "" : ", ") + s.getJoint().getName();
  }
  int first = -1, last = -1;
  for (int k = 0; k < int(moving.size()); ++k)
    if (moving[k].revolute) last = k, first = first < 0 ? k : first;

  for (int k = 0; k < int(moving.size()); ++k) {
    const Moving& m = moving[k];
    if (m.revolute || !m.joint) continue;
    const std::string what =
        detail::concat(where, ": joint '", m.joint->name, "' is ", kind_of(*m.joint), mimic_words(*m.joint));
    if (first < 0 || k < first) {
      // The arm's first link: the child of the last joint before the first revolute one.
      const std::string arm_base = first < 0 ? m.segment->getName() : moving[first].parent_link;
      throw_invalid(what,
                    ", before the arm's revolute joints: a linear track or another axis under the arm? bezga "
                    "plans the six revolute joints alone; name the arm's first link with base_link (base_link = '",
                    arm_base, "')");
    }
    if (k > last)
      throw_invalid(what, ", after the arm's last revolute joint '", moving[last].joint->name,
                    "': a gripper's finger? name the arm's last link with tip_link (tip_link = '", m.parent_link, "')");
    throw_invalid(what, arm_joints == 7 ? ": the closed form needs seven revolute joints"
                                        : ": the closed form needs six revolute joints");
  }
  for (const Moving& m : moving)
    if (m.joint && m.joint->mimic)
      throw_invalid(where, ": joint '", m.joint->name, "' is revolute", mimic_words(*m.joint),
                    arm_joints == 7 ? ": the closed form needs seven independent revolute joints"
                                    : ": the closed form needs six independent revolute joints");
  if (moving.size() == std::size_t(arm_joints)) return;
  const std::string head = detail::concat(where, ": the chain '", base, "' -> '", tip, "' has ", moving.size(),
                                          " moving joints (", names, ")");
  if (arm_joints == 7) {
    if (moving.size() == 6)
      throw_invalid(head, ": a six-joint arm: read it with bezga.Robot.from_urdf (C++: Robot::from_urdf)");
    throw_invalid(head, "; a seven-joint arm needs 7 (name the links with base_link and tip_link)");
  }
  if (moving.size() == 7)
    throw_invalid(head,
                  ": a seven-joint (redundant) arm: read it with bezga.RedundantRobot.from_urdf (C++: "
                  "RedundantArm::from_urdf), which solves its kinematics and plans it "
                  "(RedundantRobot.plan, C++ plan_redundant; in a run file, urdf = as here), while "
                  "Robot's closed form needs 6 (if the seventh joint is a tool's, name the arm's last link with "
                  "tip_link)");
  const char* word = count_word(moving.size());
  throw_invalid(head, word ? detail::concat(": a ", word, "-axis arm") : std::string(),
                "; the closed form needs 6 (name the links with base_link and tip_link)");
}

}  // namespace bezga
