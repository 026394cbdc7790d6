#include "sim/urdf_loader.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <regex>
#include <sstream>

#include "common/config_error.h"
#include "common/json_fields.h"
#include "common/json_io.h"

namespace adb::sim {
namespace {

// collects urdfdom's console messages so that they can go into our error text
class CollectingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Isometry3d ToIsometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

// mass properties of a urdf link in its own frame (zero when it has no <inertial>)
SpatialInertia LinkInertia(const urdf::Link& link, const std::string& file) {
  SpatialInertia out;
  if (!link.inertial) return out;
  const urdf::Inertial& in = *link.inertial;
  SpatialInertia local;
  local.mass = in.mass;
  local.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  ValidateInertia(local, file, "link '" + link.name + "'.inertial", true);
  return TransformInertia(local, ToIsometry(in.origin));
}

bool HasMovableJoint(const urdf::Link& link) {
  for (const auto& j : link.child_joints) {
    if (j->type != urdf::Joint::FIXED) return true;
  }
  for (const auto& c : link.child_links) {
    if (HasMovableJoint(*c)) return true;
  }
  return false;
}

std::string JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "unknown";
  }
}

// lumps `link` (at X_LF in the moving link `moving`) and its fixed subtree into the model;
// returns the movable joint leaving that subtree, if any
const urdf::Joint* Lump(const urdf::Link& link, const Isometry3d& X_LF, int moving,
                        const std::string& file, ArmModel* model, SpatialInertia* lumped,
                        std::vector<std::pair<const urdf::Link*, Isometry3d>>* leaves) {
  if (moving >= 0) {
    model->frames.push_back(FrameModel{link.name, moving, X_LF});
    *lumped = CombineInertia(*lumped, TransformInertia(LinkInertia(link, file), X_LF));
  }
  const urdf::Joint* next = nullptr;
  int movable_branches = 0;
  for (std::size_t k = 0; k < link.child_joints.size(); ++k) {
    const urdf::Joint& j = *link.child_joints[k];
    const urdf::Link* child = nullptr;
    for (const auto& c : link.child_links) {
      if (c->name == j.child_link_name) child = c.get();
    }
    if (child == nullptr) {
      throw ConfigError(file, "joint '" + j.name + "'",
                        "child link '" + j.child_link_name + "' not found");
    }
    if (j.type == urdf::Joint::FIXED) {
      const Isometry3d X_LC = X_LF * ToIsometry(j.parent_to_joint_origin_transform);
      if (HasMovableJoint(*child)) {
        ++movable_branches;
        next = Lump(*child, X_LC, moving, file, model, lumped, leaves);
      } else {
        Lump(*child, X_LC, moving, file, model, lumped, leaves);
      }
      continue;
    }
    if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS) {
      throw ConfigError(file, "joint '" + j.name + "'",
                        "unsupported joint type '" + JointTypeName(j.type) +
                            "' (only revolute, continuous and fixed joints)");
    }
    ++movable_branches;
    next = &j;
  }
  if (movable_branches > 1) {
    throw ConfigError(file, "link '" + link.name + "'",
                      "the chain is not serial: more than one branch below this link has movable "
                      "joints");
  }
  if (link.child_joints.empty()) leaves->emplace_back(&link, X_LF);
  return next;
}

}  // namespace

// The numbers of every link's <mass value> and <inertia ixx ...> as the URDF text gives them:
// urdfdom reads a word it cannot parse ("nan", "heavy") as 0, which would then be reported as a
// zero mass. Each must be a finite number.
void CheckInertialNumbers(const std::string& xml, const std::string& source) {
  static const std::regex tag(R"re(<\s*(link|mass|inertia)\b([^>]*)>)re");
  static const std::regex attr(R"re(([A-Za-z_]+)\s*=\s*("([^"]*)"|'([^']*)'))re");
  std::string link_name;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), tag); it != std::sregex_iterator();
       ++it) {
    const std::string kind = (*it)[1];
    const std::string attrs = (*it)[2];
    for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), attr);
         a != std::sregex_iterator(); ++a) {
      const std::string key = (*a)[1];
      const std::string value = (*a)[3].matched ? (*a)[3].str() : (*a)[4].str();
      if (kind == "link") {
        if (key == "name") link_name = value;
        continue;
      }
      if (kind == "mass" && key != "value") continue;
      // a number, all of it, and finite
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      std::string rest(end == nullptr ? "" : end);
      rest.erase(0, rest.find_first_not_of(" \t\r\n"));
      if (value.empty() || !rest.empty() || !std::isfinite(v)) {
        throw ConfigError(
            source, "link '" + link_name + "'.inertial." + kind + (kind == "mass" ? "" : "." + key),
            "must be a finite number, got '" + value + "'");
      }
    }
  }
}

