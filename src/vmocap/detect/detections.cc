// detections.json's writer and reader, and MediaPipe's 33 landmarks mapped onto the contract's
// names.
#include "vmocap/detect/detections.h"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/json_fields.h"

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::array<std::string_view, kNumMediaPipeLandmarks> kMediaPipeNames = {
    "nose",        "left_eye_inner",  "left_eye",        "left_eye_outer", "right_eye_inner",
    "right_eye",   "right_eye_outer", "left_ear",        "right_ear",      "mouth_left",
    "mouth_right", "left_shoulder",   "right_shoulder",  "left_elbow",     "right_elbow",
    "left_wrist",  "right_wrist",     "left_pinky",      "right_pinky",    "left_index",
    "right_index", "left_thumb",      "right_thumb",     "left_hip",       "right_hip",
    "left_knee",   "right_knee",      "left_ankle",      "right_ankle",    "left_heel",
    "right_heel",  "left_foot_index", "right_foot_index"};

// The contract landmarks MediaPipe gives directly: (MediaPipe index, landmark). MediaPipe's left
// and right are the subject's own, as the contract's.
struct DirectLandmark {
  int mediapipe;
  Landmark landmark;
};
constexpr std::array<DirectLandmark, 14> kDirect = {{
    {11, Landmark::kLShoulder},
    {12, Landmark::kRShoulder},
    {13, Landmark::kLElbow},
    {14, Landmark::kRElbow},
    {15, Landmark::kLWrist},
    {16, Landmark::kRWrist},
    {23, Landmark::kLHip},
    {24, Landmark::kRHip},
    {25, Landmark::kLKnee},
    {26, Landmark::kRKnee},
    {27, Landmark::kLAnkle},
    {28, Landmark::kRAnkle},
    {31, Landmark::kLToe},
    {32, Landmark::kRToe},
}};

// Midpoints of two MediaPipe landmarks: (first, second, landmark).
struct MidLandmark {
  int first, second;
  Landmark landmark;
};
constexpr std::array<MidLandmark, 2> kMidpoints = {{
    {11, 12, Landmark::kNeck},
    {23, 24, Landmark::kPelvis},
}};

bool IsMapped(int mediapipe) {
  return std::any_of(kDirect.begin(), kDirect.end(), [&](const DirectLandmark& d) {
    return d.mediapipe == mediapipe;
  });
}

DetectedPoint ToPixels(const MediaPipeLandmark& p, int width, int height) {
  return {Eigen::Vector2d(p.x * width - 0.5, p.y * height - 0.5), p.visibility};
}

Eigen::Vector3d ToVector(const MediaPipeLandmark& p) { return {p.x, p.y, p.z}; }

json PointToJson(const DetectedPoint& p) { return {p.pixel.x(), p.pixel.y(), p.score}; }

DetectedPoint PointFromJson(const json& value, const fs::path& path, const std::string& where) {
  if (!value.is_array() || value.size() != 3) {
    throw InputError(path.string(), where, "expected [x, y, score], got " + Excerpt(value));
  }
  DetectedPoint p{{Number(value[0], path, where + "[0]"), Number(value[1], path, where + "[1]")},
                  Number(value[2], path, where + "[2]")};
  if (p.score < 0 || p.score > 1) {
    throw InputError(
        path.string(), where + "[2]", "expected a score in 0..1, got " + Excerpt(value[2]));
  }
  return p;
}

Landmark LandmarkKey(const std::string& name, const fs::path& path, const std::string& where) {
  const auto landmark = LandmarkFromName(name);
  if (!landmark) {
    throw InputError(path.string(),
                     where + "." + name,
                     "unknown landmark (expected a contract name: head_top, neck, chest, pelvis, "
                     "l_/r_ shoulder, elbow, wrist, hand_tip, hip, knee, ankle, toe)");
  }
  return *landmark;
}

const json& ObjectField(const json& object,
                        const std::string& key,
                        const fs::path& path,
                        const std::string& where) {
  const json& value = Field(object, key, path, where);
  if (!value.is_object()) {
    throw InputError(path.string(), where + "." + key, "expected an object, got " + Excerpt(value));
  }
  return value;
}

std::string OptionalString(const json& j, const std::string& key, const fs::path& path) {
  if (!j.contains(key)) return "";
  if (!j[key].is_string()) {
    throw InputError(path.string(), key, "expected a string, got " + Excerpt(j[key]));
  }
  return j[key].get<std::string>();
}

}  // namespace

bool FrameDetection::found() const {
  return std::any_of(joints.begin(), joints.end(), [](const auto& p) { return p.has_value(); });
}

const std::array<std::string_view, kNumMediaPipeLandmarks>& MediaPipeLandmarkNames() {
  return kMediaPipeNames;
}

MediaPipePose MediaPipePoseFromJson(const json& value) {
  if (!value.is_array() || value.size() != kNumMediaPipeLandmarks) {
    throw std::runtime_error("the page posted a pose that is not 33 landmarks");
  }
  MediaPipePose pose;
  for (int i = 0; i < kNumMediaPipeLandmarks; ++i) {
    const json& p = value[i];
    if (!p.is_array() || p.size() != 4 ||
        !std::all_of(p.begin(), p.end(), [](const json& v) { return v.is_number(); })) {
      throw std::runtime_error("the page posted a landmark that is not [x, y, z, visibility]");
    }
    pose[i] = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), p[3].get<double>()};
  }
  return pose;
}

