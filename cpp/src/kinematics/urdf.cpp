// Robot::from_urdf: a URDF file (urdfdom) as a KDL chain (kdl_parser), the closed-form family
// decided from the chain's joint axes and origins (never from names), and the canonical D-H
// arm, its mount and flange frames, limits, speeds and link capsules derived from it.
//
// Derivation (at q = 0, in the URDF base link's frame): the six joint axes are lines (point,
// direction). D-H frame 0 has z along axis 1 turned upward (a joint 1 that turns about -z gets
// the sign -1), its origin on axis 1 level with the base link's origin, x along the base link's
// x as far as possible. Frames 1..5 follow the standard construction: z_i along axis i + 1,
// x_i along the common normal of axes i and i + 1 (their cross product where they meet; through
// the previous origin where they are parallel). Frame 6 continues frame 5 along axis 6 up to
// the tip link's origin. mount = frame 0 and flange = frame 6^-1 * tip, both at q = 0.
#include <console_bridge/console.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <tinyxml2.h>
#include <unistd.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <kdl/chain.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <limits>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/robot.hpp"

namespace bezga {
namespace {

// Lines closer than this (m), directions within this (rad) count as meeting, parallel or
// perpendicular; the derived model then matches the URDF to about this much.
constexpr double kFamilyTolerance = 1e-9;  // the messages below say "1e-9"

using Vec = Eigen::Vector3d;

// urdfdom and kdl_parser report through console_bridge: keep their words for our message.
class Capture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::string joined() const {
    std::string out;
    for (const auto& m : messages) out += (out.empty() ? "" : "; ") + m;
    return out;
  }
  std::vector<std::string> messages;
};
std::mutex console_mutex;  // console_bridge's handler is process-wide

// The line of the first element whose name attribute is one of the names the message quotes.
int line_of_named_element(const tinyxml2::XMLDocument& doc, const std::string& message) {
  static const std::regex quoted(R"([\['"]([^\]'"]+)[\]'"])");
  std::vector<std::string> names;
  for (std::sregex_iterator it(message.begin(), message.end(), quoted), end; it != end; ++it) names.push_back((*it)[1]);
  if (names.empty()) return 0;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return 0;
  for (const std::string& name : names)
    for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const char* n = e->Attribute("name");
      if (n && name == n) return e->GetLineNum();
    }
  return 0;
}

// The file's text, read through one guarded open: regular files only (a FIFO would block, a
// device never end), at most kMaxUrdfBytes.
std::string read_urdf_text(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw_invalid("robot.urdf: cannot read '", path, "': ", std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0) throw_invalid("robot.urdf: cannot read '", path, "': ", std::strerror(errno));
  if (!S_ISREG(info.st_mode))
    throw_invalid(path, ": not a regular file (a URDF must be a file, not a FIFO, device or folder)");
  if (static_cast<std::uintmax_t>(info.st_size) > kMaxUrdfBytes)
    throw_invalid(path, ": the file has ", info.st_size, " bytes, more than the limit of ", kMaxUrdfBytes,
                  " for a URDF");
  std::string text(static_cast<std::size_t>(info.st_size) + 1, '\0');  // one more: a file that grew is seen
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, &text[got], text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw_invalid("robot.urdf: cannot read '", path, "': ", std::strerror(errno));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > kMaxUrdfBytes)
    throw_invalid(path, ": the file grew beyond the limit of ", kMaxUrdfBytes, " bytes while it was read");
  text.resize(got);
  return text;
}

