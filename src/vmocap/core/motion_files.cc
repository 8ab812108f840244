// result.json and truth.json: reading and writing (motion_files.h); keys.json is in keys_file.cc.
#include "vmocap/core/motion_files.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/json_fields.h"
#include "vmocap/core/motion_files_internal.h"

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;

namespace file_fields {

// A number for messages: "1e-300", "-1e+09", "640".
std::string Shown(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

// Frame indices are 32-bit ints: larger values are refused, never cut (4294967316 is not 20).
int FrameIndex(const json& value, const fs::path& path, const std::string& where) {
  return static_cast<int>(Integer(value, 0, std::numeric_limits<int>::max(), path, where));
}

// JSON numbers cannot be NaN; files written by other tools sometimes carry them as strings or null.
Eigen::Vector2d Point2(const json& value, const fs::path& path, const std::string& where) {
  if (!value.is_array() || value.size() != 2) {
    throw InputError(path.string(), where, "expected [x, y] in pixels, got " + Excerpt(value));
  }
  return {Number(value[0], path, where + "[0]"), Number(value[1], path, where + "[1]")};
}

Eigen::Vector3d Point3(const json& value, const fs::path& path, const std::string& where) {
  if (!value.is_array() || value.size() != 3) {
    throw InputError(path.string(), where, "expected [x, y, z] in metres, got " + Excerpt(value));
  }
  return {Number(value[0], path, where + "[0]"),
          Number(value[1], path, where + "[1]"),
          Number(value[2], path, where + "[2]")};
}

Landmark LandmarkKey(const std::string& name, const fs::path& path, const std::string& where) {
  const auto landmark = LandmarkFromName(name);
  if (!landmark) {
    throw InputError(
        path.string(),
        where + "." + ShortText(name),
        "unknown landmark (expected one of head_top, neck, chest, pelvis, l_/r_ shoulder, "
        "elbow, wrist, hand_tip, hip, knee, ankle, toe)");
  }
  return *landmark;
}

CameraIntrinsics ReadIntrinsics(const json& j, const fs::path& path) {
  CameraIntrinsics c;
  c.fx = Number(Field(j, "fx", path, "camera"), path, "camera.fx");
  c.fy = Number(Field(j, "fy", path, "camera"), path, "camera.fy");
  c.cx = Number(Field(j, "cx", path, "camera"), path, "camera.cx");
  c.cy = Number(Field(j, "cy", path, "camera"), path, "camera.cy");
  if (c.fx <= 0 || c.fy <= 0)
    throw InputError(path.string(), "camera", "focal lengths must be > 0");
  for (const auto& [name, value] :
       {std::pair{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}}) {
    if (std::abs(value) > kMaxIntrinsicPx) {
      throw InputError(path.string(),
                       std::string("camera.") + name,
                       Shown(value) + " px is beyond the limit of +-1e6 px");
    }
  }
  return c;
}

json IntrinsicsToJson(const CameraIntrinsics& c) {
  return {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}};
}

// {part: "toward" | "away"} of the parts `depth` gives, as keys.json's hints and result.json's
// keyframe_depth write them.
json DepthToJson(const std::array<std::optional<DepthHint>, kNumParts>& depth) {
  json out = json::object();
  for (int p = 0; p < kNumParts; ++p) {
    if (depth[p]) out[PartName(PartAt(p))] = *depth[p] == DepthHint::kToward ? "toward" : "away";
  }
  return out;
}

}  // namespace file_fields