ArmModel ParseArmModel(const std::string& urdf_xml, const std::string& source) {
  CheckInertialNumbers(urdf_xml, source);
  // urdfdom reports through console_bridge, a process-wide handler: serialise parsing
  static std::mutex mutex;
  urdf::ModelInterfaceSharedPtr urdf;
  std::string messages;
  {
    std::lock_guard<std::mutex> lock(mutex);
    CollectingHandler handler;
    console_bridge::useOutputHandler(&handler);
    try {
      urdf = urdf::parseURDF(urdf_xml);
    } catch (const std::exception& e) {
      console_bridge::restorePreviousOutputHandler();
      throw ConfigError(source, "robot", std::string("cannot parse URDF: ") + e.what());
    }
    console_bridge::restorePreviousOutputHandler();
    messages = handler.text();
  }
  if (!urdf) {
    throw ConfigError(source, "robot",
                      "cannot parse URDF" + (messages.empty() ? "" : ": " + messages));
  }

  ArmModel model;
  model.name = urdf->getName();
  model.source = source;
  const urdf::Link& root = *urdf->getRoot();
  model.base_link = root.name;

  // walk the serial chain: each movable joint starts a new moving link
  std::vector<std::pair<const urdf::Link*, Isometry3d>> leaves;
  SpatialInertia ignored_base;
  Isometry3d X_PJ_prefix = Isometry3d::Identity();  // fixed offsets before the first joint
  const urdf::Joint* joint =
      Lump(root, Isometry3d::Identity(), -1, source, &model, &ignored_base, &leaves);
  // fixed joints between the root and the first movable joint end up in the prefix
  if (joint != nullptr && joint->parent_link_name != root.name) {
    for (std::string name = joint->parent_link_name; name != root.name;) {
      const auto link = urdf->getLink(name);
      const auto& pj = link->parent_joint;
      X_PJ_prefix = ToIsometry(pj->parent_to_joint_origin_transform) * X_PJ_prefix;
      name = pj->parent_link_name;
    }
  }
  int moving = 0;
  std::vector<std::pair<const urdf::Link*, Isometry3d>> last_leaves;
  while (joint != nullptr) {
    if (moving >= kMaxDof) {
      throw ConfigError(source, "joint '" + joint->name + "'",
                        "more than " + std::to_string(kMaxDof) + " movable joints");
    }
    JointModel jm;
    jm.name = joint->name;
    Isometry3d X_PJ = ToIsometry(joint->parent_to_joint_origin_transform);
    if (moving == 0) {
      X_PJ = X_PJ_prefix * X_PJ;
    } else {
      // the joint may hang off a link lumped into the previous moving link
      const int f = model.FindFrame(joint->parent_link_name);
      if (f >= 0) X_PJ = model.frames[f].X_LF * X_PJ;
    }
    jm.X_PJ = X_PJ;
    const Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!(axis.norm() > 0.0)) {
      throw ConfigError(source, "joint '" + joint->name + "'.axis", "must be a non-zero vector");
    }
    jm.axis = axis.normalized();
    if (joint->type == urdf::Joint::CONTINUOUS) {
      jm.lower = -std::numeric_limits<double>::infinity();
      jm.upper = std::numeric_limits<double>::infinity();
    } else if (joint->limits) {
      jm.lower = joint->limits->lower;
      jm.upper = joint->limits->upper;
    }
    if (!joint->limits) {
      throw ConfigError(source, "joint '" + joint->name + "'.limit",
                        "missing (effort and velocity limits are required)");
    }
    jm.velocity_limit = joint->limits->velocity;
    jm.effort_limit = joint->limits->effort;
    if (joint->dynamics) {
      jm.damping = joint->dynamics->damping;
      jm.friction = joint->dynamics->friction;
    }
    model.joints.push_back(jm);

    const auto child = urdf->getLink(joint->child_link_name);
    if (!child) {
      throw ConfigError(source, "joint '" + joint->name + "'",
                        "child link '" + joint->child_link_name + "' not found");
    }
    LinkModel lm;
    lm.name = child->name;
    std::vector<std::pair<const urdf::Link*, Isometry3d>> sub_leaves;
    joint = Lump(*child, Isometry3d::Identity(), moving, source, &model, &lm.inertia, &sub_leaves);
    model.links.push_back(lm);
    last_leaves = std::move(sub_leaves);
    ++moving;
  }
  model.nq = moving;
  if (model.nq == 0) throw ConfigError(source, "robot", "has no revolute or continuous joints");
  // the end effector: the single leaf of the last link's fixed subtree, or its origin
  if (last_leaves.size() == 1) model.X_LE = last_leaves.front().second;
  ValidateArmModel(model);
  return model;
}

ArmModel LoadArmModel(const std::filesystem::path& path) {
  return ParseArmModel(ReadTextFile(path), path.string());
}

std::filesystem::path ResolveRobotPath(const std::string& entry,
                                       const std::filesystem::path& assets_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (entry.find('/') == std::string::npos && entry.find(".urdf") == std::string::npos) {
    const fs::path p = assets_dir / "robots" / (entry + ".urdf");
    if (fs::exists(p, ec)) return p;
    throw ConfigError("", "robot '" + entry + "'",
                      "unknown robot: no file " + p.string() + " (give a robot name from " +
                          (assets_dir / "robots").string() + " or a path to a URDF file)");
  }
  if (!fs::exists(entry, ec)) throw ConfigError(entry, "", "no such URDF file");
  return entry;
}

}  // namespace adb::sim