// One linear pass over the markup, before tinyxml2 (quadratic in one element's attributes)
// parses it: the start tags, and the attributes of each (its '=' signs outside quoted values).
// Comments, CDATA, declarations and processing instructions are skipped.
void check_markup_counts(const std::string& text, const std::string& path) {
  const auto skip_past = [&](std::size_t from, const char* end) {
    const std::size_t at = text.find(end, from);
    return at == std::string::npos ? text.size() : at + std::strlen(end);
  };
  std::size_t elements = 0, line = 1, i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c != '<') {
      ++i;
      continue;
    }
    std::size_t end;
    if (text.compare(i, 4, "<!--") == 0)
      end = skip_past(i + 4, "-->");
    else if (text.compare(i, 9, "<![CDATA[") == 0)
      end = skip_past(i + 9, "]]>");
    else if (text.compare(i, 2, "<?") == 0)
      end = skip_past(i + 2, "?>");
    else if (text.compare(i, 2, "<!") == 0 || text.compare(i, 2, "</") == 0)
      end = skip_past(i + 2, ">");
    else {
      if (++elements > kMaxUrdfElements)
        throw_invalid(path, ":", line, ": more than ", kMaxUrdfElements, " XML elements, the limit for a URDF");
      std::size_t attributes = 0;
      char quote = 0;
      for (end = i + 1; end < text.size() && (quote || text[end] != '>'); ++end) {
        const char t = text[end];
        if (quote)
          quote = t == quote ? 0 : quote;
        else if (t == '"' || t == '\'')
          quote = t;
        else if (t == '=' && ++attributes > kMaxUrdfAttributes)
          throw_invalid(path, ":", line, ": an element with more than ", kMaxUrdfAttributes,
                        " attributes, the limit for a URDF");
      }
      ++end;
    }
    line += static_cast<std::size_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(i + 1),
                                                text.begin() + static_cast<std::ptrdiff_t>(std::min(end, text.size())),
                                                '\n'));
    i = end;
  }
}

// The links of the parsed document, counted before urdfdom and kdl_parser (which recurses once
// per level of the tree) see it.
void check_link_count(const tinyxml2::XMLDocument& doc, const std::string& path) {
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;  // urdfdom says what is wrong
  std::size_t links = 0;
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) ++links;
  if (links > kMaxUrdfLinks)
    throw_invalid(path, ": the URDF has ", links, " links, more than the limit of ", kMaxUrdfLinks);
}

// urdfdom leaves out a <collision> it cannot read (a NaN or inf size, an unknown shape) with
// only a log line: refuse instead, naming the link.
void check_collisions_kept(const tinyxml2::XMLDocument& doc, const urdf::ModelInterface& model, const std::string& path,
                           const Capture& capture) {
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    const char* name = e->Attribute("name");
    if (!name) continue;
    std::size_t written = 0;
    for (const tinyxml2::XMLElement* c = e->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision"))
      ++written;
    const urdf::LinkConstSharedPtr link = model.getLink(name);
    std::size_t kept = 0;
    if (link)
      for (const auto& c : link->collision_array) kept += c && c->geometry ? 1 : 0;
    if (link && kept < written)
      throw_invalid(path, ":", e->GetLineNum(), ": link '", name, "': ", written - kept, " of its ", written,
                    " collision shapes could not be read", capture.messages.empty() ? "" : " (", capture.joined(),
                    capture.messages.empty() ? "" : ")");
  }
}

// A collision shape's size and place: finite, not negative, at most kMaxLinkLength (m).
void check_shape_value(double value, const char* what, const urdf::Link& link, const std::string& path,
                       bool signed_ok = false) {
  if (!std::isfinite(value) || (!signed_ok && value < 0) || std::abs(value) > kMaxLinkLength)
    throw_invalid(path, ": link '", link.name, "': collision ", what, " must be finite, ",
                  signed_ok ? "" : "at least 0 and ", "at most ", kMaxLinkLength, " m in magnitude, got ", value);
}

void check_collision_shapes(const urdf::Link& link, const std::string& path) {
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    const urdf::Vector3& at = collision->origin.position;
    for (double v : {at.x, at.y, at.z}) check_shape_value(v, "origin xyz", link, path, true);
    const urdf::Rotation& r = collision->origin.rotation;
    for (double v : {r.x, r.y, r.z, r.w})
      if (!std::isfinite(v))
        throw_invalid(path, ": link '", link.name, "': collision origin rpy must be finite, got ", v);
    const urdf::Geometry& g = *collision->geometry;
    if (g.type == urdf::Geometry::CYLINDER) {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      check_shape_value(c.length, "cylinder length", link, path);
      check_shape_value(c.radius, "cylinder radius", link, path);
    } else if (g.type == urdf::Geometry::SPHERE) {
      check_shape_value(static_cast<const urdf::Sphere&>(g).radius, "sphere radius", link, path);
    } else if (g.type == urdf::Geometry::BOX) {
      const auto& b = static_cast<const urdf::Box&>(g);
      for (double v : {b.dim.x, b.dim.y, b.dim.z}) check_shape_value(v, "box size", link, path);
    }
  }
}

Pose to_pose(const KDL::Frame& f) {
  Pose t = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    t(r, 3) = f.p(r);
    for (int c = 0; c < 3; ++c) t(r, c) = f.M(r, c);
  }
  return t;
}