FrameDetection FrameFromMediaPipe(
    int frame, const MediaPipePose& image, const MediaPipePose& world, int width, int height) {
  FrameDetection detection;
  detection.frame = frame;
  for (const DirectLandmark& d : kDirect) {
    detection.joints[Index(d.landmark)] = ToPixels(image[d.mediapipe], width, height);
    detection.joints3d_world[Index(d.landmark)] = ToVector(world[d.mediapipe]);
  }
  for (const MidLandmark& m : kMidpoints) {
    const DetectedPoint a = ToPixels(image[m.first], width, height);
    const DetectedPoint b = ToPixels(image[m.second], width, height);
    detection.joints[Index(m.landmark)] =
        DetectedPoint{0.5 * (a.pixel + b.pixel), std::min(a.score, b.score)};
    detection.joints3d_world[Index(m.landmark)] =
        0.5 * (ToVector(world[m.first]) + ToVector(world[m.second]));
  }
  for (int i = 0; i < kNumMediaPipeLandmarks; ++i) {
    if (IsMapped(i)) continue;
    detection.extra_joints[std::string(kMediaPipeNames[i])] = ToPixels(image[i], width, height);
  }
  return detection;
}

std::string DetectionsToJson(const DetectionsFile& detections) {
  json j;
  j["version"] = detections.version;
  j["video"] = detections.video;
  j["width"] = detections.width;
  j["height"] = detections.height;
  j["fps"] = detections.fps;
  j["detector"] = detections.detector;
  j["package"] = detections.package;
  j["model"] = detections.model;
  if (detections.input_width > 0)
    j["input_size"] = {detections.input_width, detections.input_height};
  json frames = json::array();
  for (const FrameDetection& frame : detections.frames) {
    json f;
    f["frame"] = frame.frame;
    json joints = json::object(), world = json::object(), extra = json::object();
    for (int l = 0; l < kNumLandmarks; ++l) {
      const std::string& name = LandmarkName(LandmarkAt(l));
      if (frame.joints[l]) joints[name] = PointToJson(*frame.joints[l]);
      if (const auto& p = frame.joints3d_world[l]) world[name] = {p->x(), p->y(), p->z()};
    }
    for (const auto& [name, point] : frame.extra_joints) extra[name] = PointToJson(point);
    f["joints"] = joints;
    f["joints3d_world"] = world;
    f["extra_joints"] = extra;
    frames.push_back(f);
  }
  j["frames"] = frames;
  return j.dump(1) + "\n";
}

DetectionsFile DetectionsFromJson(const std::string& text, const fs::path& path) {
  const json j = ParseJson(text, path);
  if (!j.is_object()) throw InputError(path.string(), "", "expected a JSON object");
  DetectionsFile d;
  if (j.contains("version") && j["version"] != 1) {
    throw InputError(path.string(), "version", "expected 1, got " + Excerpt(j["version"]));
  }
  d.video = OptionalString(j, "video", path);
  d.detector = OptionalString(j, "detector", path);
  d.package = OptionalString(j, "package", path);
  d.model = OptionalString(j, "model", path);
  if (j.contains("width")) d.width = static_cast<int>(Number(j["width"], path, "width"));
  if (j.contains("height")) d.height = static_cast<int>(Number(j["height"], path, "height"));
  if (j.contains("fps")) d.fps = Number(j["fps"], path, "fps");
  if (j.contains("input_size")) {
    const json& size = j["input_size"];
    if (!size.is_array() || size.size() != 2) {
      throw InputError(
          path.string(), "input_size", "expected [width, height], got " + Excerpt(size));
    }
    d.input_width = static_cast<int>(Number(size[0], path, "input_size[0]"));
    d.input_height = static_cast<int>(Number(size[1], path, "input_size[1]"));
  }
  const json& frames = Field(j, "frames", path, "");
  if (!frames.is_array()) throw InputError(path.string(), "frames", "expected an array");
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    const json& f = frames[i];
    if (!f.is_object()) throw InputError(path.string(), where, "expected an object");
    const json& index = Field(f, "frame", path, where);
    FrameDetection frame;
    frame.frame = static_cast<int>(
        Integer(index, 0, std::numeric_limits<int>::max(), path, where + ".frame"));
    if (!d.frames.empty() && frame.frame <= d.frames.back().frame) {
      throw InputError(path.string(),
                       where + ".frame",
                       "expected frames in increasing order, got " + Excerpt(index) + " after " +
                           std::to_string(d.frames.back().frame));
    }
    for (const auto& [name, value] : ObjectField(f, "joints", path, where).items()) {
      const Landmark l = LandmarkKey(name, path, where + ".joints");
      frame.joints[Index(l)] = PointFromJson(value, path, where + ".joints." + name);
    }
    if (f.contains("joints3d_world")) {
      for (const auto& [name, value] : ObjectField(f, "joints3d_world", path, where).items()) {
        const Landmark l = LandmarkKey(name, path, where + ".joints3d_world");
        const std::string at = where + ".joints3d_world." + name;
        if (!value.is_array() || value.size() != 3) {
          throw InputError(
              path.string(), at, "expected [x, y, z] in metres, got " + Excerpt(value));
        }
        frame.joints3d_world[Index(l)] = Eigen::Vector3d(Number(value[0], path, at + "[0]"),
                                                         Number(value[1], path, at + "[1]"),
                                                         Number(value[2], path, at + "[2]"));
      }
    }
    if (f.contains("extra_joints")) {
      for (const auto& [name, value] : ObjectField(f, "extra_joints", path, where).items()) {
        frame.extra_joints[name] = PointFromJson(value, path, where + ".extra_joints." + name);
      }
    }
    d.frames.push_back(std::move(frame));
  }
  return d;
}

DetectionsFile ReadDetectionsFile(const fs::path& path) {
  return DetectionsFromJson(ReadTextFile(path), path);
}

}  // namespace vmocap
