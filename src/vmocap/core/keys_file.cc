// keys.json: reading, checking against the video, writing (motion_files.h).
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/json_fields.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/core/motion_files_internal.h"

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace file_fields;

namespace {

CameraTiltDegrees ReadCameraTilt(const json& j, const fs::path& path) {
  if (!j.is_object()) {
    throw InputError(path.string(), "camera_tilt", "expected {\"pitch_deg\": P, \"roll_deg\": R}");
  }
  CameraTiltDegrees tilt;
  tilt.pitch_deg =
      Number(Field(j, "pitch_deg", path, "camera_tilt"), path, "camera_tilt.pitch_deg");
  tilt.roll_deg = Number(Field(j, "roll_deg", path, "camera_tilt"), path, "camera_tilt.roll_deg");
  if (std::abs(tilt.pitch_deg) >= 90) {
    throw InputError(path.string(), "camera_tilt.pitch_deg", "expected -90 < pitch_deg < 90");
  }
  if (std::abs(tilt.roll_deg) > 180) {
    throw InputError(path.string(), "camera_tilt.roll_deg", "expected -180 <= roll_deg <= 180");
  }
  return tilt;
}

// keys.json's keyframes[i].depth: {part: "toward" | "away"}; `where` names the keyframe.
void ReadDepthHints(const json& depth,
                    const fs::path& path,
                    const std::string& where,
                    Keyframe* key) {
  if (!depth.is_object()) {
    throw InputError(path.string(),
                     where + ".depth",
                     "expected an object {part: \"toward\" | \"away\"}, got " + Excerpt(depth));
  }
  for (const auto& [name, value] : depth.items()) {
    const auto part = PartFromName(name);
    if (!part) {
      throw InputError(path.string(),
                       where + ".depth." + ShortText(name),
                       "unknown part (expected waist, chest, neck, head, or l_/r_ upper_arm, "
                       "forearm, hand, thigh, shin, foot)");
    }
    const std::string text = value.is_string() ? value.get<std::string>() : "";
    if (text != "toward" && text != "away") {
      throw InputError(path.string(),
                       where + ".depth." + ShortText(name),
                       "expected \"toward\" or \"away\", got " + Excerpt(value));
    }
    key->depth[Index(*part)] = text == "toward" ? DepthHint::kToward : DepthHint::kAway;
  }
}

}  // namespace

const char* DepthHintName(DepthHint hint) { return hint == DepthHint::kToward ? "toward" : "away"; }

KeysFile ReadKeysFile(const fs::path& path) {
  return KeysFromJson(ReadTextFile(path, kMaxKeysFileBytes), path);
}

KeysFile KeysFromJson(const std::string& text, const fs::path& path, bool allow_no_keyframes) {
  const json j = ParseJson(text, path);
  if (!j.is_object())
    throw InputError(path.string(), "", "expected a JSON object with \"keyframes\"");
  KeysFile keys;
  if (j.contains("version")) {
    // Compared as JSON, not through int: 4294967297 is not 1.
    if (!j["version"].is_number_integer() || j["version"] != 1) {
      throw InputError(path.string(), "version", "expected 1, got " + Excerpt(j["version"]));
    }
  }
  if (j.contains("video")) {
    if (!j["video"].is_string()) throw InputError(path.string(), "video", "expected a string");
    keys.video = j["video"].get<std::string>();
  }
  if (j.contains("camera") && !j["camera"].is_null())
    keys.camera = ReadIntrinsics(j["camera"], path);
  if (j.contains("camera_tilt") && !j["camera_tilt"].is_null())
    keys.camera_tilt = ReadCameraTilt(j["camera_tilt"], path);
  const json& frames = Field(j, "keyframes", path, "");
  if (!frames.is_array() || (frames.empty() && !allow_no_keyframes)) {
    throw InputError(path.string(), "keyframes", "expected a non-empty array of keyframes");
  }
  std::set<int> seen;
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string where = "keyframes[" + std::to_string(i) + "]";
    Keyframe key;
    key.frame = FrameIndex(Field(frames[i], "frame", path, where), path, where + ".frame");
    if (!seen.insert(key.frame).second) {
      throw InputError(path.string(),
                       where + ".frame",
                       "frame " + std::to_string(key.frame) + " is keyed twice");
    }
    const json& joints = Field(frames[i], "joints", path, where);
    if (!joints.is_object())
      throw InputError(path.string(), where + ".joints", "expected an object");
    for (const auto& [name, value] : joints.items()) {
      const Landmark landmark = LandmarkKey(name, path, where + ".joints");
      const Eigen::Vector2d p = Point2(value, path, where + ".joints." + name);
      if (p.cwiseAbs().maxCoeff() > kMaxIntrinsicPx) {
        throw InputError(path.string(),
                         where + ".joints." + name,
                         "a coordinate is beyond the limit of +-1e6 px");
      }
      key.joints[Index(landmark)] = p;
    }
    if (frames[i].contains("depth")) ReadDepthHints(frames[i]["depth"], path, where, &key);
    keys.keyframes.push_back(key);
  }
  std::sort(keys.keyframes.begin(), keys.keyframes.end(), [](const Keyframe& a, const Keyframe& b) {
    return a.frame < b.frame;
  });
  if (j.contains("exclude")) {
    const json& exclude = j["exclude"];
    if (!exclude.is_array())
      throw InputError(path.string(), "exclude", "expected an array of part names");
    for (size_t i = 0; i < exclude.size(); ++i) {
      const auto part =
          exclude[i].is_string() ? PartFromName(exclude[i].get<std::string>()) : std::nullopt;
      if (!part) {
        throw InputError(
            path.string(),
            "exclude[" + std::to_string(i) + "]",
            "unknown part " + Excerpt(exclude[i]) +
                " (expected waist, chest, neck, head, or l_/r_ upper_arm, forearm, hand, "
                "thigh, shin, foot)");
      }
      keys.exclude.push_back(*part);
    }
  }
  return keys;
}