Pose to_pose(const urdf::Pose& p) {
  Pose t = Pose::Identity();
  t.topLeftCorner<3, 3>() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  t.topRightCorner<3, 1>() = Vec(p.position.x, p.position.y, p.position.z);
  return t;
}

struct Axis {
  std::string name;
  Vec point, direction;  // at q = 0, in the base link's frame
};

// Closest points of two lines (p + s u, q + t v); parallel lines give s = 0.
void closest_points(const Vec& p, const Vec& u, const Vec& q, const Vec& v, Vec& on_first, Vec& on_second) {
  const Vec w = p - q;
  const double b = u.dot(v), d = u.dot(w), e = v.dot(w), denom = 1 - b * b;
  double s = 0, t = e;
  if (denom > 1e-15) {
    s = (b * e - d) / denom;
    t = (e - b * d) / denom;
  }
  on_first = p + s * u;
  on_second = q + t * v;
}

double line_distance(const Axis& a, const Axis& b) {
  Vec x, y;
  closest_points(a.point, a.direction, b.point, b.direction, x, y);
  return (x - y).norm();
}

double angle_between(const Vec& u, const Vec& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

std::string joint_words(int j, const Axis& a) { return detail::concat("joint ", j + 1, " ('", a.name, "')"); }

// Refuse, in words, an arm outside the closed form's family.
void check_family(const std::vector<Axis>& ax, const std::string& where) {
  // A miss of a few micrometres or microradians is almost always a rounded number in the URDF
  // (rpy="1.5708" for pi/2 is 3.7e-6 rad off): say so, since the fix is in the file.
  const auto fail = [&](const std::string& why, double miss) {
    const char* hint = miss < 1e-4
                           ? "; so small a miss is usually a rounded value in the URDF (rpy=\"1.5708\" is 3.7e-06 rad "
                             "from pi/2): write such angles to 10 digits (1.5707963268) or as xacro's ${pi/2}"
                           : "";
    throw_invalid(where, ": ", why, " (tolerance 1e-9)", hint);
  };
  // Spherical wrist: axes 4, 5, 6 through one point.
  const double d45 = line_distance(ax[3], ax[4]), d56 = line_distance(ax[4], ax[5]);
  if (d45 > kFamilyTolerance)
    fail(detail::concat("axes 4 and 5 ('", ax[3].name, "', '", ax[4].name, "') miss each other by ", d45,
                        " m: not a spherical wrist (axes 4, 5 and 6 must pass through one point)"),
         d45);
  if (d56 > kFamilyTolerance)
    fail(detail::concat("axes 5 and 6 ('", ax[4].name, "', '", ax[5].name, "') miss each other by ", d56,
                        " m: not a spherical wrist (axes 4, 5 and 6 must pass through one point)"),
         d56);
  Vec c4, c5;
  closest_points(ax[3].point, ax[3].direction, ax[4].point, ax[4].direction, c4, c5);
  const Vec off = c4 - ax[5].point;
  const double d46 = (off - off.dot(ax[5].direction) * ax[5].direction).norm();
  if (d46 > kFamilyTolerance)
    fail(detail::concat("axes 4 and 6 ('", ax[3].name, "', '", ax[5].name, "') miss each other by ", d46,
                        " m at the wrist (axis 6 passes that far from where axes 4 and 5 meet): not a spherical wrist"),
         d46);
  const double a23 =
      std::min(angle_between(ax[1].direction, ax[2].direction), angle_between(ax[1].direction, -ax[2].direction));
  if (a23 > kFamilyTolerance)
    fail(detail::concat("axes 2 and 3 ('", ax[1].name, "', '", ax[2].name, "') are ", a23,
                        " rad from parallel: the closed form needs them parallel (same or opposite sense)"),
         a23);
  const std::pair<int, int> perpendicular[] = {{0, 1}, {2, 3}, {3, 4}, {4, 5}};
  for (const auto& [i, j] : perpendicular) {
    const double off_right = std::abs(angle_between(ax[i].direction, ax[j].direction) - kPi / 2);
    if (off_right > kFamilyTolerance)
      fail(detail::concat("axis of ", joint_words(j, ax[j]), " is ", off_right,
                          " rad from perpendicular to the axis of ", joint_words(i, ax[i]),
                          ": the closed form needs them perpendicular"),
           off_right);
  }
}

struct Frame {
  Vec o, x, z;
  Pose pose() const {
    Pose t = Pose::Identity();
    t.block<3, 1>(0, 0) = x;
    t.block<3, 1>(0, 1) = z.cross(x);
    t.block<3, 1>(0, 2) = z;
    t.topRightCorner<3, 1>() = o;
    return t;
  }
};

// The standard D-H step from frame i-1 to the frame on the next axis.
Frame next_frame(const Frame& prev, const Axis& next, double& alpha, double& a, double& d, double& theta) {
  Frame f;
  f.z = next.direction;
  const Vec n = prev.z.cross(f.z);
  if (n.norm() < kFamilyTolerance) {  // parallel: the normal through the previous origin
    const Vec w0 = next.point - prev.o;
    const Vec w = w0 - w0.dot(prev.z) * prev.z;
    f.x = w.norm() < kFamilyTolerance ? prev.x : Vec(w.normalized());
    f.o = prev.o + w;
  } else {
    Vec on_prev, on_next;
    closest_points(prev.o, prev.z, next.point, f.z, on_prev, on_next);
    const Vec gap = on_next - on_prev;
    f.x = gap.norm() < kFamilyTolerance ? Vec(n.normalized()) : Vec(gap.normalized());
    f.o = on_next;
  }
  d = (f.o - prev.o).dot(prev.z);
  a = (f.o - prev.o - d * prev.z).dot(f.x);
  theta = std::atan2(prev.x.cross(f.x).dot(prev.z), prev.x.dot(f.x));
  alpha = std::atan2(prev.z.cross(f.z).dot(f.x), prev.z.dot(f.z));
  return f;
}

struct Piece {
  Vec a, b;
  double r;
};

// The primitive collision shapes of a link as capsule pieces in the frame `frame_from_link`
// maps into; false when it has a mesh (no bound without a mesh library).
bool add_pieces(const urdf::Link& link, const Pose& frame_from_link, std::vector<Piece>& pieces) {
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    const Pose t = frame_from_link * to_pose(collision->origin);
    const auto at = [&](const Vec& local) { return Vec(t.topLeftCorner<3, 3>() * local + t.topRightCorner<3, 1>()); };
    const urdf::Geometry& g = *collision->geometry;
    if (g.type == urdf::Geometry::CYLINDER) {  // the capsule on the cylinder's axis contains it
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      pieces.push_back({at(Vec(0, 0, -c.length / 2)), at(Vec(0, 0, c.length / 2)), c.radius});
    } else if (g.type == urdf::Geometry::SPHERE) {
      const auto& s = static_cast<const urdf::Sphere&>(g);
      pieces.push_back({at(Vec::Zero()), at(Vec::Zero()), s.radius});
    } else if (g.type == urdf::Geometry::BOX) {  // along its longest side, radius the half-diagonal of the others
      const auto& b = static_cast<const urdf::Box&>(g);
      const Vec dim(b.dim.x, b.dim.y, b.dim.z);
      int k = 0;
      dim.maxCoeff(&k);
      Vec half = Vec::Zero();
      half[k] = dim[k] / 2;
      double r2 = 0;
      for (int i = 0; i < 3; ++i)
        if (i != k) r2 += dim[i] * dim[i] / 4;
      pieces.push_back({at(-half), at(half), std::sqrt(r2)});
    } else {
      return false;
    }
  }
  return true;
}

