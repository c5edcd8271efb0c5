#pragma once
// Private: which chain of a parsed URDF is the arm (Robot::from_urdf picks it when tip_link is
// not given), and the refusals, in words, of a chosen chain that is not six revolute joints: a
// linear track before the arm, a gripper's fingers after it, a mimic joint, five or seven joints.
#include <kdl/chain.hpp>
#include <string>

#include "kinematics/urdf_file.hpp"

namespace bezga {

// A joint that moves (revolute, continuous or prismatic), not a fixed one.
inline bool is_moving(const KDL::Joint& j) { return j.getType() != KDL::Joint::None; }

// The tip link of the arm from `base`: the one leaf whose chain has six moving joints with no
// revolute joint after them anywhere in the tree (tool0 among several), else the chain's real
// end, the leaf with the most revolute joints (then: no slider after them, the deepest, a frame
// link without geometry), which check_arm_chain then says what is wrong with. `where` names the
// source in messages.
std::string pick_tip_link(const ParsedUrdf& parsed, const std::string& base, const std::string& where);

// Refuses a chain that is not six independent revolute joints, saying what it is and which
// option fixes it (base_link for a track, tip_link for fingers).
void check_arm_chain(const KDL::Chain& chain, const urdf::ModelInterface& model, const std::string& base,
                     const std::string& tip, const std::string& where);

}  // namespace bezga