namespace {

using namespace file_fields;

// A {landmark: value} object at `field`: each value read by `read(value, its field)`, `given`
// set for the landmarks it names (the others keep `fill`).
template <typename T, typename Read>
std::array<T, kNumLandmarks> ReadLandmarkMap(const json& map,
                                             const fs::path& path,
                                             const std::string& field,
                                             T fill,
                                             Read read,
                                             std::array<bool, kNumLandmarks>* given) {
  std::array<T, kNumLandmarks> values;
  values.fill(fill);
  given->fill(false);
  for (const auto& [name, value] : map.items()) {
    const Landmark l = LandmarkKey(name, path, field);
    values[Index(l)] = read(value, field + "." + name);
    (*given)[Index(l)] = true;
  }
  return values;
}

// The first landmark `given` lacks, if any.
std::optional<Landmark> MissingLandmark(const std::array<bool, kNumLandmarks>& given) {
  for (int l = 0; l < kNumLandmarks; ++l)
    if (!given[l]) return LandmarkAt(l);
  return std::nullopt;
}

// Throws InputError at `field` naming the first landmark `given` lacks.
void RequireAllLandmarks(const std::array<bool, kNumLandmarks>& given,
                         const fs::path& path,
                         const std::string& field) {
  if (const std::optional<Landmark> missing = MissingLandmark(given)) {
    throw InputError(
        path.string(), field, "landmark " + LandmarkName(*missing) + " missing (all 20 expected)");
  }
}

// {landmark: value_of(index)} for all 20 landmarks.
template <typename ValueOf>
json LandmarkObject(ValueOf value_of) {
  json map = json::object();
  for (int l = 0; l < kNumLandmarks; ++l) map[LandmarkName(LandmarkAt(l))] = value_of(l);
  return map;
}

// An image side in pixels; any number (tools write 640 or 640.0), bounded before the cast.
int ImageSide(const json& value, const fs::path& path, const std::string& where) {
  const double v = Number(value, path, where);
  if (v < 0 || v > kMaxImageSidePx) {
    throw InputError(path.string(),
                     where,
                     "expected an image size in pixels, 0.." + std::to_string(kMaxImageSidePx));
  }
  return static_cast<int>(v);
}

// The world-frame fields of a result.json frame: "joints3d_world" (all 20 or ignored, as
// "joints3d"), "contacts" and "feet_world".
void ReadWorldFields(const json& f,
                     const fs::path& path,
                     const std::string& where,
                     MotionFrame* frame) {
  if (f.contains("joints3d_world") && f["joints3d_world"].is_object()) {
    std::array<bool, kNumLandmarks> have;
    const Landmarks3d p3 = ReadLandmarkMap(
        f["joints3d_world"],
        path,
        where + ".joints3d_world",
        Eigen::Vector3d(Eigen::Vector3d::Zero()),
        [&](const json& value, const std::string& at) { return Point3(value, path, at); },
        &have);
    if (!MissingLandmark(have)) frame->joints3d_world = p3;
  }
  if (f.contains("contacts")) {
    const json& c = f["contacts"];
    if (!c.is_object())
      throw InputError(path.string(), where + ".contacts", "expected {\"l_heel\": true, ...}");
    FootContacts contacts{};
    for (const auto& [name, value] : c.items()) {
      const auto it = std::find(kFootPointNames.begin(), kFootPointNames.end(), name);
      if (it == kFootPointNames.end()) {
        throw InputError(path.string(),
                         where + ".contacts." + ShortText(name),
                         "unknown foot point (expected l_heel, l_toe, r_heel, r_toe)");
      }
      if (!value.is_boolean())
        throw InputError(
            path.string(), where + ".contacts." + ShortText(name), "expected true/false");
      contacts[it - kFootPointNames.begin()] = value.get<bool>();
    }
    frame->contacts = contacts;
  }
  if (f.contains("feet_world")) {
    const json& c = f["feet_world"];
    const std::string field = where + ".feet_world";
    if (!c.is_object() || c.size() != kNumFootPoints)
      throw InputError(path.string(), field, "expected {\"l_heel\": [x, y, z], ...} for all 4");
    std::array<Eigen::Vector3d, kNumFootPoints> feet;
    for (int k = 0; k < kNumFootPoints; ++k) {
      if (!c.contains(kFootPointNames[k]))
        throw InputError(path.string(), field + "." + kFootPointNames[k], "missing");
      feet[k] = Point3(c[kFootPointNames[k]], path, field + "." + kFootPointNames[k]);
    }
    frame->feet_world = feet;
  }
}

CameraFromWorld ReadCameraFromWorld(const json& j, const fs::path& path) {
  const std::string where = "camera_from_world";
  const json& r = Field(j, "R", path, where);
  if (!r.is_array() || r.size() != 3)
    throw InputError(path.string(), where + ".R", "expected 3 rows of 3 numbers");
  CameraFromWorld pose;
  for (int i = 0; i < 3; ++i) {
    const std::string row = where + ".R[" + std::to_string(i) + "]";
    if (!r[i].is_array() || r[i].size() != 3)
      throw InputError(path.string(), row, "expected 3 numbers");
    for (int k = 0; k < 3; ++k)
      pose.rotation(i, k) = Number(r[i][k], path, row + "[" + std::to_string(k) + "]");
  }
  pose.translation = Point3(Field(j, "t", path, where), path, where + ".t");
  return pose;
}

}  // namespace