// One capsule that contains every piece.
LinkCapsule bounding_capsule(const std::vector<Piece>& pieces) {
  if (pieces.empty()) return {};
  // Axis: the longest piece's direction, else the two farthest centres; the line through the
  // mean of the ends. Every piece's ends project into [lo, hi], and the radius covers each
  // end's distance from the line plus the piece's radius: the capsule contains every piece.
  Vec axis = Vec::Zero(), mean = Vec::Zero();
  double longest = 0;
  for (const Piece& p : pieces) {
    mean += 0.5 * (p.a + p.b);
    if ((p.b - p.a).norm() > longest) longest = (p.b - p.a).norm(), axis = (p.b - p.a).normalized();
  }
  mean /= double(pieces.size());
  if (longest == 0)
    for (const Piece& p : pieces)
      for (const Piece& q : pieces)
        if ((q.a - p.a).norm() > longest) longest = (q.a - p.a).norm(), axis = (q.a - p.a).normalized();
  LinkCapsule out;
  out.present = true;
  if (longest == 0) {
    out.a = out.b = mean;
    for (const Piece& p : pieces) out.radius = std::max(out.radius, (p.a - mean).norm() + p.r);
    return out;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Piece& p : pieces)
    for (const Vec& e : {p.a, p.b}) {
      const double s = (e - mean).dot(axis);
      lo = std::min(lo, s), hi = std::max(hi, s);
      out.radius = std::max(out.radius, (e - mean - s * axis).norm() + p.r);
    }
  out.a = mean + lo * axis;
  out.b = mean + hi * axis;
  return out;
}