std::string KeysToJson(const KeysFile& keys) {
  json j;
  j["version"] = 1;
  j["video"] = keys.video;
  if (keys.camera) j["camera"] = IntrinsicsToJson(*keys.camera);
  if (keys.camera_tilt) {
    j["camera_tilt"] = {{"pitch_deg", keys.camera_tilt->pitch_deg},
                        {"roll_deg", keys.camera_tilt->roll_deg}};
  }
  std::vector<Keyframe> sorted = keys.keyframes;
  std::sort(
      sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.frame < b.frame; });
  json frames = json::array();
  for (const Keyframe& key : sorted) {
    json joints = json::object();
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (key.joints[i])
        joints[LandmarkName(LandmarkAt(i))] = {key.joints[i]->x(), key.joints[i]->y()};
    }
    json frame = {{"frame", key.frame}, {"joints", joints}};
    const json depth = DepthToJson(key.depth);
    if (!depth.empty()) frame["depth"] = depth;
    frames.push_back(frame);
  }
  j["keyframes"] = frames;
  if (!keys.exclude.empty()) {
    json exclude = json::array();
    for (Part part : keys.exclude) exclude.push_back(PartName(part));
    j["exclude"] = exclude;
  }
  return j.dump(2) + "\n";
}

void CheckKeyframesInVideo(const KeysFile& keys, int num_frames, const fs::path& path) {
  for (size_t i = 0; i < keys.keyframes.size(); ++i) {
    if (keys.keyframes[i].frame >= num_frames) {
      throw InputError(path.string(),
                       "keyframes[" + std::to_string(i) + "].frame",
                       "frame " + std::to_string(keys.keyframes[i].frame) +
                           " is beyond the video (" + std::to_string(num_frames) +
                           " frames, expected 0.." + std::to_string(num_frames - 1) + ")");
    }
  }
}

void CheckKeysForVideo(
    const KeysFile& keys, int num_frames, int width, int height, const fs::path& path) {
  CheckKeyframesInVideo(keys, num_frames, path);
  // Landmarks far outside the image would make matching set-up and fitting work in proportion to
  // their distance.
  for (size_t i = 0; i < keys.keyframes.size(); ++i) {
    for (int l = 0; l < kNumLandmarks; ++l) {
      const auto& p = keys.keyframes[i].joints[l];
      if (!p || (p->x() >= -width && p->x() <= 2.0 * width && p->y() >= -height &&
                 p->y() <= 2.0 * height)) {
        continue;
      }
      throw InputError(path.string(),
                       "keyframes[" + std::to_string(i) + "].joints." + LandmarkName(LandmarkAt(l)),
                       "(" + Shown(p->x()) + ", " + Shown(p->y()) +
                           ") is more than one image size outside the " + std::to_string(width) +
                           "x" + std::to_string(height) + " video");
    }
  }
  if (!keys.camera) return;
  const CameraIntrinsics& c = *keys.camera;
  const double side = std::max(width, height);
  auto check = [&](const char* name, double value, double low, double high, const char* meaning) {
    if (value >= low && value <= high) return;
    throw InputError(path.string(),
                     std::string("camera.") + name,
                     Shown(value) + " px is outside " + Shown(low) + ".." + Shown(high) +
                         " for this " + std::to_string(width) + "x" + std::to_string(height) +
                         " video (" + meaning + ")");
  };
  const char* focal = "a field of view along the longer side between 0.6 and 157 degrees";
  check("fx", c.fx, kMinFocalPerSide * side, kMaxFocalPerSide * side, focal);
  check("fy", c.fy, kMinFocalPerSide * side, kMaxFocalPerSide * side, focal);
  const char* centre = "the principal point at most one image size outside the image";
  check("cx", c.cx, -width, 2.0 * width, centre);
  check("cy", c.cy, -height, 2.0 * height, centre);
}

PinholeCamera CameraFor(const KeysFile& keys, int width, int height) {
  PinholeCamera camera = PinholeCamera::Default(width, height);
  if (keys.camera) {
    camera.fx = keys.camera->fx;
    camera.fy = keys.camera->fy;
    camera.cx = keys.camera->cx;
    camera.cy = keys.camera->cy;
  }
  return camera;
}

}  // namespace vmocap