MotionFile ReadMotionFile(const fs::path& path) {
  return MotionFromJson(ReadTextFile(path, kMaxMotionFileBytes), path);
}

MotionFile MotionFromJson(const std::string& text, const fs::path& path) {
  const json j = ParseJson(text, path);
  if (!j.is_object()) throw InputError(path.string(), "", "expected a JSON object with \"frames\"");
  MotionFile motion;
  if (j.contains("video") && j["video"].is_string()) motion.video = j["video"].get<std::string>();
  if (j.contains("width")) motion.width = ImageSide(j["width"], path, "width");
  if (j.contains("height")) motion.height = ImageSide(j["height"], path, "height");
  if (j.contains("fps")) motion.fps = Number(j["fps"], path, "fps");
  if (j.contains("camera") && !j["camera"].is_null())
    motion.camera = ReadIntrinsics(j["camera"], path);
  if (j.contains("world_up")) {
    if (j["world_up"] != "z" && j["world_up"] != "y")
      throw InputError(path.string(), "world_up", "expected \"z\" or \"y\"");
    motion.world_up = j["world_up"].get<std::string>();
  }
  if (j.contains("camera_from_world"))
    motion.camera_from_world = ReadCameraFromWorld(j["camera_from_world"], path);
  const json& frames = Field(j, "frames", path, "");
  if (!frames.is_array()) throw InputError(path.string(), "frames", "expected an array");
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    const json& f = frames[i];
    MotionFrame frame;
    frame.frame = FrameIndex(Field(f, "frame", path, where), path, where + ".frame");
    // result.json's "joints" has all 20 landmarks; the truth layout's "joints2d" may have fewer
    // (a detector's reference lacks head_top, chest and the hand tips).
    const bool result_layout = f.contains("joints");
    const char* key2d = result_layout ? "joints" : "joints2d";
    const json& joints = Field(f, key2d, path, where);
    if (!joints.is_object())
      throw InputError(path.string(), where + "." + key2d, "expected an object {landmark: [x, y]}");
    const auto point2 = [&](const json& value, const std::string& at) {
      return Point2(value, path, at);
    };
    const auto point3 = [&](const json& value, const std::string& at) {
      return Point3(value, path, at);
    };
    frame.joints = ReadLandmarkMap(joints,
                                   path,
                                   where + "." + key2d,
                                   Eigen::Vector2d(Eigen::Vector2d::Zero()),
                                   point2,
                                   &frame.has_joint);
    if (result_layout) RequireAllLandmarks(frame.has_joint, path, where + "." + key2d);
    const char* key3d = f.contains("joints3d")       ? "joints3d"
                        : f.contains("joints3d_cam") ? "joints3d_cam"
                                                     : nullptr;
    if (key3d && f[key3d].is_object() && !f[key3d].empty()) {
      frame.joints3d = ReadLandmarkMap(f[key3d],
                                       path,
                                       where + "." + key3d,
                                       Eigen::Vector3d(Eigen::Vector3d::Zero()),
                                       point3,
                                       &frame.has_joint3d);
    }
    std::array<bool, kNumLandmarks> given;
    if (f.contains("visible")) {
      frame.visible = ReadLandmarkMap(
          f["visible"],
          path,
          where + ".visible",
          true,
          [&](const json& value, const std::string& at) {
            if (!value.is_boolean()) throw InputError(path.string(), at, "expected true/false");
            return value.get<bool>();
          },
          &given);
    }
    if (f.contains("residual") && !f["residual"].is_null())
      frame.residual = Number(f["residual"], path, where + ".residual");
    if (f.contains("confidence") && !f["confidence"].is_null())
      frame.confidence = Number(f["confidence"], path, where + ".confidence");
    if (f.contains("landmark_confidence") && !f["landmark_confidence"].is_null()) {
      const std::string field = where + ".landmark_confidence";
      if (!f["landmark_confidence"].is_object())
        throw InputError(path.string(), field, "expected an object {landmark: 0..1}");
      frame.landmark_confidence = ReadLandmarkMap(
          f["landmark_confidence"],
          path,
          field,
          0.0,
          [&](const json& value, const std::string& at) {
            const double c = Number(value, path, at);
            if (!(c >= 0 && c <= 1))
              throw InputError(path.string(), at, "expected a number in 0..1");
            return c;
          },
          &given);
      RequireAllLandmarks(given, path, field);
    }
    ReadWorldFields(f, path, where, &frame);
    motion.frames.push_back(frame);
  }
  return motion;
}