bool is_moving(const KDL::Joint& j) { return j.getType() != KDL::Joint::None; }

int moving_joints(const KDL::Chain& c) {
  int n = 0;
  for (unsigned i = 0; i < c.getNrOfSegments(); ++i) n += is_moving(c.getSegment(i).getJoint());
  return n;
}

}  // namespace

Robot Robot::from_urdf(const std::string& path, const UrdfOptions& options) {
  const std::string text = read_urdf_text(path);
  check_markup_counts(text, path);

  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw_invalid(path, ":", doc.ErrorLineNum(), ": not valid XML: ", doc.ErrorStr());
  check_link_count(doc, path);

  urdf::ModelInterfaceSharedPtr model;
  KDL::Tree tree;
  {
    std::lock_guard<std::mutex> lock(console_mutex);
    Capture capture;
    console_bridge::useOutputHandler(&capture);
    model = urdf::parseURDF(text);
    const bool tree_ok = model && kdl_parser::treeFromUrdfModel(*model, tree);
    console_bridge::restorePreviousOutputHandler();
    if (model) check_collisions_kept(doc, *model, path, capture);
    if (!tree_ok) {
      const std::string message =
          capture.messages.empty() ? std::string("the URDF parser refused it") : capture.joined();
      const int line = line_of_named_element(doc, message);
      if (line > 0) throw_invalid(path, ":", line, ": ", message);
      throw_invalid(path, ": ", message);
    }
  }

  // The chain: asked for by name, or the one base -> leaf chain with six moving joints.
  const std::string root = tree.getRootSegment()->first;
  const std::string base = options.base_link.empty() ? root : options.base_link;
  const auto& segments = tree.getSegments();
  for (const std::string* name : {&options.base_link, &options.tip_link})
    if (!name->empty() && !segments.count(*name))
      throw_invalid(path, ": no link '", *name, "' in the URDF (",
                    name == &options.base_link ? "base_link" : "tip_link", ")");
  std::string tip = options.tip_link;
  if (tip.empty()) {
    std::vector<std::string> six, others;
    int most = -1;
    std::string most_tip;
    for (const auto& [name, element] : segments) {
      if (!GetTreeElementChildren(element).empty()) continue;
      KDL::Chain c;
      if (!tree.getChain(base, name, c)) continue;
      const int n = moving_joints(c);
      if (n == 6) six.push_back(name);
      if (n > most) most = n, most_tip = name;
    }
    if (six.size() > 1 && std::count(six.begin(), six.end(), "tool0") == 1) six = {"tool0"};
    if (six.size() == 1) {
      tip = six[0];
    } else if (six.size() > 1) {
      std::string list;
      for (const auto& s : six) list += (list.empty() ? "" : ", ") + s;
      throw_invalid(path, ": several chains from '", base, "' have six moving joints (tips: ", list,
                    "); name one with tip_link");
    } else {
      tip = most_tip;  // analysed below, which says what is wrong with it
    }
  }
  KDL::Chain chain;
  if (!tree.getChain(base, tip, chain)) throw_invalid(path, ": no chain from '", base, "' to '", tip, "'");

  // Joints: types, names, axes at q = 0, limits.
  std::vector<Axis> axes;
  std::vector<Pose> link_at_zero;     // base link -> each segment's tip link, at q = 0
  std::vector<int> joint_of_segment;  // the moving joint (0..5) each segment's link moves with, -1 before joint 1
  KDL::Frame t = KDL::Frame::Identity();
  std::string names;
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    const KDL::Segment& s = chain.getSegment(i);
    const KDL::Joint& j = s.getJoint();
    const urdf::JointConstSharedPtr uj = model->getJoint(j.getName());
    if (uj &&
        (uj->type == urdf::Joint::PRISMATIC || uj->type == urdf::Joint::PLANAR || uj->type == urdf::Joint::FLOATING)) {
      const char* kind = uj->type == urdf::Joint::PRISMATIC ? "prismatic (it slides)"
                         : uj->type == urdf::Joint::PLANAR  ? "planar"
                                                            : "floating";
      throw_invalid(path, ": joint '", j.getName(), "' is ", kind, ": the closed form needs six revolute joints");
    }
    if (is_moving(j)) {
      const KDL::Vector p = t * j.JointOrigin(), u = t.M * j.JointAxis();
      axes.push_back({j.getName(), Vec(p.x(), p.y(), p.z()), Vec(u.x(), u.y(), u.z()).normalized()});
      names += (names.empty() ? "" : ", ") + j.getName();
    }
    t = t * s.pose(0.0);
    link_at_zero.push_back(to_pose(t));
    joint_of_segment.push_back(int(axes.size()) - 1);
  }
  if (axes.size() != kJoints)
    throw_invalid(path, ": the chain '", base, "' -> '", tip, "' has ", axes.size(), " moving joints (", names,
                  "); the closed form needs 6 (name the links with base_link and tip_link)");
  const std::string where = path;
  check_family(axes, where);

  // D-H frames.
  Joints signs{1, 1, 1, 1, 1, 1};
  Frame f0;
  f0.z = axes[0].direction;
  if (f0.z.z() < 0) f0.z = -f0.z, signs[0] = -1;  // joint 1 about -z: upright frame 0, a reversed joint
  f0.o = axes[0].point - axes[0].point.dot(f0.z) * f0.z;
  Vec x = Vec::UnitX() - Vec::UnitX().dot(f0.z) * f0.z;
  if (x.norm() < 1e-6) x = Vec::UnitY() - Vec::UnitY().dot(f0.z) * f0.z;
  f0.x = x.normalized();
  DHTable dh;
  std::array<Frame, kJoints + 1> frames;
  frames[0] = f0;
  for (int i = 1; i < kJoints; ++i)
    frames[i] = next_frame(frames[i - 1], axes[i], dh.alpha[i - 1], dh.a[i - 1], dh.d[i - 1], dh.offset[i - 1]);
  Frame& f6 = frames[kJoints];
  f6.z = frames[5].z;
  f6.x = frames[5].x;
  dh.d[5] = (link_at_zero.back().topRightCorner<3, 1>() - frames[5].o).dot(frames[5].z);
  f6.o = frames[5].o + dh.d[5] * frames[5].z;

  // Limits and speeds of the six joints.
  JointLimits limits;
  Joints velocity, acceleration;
  for (int j = 0; j < kJoints; ++j) {
    const urdf::JointConstSharedPtr uj = model->getJoint(axes[j].name);
    const bool bounded = uj && uj->type == urdf::Joint::REVOLUTE && uj->limits;
    limits.lower[j] = bounded ? uj->limits->lower : -kPi;
    limits.upper[j] = bounded ? uj->limits->upper : kPi;
    velocity[j] = uj && uj->limits && uj->limits->velocity > 0 ? uj->limits->velocity : kDefaultMaxVelocity;
    acceleration[j] = kAccelerationPerVelocity * velocity[j];
  }

  Robot robot = [&] {
    try {
      return Robot(dh, limits, signs, model->getName())
          .with_mount_and_flange(f0.pose(), rigid_inverse(f6.pose()) * link_at_zero.back());
    } catch (const InvalidArgument& e) {
      throw_invalid(path, ": ", e.what());
    }
  }();
  // Link geometry: the links moving with joint j (its child link and fixed links after it, up
  // to the next moving joint), in canonical frame j + 1 (after the antiparallel fold).
  const std::array<Pose, kJoints + 1> canonical_frames = robot.frames(Vector6d::Zero());
  LinkCapsules capsules;
  for (int j = 0; j < kJoints; ++j) {
    std::vector<Piece> pieces;
    bool primitive = true;
    for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
      if (joint_of_segment[i] != j) continue;
      const urdf::LinkConstSharedPtr link = model->getLink(chain.getSegment(i).getName());
      if (link) check_collision_shapes(*link, path);
      if (link)
        primitive = add_pieces(*link, rigid_inverse(canonical_frames[j + 1]) * link_at_zero[i], pieces) && primitive;
    }
    if (primitive && !pieces.empty()) capsules[j] = bounding_capsule(pieces);
  }
  return robot.with_link_radii(paper_link_radii_for(dh.a[1] + robot.geometry().forearm))
      .with_joint_speed_limits(velocity, acceleration)
      .with_link_capsules(capsules);
}

}  // namespace bezga
