// Auto-pose (auto_pose.h): MediaPipe's landmarks completed to the contract's 20, and the left/right
// check against the neighbouring keyframes.
#include "vmocap/editor/auto_pose.h"

#include <algorithm>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/detector_trajectory.h"

namespace vmocap::editor {
namespace {

using L = Landmark;

// The estimates' proportions (head and hand anatomy; the trunk's, from MediaPipe's hips' midpoint
// at 0 to its shoulders' midpoint at 1, as measured in docs/experiments/detector.md#D1): MediaPipe
// gives no crown, fingertips, pelvis, chest or neck base of the contract's.
constexpr double kCrownBeyondEars = 0.6;
constexpr double kTipPerKnuckle = 1.0 / kKnuckleFractionOfHand;
constexpr double kPelvisAlongTrunk = 0.14, kChestAlongTrunk = 0.7, kNeckAlongTrunk = 0.8;

// The limb landmarks that CheckLeftRight swaps together: left, right.
constexpr std::array<std::pair<L, L>, 4> kArms = {{{L::kLShoulder, L::kRShoulder},
                                                   {L::kLElbow, L::kRElbow},
                                                   {L::kLWrist, L::kRWrist},
                                                   {L::kLHandTip, L::kRHandTip}}};
constexpr std::array<std::pair<L, L>, 4> kLegs = {
    {{L::kLHip, L::kRHip}, {L::kLKnee, L::kRKnee}, {L::kLAnkle, L::kRAnkle}, {L::kLToe, L::kRToe}}};

// `from` + t (`to` - `from`), with the lower score of the two.
DetectedPoint Along(const DetectedPoint& from, const DetectedPoint& to, double t) {
  return {from.pixel + t * (to.pixel - from.pixel), std::min(from.score, to.score)};
}

DetectedPoint Middle(const DetectedPoint& a, const DetectedPoint& b) { return Along(a, b, 0.5); }

// Sum of squared distances to `reference` of `pose`'s landmarks in `pairs`, swapped or not.
double Distance(const Landmarks2d& pose,
                const Landmarks2d& reference,
                const std::array<std::pair<L, L>, 4>& pairs,
                bool swapped) {
  double sum = 0;
  for (const auto& [l, r] : pairs) {
    for (const auto& [mine, theirs] :
         {std::pair{l, swapped ? r : l}, std::pair{r, swapped ? l : r}}) {
      const auto& p = pose[Index(mine)];
      const auto& q = reference[Index(theirs)];
      if (p && q) sum += (*p - *q).squaredNorm();
    }
  }
  return sum;
}

}  // namespace

std::optional<AutoPose> AutoPoseFromDetection(const FrameDetection& detection) {
  if (!detection.found()) return std::nullopt;
  const auto extra = [&](const char* name) -> std::optional<DetectedPoint> {
    const auto it = detection.extra_joints.find(name);
    if (it == detection.extra_joints.end()) return std::nullopt;
    return it->second;
  };
  const auto& j = detection.joints;
  const auto ear_l = extra("left_ear"), ear_r = extra("right_ear");
  const auto index_l = extra("left_index"), pinky_l = extra("left_pinky");
  const auto index_r = extra("right_index"), pinky_r = extra("right_pinky");
  const auto& neck = j[Index(L::kNeck)];
  const auto& pelvis = j[Index(L::kPelvis)];
  const auto& wrist_l = j[Index(L::kLWrist)];
  const auto& wrist_r = j[Index(L::kRWrist)];
  if (!ear_l || !ear_r || !index_l || !pinky_l || !index_r || !pinky_r || !neck || !pelvis ||
      !wrist_l || !wrist_r)
    return std::nullopt;
  std::array<std::optional<DetectedPoint>, kNumLandmarks> all = j;
  all[Index(L::kHeadTop)] = Along(*neck, Middle(*ear_l, *ear_r), 1 + kCrownBeyondEars);
  all[Index(L::kPelvis)] = Along(*pelvis, *neck, kPelvisAlongTrunk);
  all[Index(L::kChest)] = Along(*pelvis, *neck, kChestAlongTrunk);
  all[Index(L::kNeck)] = Along(*pelvis, *neck, kNeckAlongTrunk);
  all[Index(L::kLHandTip)] = Along(*wrist_l, Middle(*index_l, *pinky_l), kTipPerKnuckle);
  all[Index(L::kRHandTip)] = Along(*wrist_r, Middle(*index_r, *pinky_r), kTipPerKnuckle);
  AutoPose pose;
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (!all[l]) return std::nullopt;
    pose.joints[l] = all[l]->pixel;
    pose.score[l] = all[l]->score;
    pose.estimated[l] = !j[l];
  }
  return pose;
}