std::string MotionToJson(const MotionFile& motion, bool as_truth) {
  json j;
  j["version"] = 1;
  j["video"] = motion.video;
  j["width"] = motion.width;
  j["height"] = motion.height;
  j["fps"] = motion.fps;
  if (motion.camera) j["camera"] = IntrinsicsToJson(*motion.camera);
  if (motion.world_up) j["world_up"] = *motion.world_up;
  if (motion.camera_from_world) {
    const CameraFromWorld& pose = *motion.camera_from_world;
    json r = json::array();
    for (int i = 0; i < 3; ++i)
      r.push_back({pose.rotation(i, 0), pose.rotation(i, 1), pose.rotation(i, 2)});
    j["camera_from_world"] = {
        {"R", r}, {"t", {pose.translation.x(), pose.translation.y(), pose.translation.z()}}};
  }
  if (motion.floor) {
    const FloorEstimate& f = *motion.floor;
    const auto round = [](double v, double per_unit) {
      return std::round(v * per_unit) / per_unit;
    };
    j["floor"] = {{"pitch_deg", round(f.pitch_deg, 100)},
                  {"roll_deg", round(f.roll_deg, 100)},
                  {"pitch_sd_deg", round(f.pitch_sd_deg, 100)},
                  {"roll_sd_deg", round(f.roll_sd_deg, 100)},
                  {"camera_height_m", round(f.camera_height_m, 1000)},
                  {"from", f.from_keys ? "keys.json" : "feet"}};
  }
  // The frames are written one at a time into the text (the same bytes as dumping one tree): a
  // whole clip's tree takes several times the text's memory (docs/experiments/speed.md#S14).
  j["frames"] = json::array();
  std::string frames_text;
  for (const MotionFrame& frame : motion.frames) {
    json f;
    f["frame"] = frame.frame;
    json joints = json::object();
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (frame.has_joint[l])
        joints[LandmarkName(LandmarkAt(l))] = {frame.joints[l].x(), frame.joints[l].y()};
    }
    f["joints"] = joints;
    if (as_truth) f["joints2d"] = joints;
    if (frame.joints3d) {
      json j3 = json::object();
      for (int l = 0; l < kNumLandmarks; ++l) {
        if (!frame.has_joint3d[l]) continue;
        const Eigen::Vector3d& p = (*frame.joints3d)[l];
        j3[LandmarkName(LandmarkAt(l))] = {p.x(), p.y(), p.z()};
      }
      f["joints3d"] = j3;
    }
    if (frame.visible) f["visible"] = LandmarkObject([&](int l) { return (*frame.visible)[l]; });
    if (frame.residual) f["residual"] = *frame.residual;
    if (frame.confidence) f["confidence"] = *frame.confidence;
    if (frame.landmark_confidence) {
      f["landmark_confidence"] =
          LandmarkObject([&](int l) { return (*frame.landmark_confidence)[l]; });
    }
    if (frame.joints3d_world) {
      f["joints3d_world"] = LandmarkObject([&](int l) {
        const Eigen::Vector3d& p = (*frame.joints3d_world)[l];
        return json{p.x(), p.y(), p.z()};
      });
    }
    if (frame.contacts) {
      json c = json::object();
      for (int k = 0; k < kNumFootPoints; ++k) c[kFootPointNames[k]] = (*frame.contacts)[k];
      f["contacts"] = c;
    }
    if (frame.feet_world) {
      json c = json::object();
      for (int k = 0; k < kNumFootPoints; ++k) {
        const Eigen::Vector3d& p = (*frame.feet_world)[k];
        c[kFootPointNames[k]] = {p.x(), p.y(), p.z()};
      }
      f["feet_world"] = c;
    }
    // An element of the top-level "frames" array: its lines indented by two more spaces.
    const std::string text = f.dump(1);
    if (frames_text.empty()) {
      // Room for every frame and the rest of the file, so that neither the frames nor the header
      // put in front of them below copy the text (pages reserved but not written cost nothing).
      frames_text.reserve(2 * (text.size() + 64) * motion.frames.size() + 65536);
    }
    frames_text += frames_text.empty() ? "[\n  " : ",\n  ";
    for (char c : text) {
      frames_text += c;
      if (c == '\n') frames_text += "  ";
    }
  }
  if (!frames_text.empty()) frames_text += "\n ]";
  if (!motion.dimensions.empty()) {
    json dimensions = json::object();
    for (const auto& [name, metres] : motion.dimensions) dimensions[name] = metres;
    j["dimensions"] = dimensions;
  }
  if (!motion.keyframe_depth.empty()) {
    json keyframes = json::array();
    for (const KeyframeDepth& k : motion.keyframe_depth) {
      json margin = json::object(), unsure = json::array();
      for (int p = 0; p < kNumParts; ++p) {
        const std::string& part = PartName(PartAt(p));
        if (k.margin[p]) margin[part] = std::round(100 * *k.margin[p]) / 100;
        if (k.unsure[p]) unsure.push_back(part);
      }
      keyframes.push_back({{"frame", k.frame},
                           {"depth", DepthToJson(k.depth)},
                           {"margin", margin},
                           {"unsure", unsure}});
    }
    j["keyframe_depth"] = keyframes;
  }
  for (const KeyframeSideDoubt& d : motion.keyframe_side_doubts) {
    j["keyframe_side_doubts"].push_back({{"frame", d.frame},
                                         {"limb", d.legs ? "legs" : "arms"},
                                         {"keyed_px", std::round(10 * d.keyed_px) / 10},
                                         {"swapped_px", std::round(10 * d.swapped_px) / 10}});
  }
  std::string text = j.dump(1) + "\n";
  if (frames_text.empty()) return text;
  // The one unescaped top-level "frames" key (a string's quotes are escaped): its [] becomes the
  // frames' text, the rest of the file put around that text in place.
  const std::string empty = "\n \"frames\": []";
  const size_t at = text.find(empty);
  VMOCAP_CHECK(at != std::string::npos) << "no frames array in the result text";
  const size_t split = at + empty.size() - 2;
  frames_text.insert(0, text, 0, split);
  frames_text.append(text, split + 2, std::string::npos);
  return frames_text;
}

}  // namespace vmocap
