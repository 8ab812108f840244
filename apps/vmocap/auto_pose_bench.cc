// `vmocap bench auto-pose` (auto_pose_bench.h).
#include "auto_pose_bench.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "vmocap/core/error.h"
#include "vmocap/detect/detections.h"
#include "vmocap/editor/auto_pose.h"
#include "vmocap/eval/evaluation.h"

namespace vmocap::cli {
namespace {
namespace fs = std::filesystem;

// Figures over a set of frames.
struct Tally {
  std::array<double, kNumLandmarks> sum{};  // error / body height
  std::array<int, kNumLandmarks> count{};
  std::array<int, kNumLandmarks + 1> moved{};  // frames by how many landmarks are off
  int frames = 0, no_person = 0, swaps = 0, swaps_right = 0;

  void Add(const Tally& o) {
    for (int l = 0; l < kNumLandmarks; ++l) sum[l] += o.sum[l], count[l] += o.count[l];
    for (int m = 0; m <= kNumLandmarks; ++m) moved[m] += o.moved[m];
    frames += o.frames, no_person += o.no_person, swaps += o.swaps, swaps_right += o.swaps_right;
  }
};

double ErrorPx(const Landmarks2d& pose, const MotionFrame& truth, int l) {
  return (*pose[l] - truth.joints[l]).norm();
}

double MeanPx(const Landmarks2d& pose, const MotionFrame& truth) {
  double sum = 0;
  int n = 0;
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (truth.has_joint[l]) sum += ErrorPx(pose, truth, l), ++n;
  }
  return n ? sum / n : 0;
}

// Adds frame `detection`'s pre-fill, checked against `neighbours`, to `tally`.
void Measure(const FrameDetection& detection,
             const MotionFrame& truth,
             const std::vector<Keyframe>& neighbours,
             double height_px,
             const AutoPoseBenchOptions& options,
             Tally* tally) {
  ++tally->frames;
  std::optional<editor::AutoPose> pose = editor::AutoPoseFromDetection(detection);
  if (!pose) {
    ++tally->no_person;
    ++tally->moved[kNumLandmarks];
    return;
  }
  const Landmarks2d unchecked = pose->joints;
  editor::CheckLeftRight(
      editor::NeighbourReference(neighbours, detection.frame), &*pose, options.swap_below);
  if (pose->swapped_arms || pose->swapped_legs) {
    ++tally->swaps;
    if (MeanPx(pose->joints, truth) < MeanPx(unchecked, truth)) ++tally->swaps_right;
  }
  int moved = 0;
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (!truth.has_joint[l]) continue;
    const double e = ErrorPx(pose->joints, truth, l);
    tally->sum[l] += e / height_px;
    ++tally->count[l];
    if (e > options.move_fraction * height_px) ++moved;
  }
  ++tally->moved[moved];
}

void Print(const std::string& name, const Tally& t) {
  double sum = 0;
  int n = 0;
  for (int l = 0; l < kNumLandmarks; ++l) sum += t.sum[l], n += t.count[l];
  int within3 = 0;
  for (int m = 0; m <= 3; ++m) within3 += t.moved[m];
  std::vector<int> moves;
  for (int m = 0; m <= kNumLandmarks; ++m) moves.insert(moves.end(), t.moved[m], m);
  std::printf(
      "%-26s frames %4d  no person %3d  mean %.2f%% of body height  moved: median %d, "
      "max %d, <=3 in %.0f%%  L/R swaps %d (%d right)\n",
      name.c_str(),
      t.frames,
      t.no_person,
      n ? 100 * sum / n : 0.0,
      moves.empty() ? 0 : moves[moves.size() / 2],
      moves.empty() ? 0 : moves.back(),
      t.frames ? 100.0 * within3 / t.frames : 0.0,
      t.swaps,
      t.swaps_right);
  std::printf("  moved histogram (0..20):");
  for (int m = 0; m <= kNumLandmarks; ++m) std::printf(" %d", t.moved[m]);
  std::printf("\n  per landmark, %% of body height:");
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (t.count[l])
      std::printf(" %s %.1f", LandmarkName(LandmarkAt(l)).c_str(), 100 * t.sum[l] / t.count[l]);
  }
  std::printf("\n");
}

}  // namespace

void RunAutoPoseBench(const std::vector<fs::path>& clips,
                      const std::vector<fs::path>& detections,
                      const AutoPoseBenchOptions& options) {
  if (clips.size() != detections.size() || clips.empty()) {
    throw InputError("command line", "--clip, --detections", "expected as many of each, >= 1");
  }
  Tally keyed_all, every_all;
  for (size_t c = 0; c < clips.size(); ++c) {
    const KeysFile keys = ReadKeysFile(clips[c] / "keys.json");
    const MotionFile truth = ReadMotionFile(clips[c] / "truth.json");
    const DetectionsFile det = ReadDetectionsFile(detections[c]);
    const std::array<bool, kNumLandmarks> none{};
    // The body height as `vmocap eval` takes it: the median vertical extent of the truth.
    const double height_px = Evaluate(truth, truth, none, "truth").body_height_px;
    std::map<int, const MotionFrame*> truth_at;
    std::map<int, Keyframe> neighbour_at;
    for (const Keyframe& k : keys.keyframes) neighbour_at[k.frame] = k;
    for (const MotionFrame& f : truth.frames) {
      truth_at[f.frame] = &f;
      if (options.key_every > 0 && f.frame % options.key_every == 0 &&
          !neighbour_at.count(f.frame)) {
        Keyframe& k = neighbour_at[f.frame];
        k.frame = f.frame;
        for (int l = 0; l < kNumLandmarks; ++l) {
          if (f.has_joint[l]) k.joints[l] = f.joints[l];
        }
      }
    }
    std::vector<Keyframe> neighbours;
    for (const auto& [frame, k] : neighbour_at) neighbours.push_back(k);
    Tally keyed, every;
    for (const FrameDetection& d : det.frames) {
      const auto t = truth_at.find(d.frame);
      if (t == truth_at.end()) continue;
      // Every frame: checked against keys.json's keyframes (the frame's own skipped).
      Measure(d, *t->second, neighbours, height_px, options, &every);
      const bool is_key = std::any_of(keys.keyframes.begin(),
                                      keys.keyframes.end(),
                                      [&](const Keyframe& k) { return k.frame == d.frame; });
      if (is_key) Measure(d, *t->second, neighbours, height_px, options, &keyed);
    }
    const std::string name = clips[c].filename().string();
    std::printf("%s: body height %.0f px\n", name.c_str(), height_px);
    Print(name + " keyed frames", keyed);
    Print(name + " every frame", every);
    keyed_all.Add(keyed);
    every_all.Add(every);
  }
  Print("all clips keyed frames", keyed_all);
  Print("all clips every frame", every_all);
}

}  // namespace vmocap::cli