Landmarks2d NeighbourReference(const std::vector<Keyframe>& keyframes, int frame) {
  const Keyframe* before = nullptr;
  const Keyframe* after = nullptr;
  for (const Keyframe& k : keyframes) {
    if (k.frame < frame && (!before || k.frame > before->frame)) before = &k;
    if (k.frame > frame && (!after || k.frame < after->frame)) after = &k;
  }
  Landmarks2d out;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const auto* a = before ? &before->joints[l] : nullptr;
    const auto* b = after ? &after->joints[l] : nullptr;
    if (a && *a && b && *b) {
      const double t = static_cast<double>(frame - before->frame) / (after->frame - before->frame);
      out[l] = **a + t * (**b - **a);
    } else if (a && *a) {
      out[l] = *a;
    } else if (b && *b) {
      out[l] = *b;
    }
  }
  return out;
}

void CheckLeftRight(const Landmarks2d& reference, AutoPose* pose, double below) {
  const auto check = [&](const std::array<std::pair<L, L>, 4>& pairs, bool* swapped) {
    if (Distance(pose->joints, reference, pairs, true) >=
        below * Distance(pose->joints, reference, pairs, false))
      return;
    *swapped = true;
    for (const auto& [l, r] : pairs) {
      std::swap(pose->joints[Index(l)], pose->joints[Index(r)]);
      std::swap(pose->score[Index(l)], pose->score[Index(r)]);
      std::swap(pose->estimated[Index(l)], pose->estimated[Index(r)]);
    }
  };
  check(kArms, &pose->swapped_arms);
  check(kLegs, &pose->swapped_legs);
}

nlohmann::json AutoPoseAnswer(const std::string& body,
                              int width,
                              int height,
                              int num_frames,
                              const std::function<KeysFile(const std::string&)>& parse_keys) {
  using nlohmann::json;
  const std::string source = "request body";
  json request;
  try {
    request = json::parse(body);
  } catch (const json::exception&) {
    throw InputError(source, "", "not JSON");
  }
  if (!request.is_object() || !request.contains("keys") || !request.contains("frame") ||
      !request["frame"].is_number_integer()) {
    throw InputError(source, "", "expected {frame, image, world, keys}");
  }
  const int frame = request["frame"].get<int>();
  if (frame < 0 || frame >= num_frames) throw InputError(source, "frame", "beyond the video");
  FrameDetection detection;
  try {
    detection = FrameFromMediaPipe(frame,
                                   MediaPipePoseFromJson(request.at("image")),
                                   MediaPipePoseFromJson(request.at("world")),
                                   width,
                                   height);
  } catch (const std::exception& e) {
    throw InputError(source, "image, world", e.what());
  }
  const KeysFile keys = parse_keys(request["keys"].dump());
  std::optional<AutoPose> pose = AutoPoseFromDetection(detection);
  if (!pose) return {{"found", false}};
  CheckLeftRight(NeighbourReference(keys.keyframes, frame), &*pose);
  json joints = json::object(), scores = json::object(), estimated = json::array();
  for (int l = 0; l < kNumLandmarks; ++l) {
    const std::string& name = LandmarkName(LandmarkAt(l));
    joints[name] = {pose->joints[l]->x(), pose->joints[l]->y()};
    scores[name] = pose->score[l];
    if (pose->estimated[l]) estimated.push_back(name);
  }
  return {{"found", true},
          {"joints", joints},
          {"scores", scores},
          {"estimated", estimated},
          {"swapped", {{"arms", pose->swapped_arms}, {"legs", pose->swapped_legs}}}};
}

}  // namespace vmocap::editor
