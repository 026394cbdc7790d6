#include "sim/payload.h"

#include <cmath>

#include "common/check.h"
#include "common/config_error.h"
#include "common/json_fields.h"
#include "common/json_io.h"

namespace adb::sim {
namespace {

using nlohmann::json;

Vector3d Vec3(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_array() || j.size() != 3) {
    throw ConfigError(file, path, "must be an array of 3 numbers, got " + j.dump());
  }
  return Vector3d(JsonNumber(j[0], file, path + "[0]"), JsonNumber(j[1], file, path + "[1]"),
                  JsonNumber(j[2], file, path + "[2]"));
}

}  // namespace

Matrix3d ShapeInertia(const json& j, double m, const std::string& file, const std::string& path) {
  if (!j.is_object()) {
    throw ConfigError(file, path,
                      "must be a shape object (box, sphere, cylinder, point), got " + j.dump());
  }
  if (j.size() != 1) {
    throw ConfigError(file, path, "must name exactly one of box, sphere, cylinder, point");
  }
  const auto it = j.begin();
  const std::string key = it.key();
  const json& v = it.value();
  const std::string p = path + "." + key;
  Matrix3d I = Matrix3d::Zero();
  if (key == "box") {
    const Vector3d d = Vec3(v, file, p);
    if (!(d.minCoeff() > 0.0)) throw ConfigError(file, p, "dimensions must be > 0");
    I.diagonal() << m * (d.y() * d.y() + d.z() * d.z()) / 12.0,
        m * (d.x() * d.x() + d.z() * d.z()) / 12.0, m * (d.x() * d.x() + d.y() * d.y()) / 12.0;
  } else if (key == "sphere") {
    const double r = JsonPositive(v, file, p);
    I.diagonal().setConstant(0.4 * m * r * r);
  } else if (key == "cylinder") {
    if (!v.is_array() || v.size() != 2) throw ConfigError(file, p, "must be [radius, height]");
    const double r = JsonPositive(v[0], file, p + "[0]"), h = JsonPositive(v[1], file, p + "[1]");
    I.diagonal() << m * (3 * r * r + h * h) / 12.0, m * (3 * r * r + h * h) / 12.0, 0.5 * m * r * r;
  } else if (key == "point") {
    if (v != true) throw ConfigError(file, p, "must be true");
  } else {
    throw ConfigError(file, p, "unknown shape (allowed: box, sphere, cylinder, point)");
  }
  return I;
}

PayloadSpec ParsePayloadSpec(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_object()) throw ConfigError(file, path, "must be an object, got " + j.dump());
  for (const auto& [key, v] : j.items()) {
    if (key != "name" && key != "link" && key != "mass" && key != "com" && key != "inertia" &&
        key != "description") {
      throw ConfigError(file, path + "." + key,
                        "unknown key (allowed: name, link, mass, com, inertia, description)");
    }
  }
  PayloadSpec spec;
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw ConfigError(file, path + ".name", "must be a string");
    spec.name = j["name"].get<std::string>();
  }
  if (j.contains("link")) {
    if (!j["link"].is_string()) throw ConfigError(file, path + ".link", "must be a string");
    spec.frame = j["link"].get<std::string>();
  }
  if (!j.contains("mass")) throw ConfigError(file, path + ".mass", "missing");
  spec.inertia.mass = JsonNumber(j["mass"], file, path + ".mass");
  if (spec.inertia.mass < 0.0) {
    throw ConfigError(file, path + ".mass", "must be >= 0, got " + j["mass"].dump());
  }
  if (j.contains("com")) spec.inertia.com = Vec3(j["com"], file, path + ".com");
  if (j.contains("inertia")) {
    const json& in = j["inertia"];
    const std::string p = path + ".inertia";
    if (in.is_object()) {
      spec.inertia.inertia = ShapeInertia(in, spec.inertia.mass, file, p);
    } else if (in.is_array() && in.size() == 3) {
      spec.inertia.inertia.diagonal() = Vec3(in, file, p);
    } else if (in.is_array() && in.size() == 6) {
      double v[6];
      for (int k = 0; k < 6; ++k) v[k] = JsonNumber(in[k], file, p + "[" + std::to_string(k) + "]");
      spec.inertia.inertia << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
    } else {
      throw ConfigError(file, p,
                        "must be [ixx, iyy, izz], [ixx, ixy, ixz, iyy, iyz, izz] or a shape "
                        "object, got " +
                            in.dump());
    }
  }
  ValidateInertia(spec.inertia, file, path, true);
  return spec;
}

PayloadSpec LoadPayloadSpec(const std::string& entry, const std::filesystem::path& assets_dir) {
  namespace fs = std::filesystem;
  fs::path p = entry;
  if (entry.find('/') == std::string::npos && entry.find(".json") == std::string::npos) {
    p = assets_dir / "payloads" / (entry + ".json");
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      throw ConfigError("", "payload '" + entry + "'", "unknown payload: no file " + p.string());
    }
  }
  PayloadSpec spec = ParsePayloadSpec(ReadJsonFile(p), p.string(), "payload");
  if (spec.name.empty()) spec.name = p.stem().string();
  return spec;
}

Payload AttachPayload(const ArmModel& model, const PayloadSpec& spec, const std::string& file,
                      const std::string& path) {
  Payload out;
  out.name = spec.name;
  if (spec.frame.empty()) {
    out.link = model.nq - 1;
    out.inertia = TransformInertia(spec.inertia, model.X_LE);
    return out;
  }
  // "@k": the link moved by joint k (1-based), whatever the robot calls it
  if (spec.frame.size() > 1 && spec.frame[0] == '@') {
    int k = 0;
    try {
      k = std::stoi(spec.frame.substr(1));
    } catch (const std::exception&) {
      k = 0;
    }
    if (k < 1 || k > model.nq) {
      throw ConfigError(file, path + ".link",
                        "'" + spec.frame + "' must be @1 .. @" + std::to_string(model.nq) +
                            " on robot '" + model.name + "'");
    }
    out.link = k - 1;
    out.inertia = spec.inertia;
    return out;
  }
  const int f = model.FindFrame(spec.frame);
  if (f < 0) {
    std::string names;
    for (const FrameModel& fm : model.frames) names += (names.empty() ? "" : ", ") + fm.name;
    throw ConfigError(
        file, path + ".link",
        "unknown link '" + spec.frame + "' on robot '" + model.name + "' (links: " + names + ")");
  }
  out.link = model.frames[f].link;
  out.inertia = TransformInertia(spec.inertia, model.frames[f].X_LF);
  return out;
}

SpatialInertia PayloadOnLink(const std::vector<Payload>& payloads, int link) {
  SpatialInertia sum;
  for (const Payload& p : payloads) {
    if (p.link == link) sum = CombineInertia(sum, p.inertia);
  }
  return sum;
}

Vector10d PayloadInertialParameters(const std::vector<Payload>& payloads, int link) {
  // the parameters are linear in the bodies: sum those of every payload on the link
  Vector10d pi = Vector10d::Zero();
  for (const Payload& p : payloads) {
    if (p.link == link) pi += InertialParameters(p.inertia);
  }
  return pi;
}

Vector10d LinkInertialParameters(const ArmModel& model, const std::vector<Payload>& payloads,
                                 int link) {
  ADB_THROW_UNLESS_MSG(link >= 0 && link < model.nq, "link index out of range");
  return InertialParameters(model.links[link].inertia) + PayloadInertialParameters(payloads, link);
}

}  // namespace adb::sim
