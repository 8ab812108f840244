// Test fixture of the detector trajectory: a side-view walk detected exactly in every frame, with
// exact keyframes at its ends.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/trajectory/testing/walk_scene.h"

namespace vmocap::testing {

// The landmarks MediaPipe Pose gives (no head_top, chest, hand tips).
inline bool DetectorHas(Landmark l) {
  return l != Landmark::kHeadTop && l != Landmark::kChest && l != Landmark::kLHandTip &&
         l != Landmark::kRHandTip;
}

struct DetectorScene : WalkScene {
  std::vector<LandmarkObservation> observations;

  DetectorScene() {
    for (int f = 0; f < num_frames; ++f) {
      LandmarkObservation o;
      o.frame = f;
      const auto pixels = Pixels(truth[f]);
      for (int i = 0; i < kNumLandmarks; ++i)
        if (DetectorHas(LandmarkAt(i)))
          o.joints[i] = ObservedLandmark{pixels[i], 0.9, std::nullopt};
      observations.push_back(o);
    }
  }
  std::array<Eigen::Vector2d, kNumLandmarks> Pixels(const BodyPose& pose) const {
    return LandmarkPixels(model, camera, pose);
  }
  // The observations with each landmark seen where `truth` (changed since) puts it.
  std::vector<LandmarkObservation> Reobserved() const {
    std::vector<LandmarkObservation> out = observations;
    for (int f = 0; f < num_frames; ++f) {
      const auto pixels = Pixels(truth[f]);
      for (int i = 0; i < kNumLandmarks; ++i)
        if (out[f].joints[i]) out[f].joints[i]->pixel = pixels[i];
    }
    return out;
  }
  // Gives every observed landmark the detector's 3D of the truth (metres, from the pelvis).
  void GiveTheTruthsDepth() {
    for (int f = 0; f < num_frames; ++f) {
      BodyKinematics k;
      ForwardKinematics(model, truth[f], &k);
      const Landmarks3d truth3d = LandmarkPositions(model, k);
      for (int i = 0; i < kNumLandmarks; ++i)
        if (auto& j = observations[f].joints[i])
          j->world = truth3d[i] - truth3d[Index(Landmark::kPelvis)];
    }
  }
  // The detector trajectory of the whole scene from its observations.
  Trajectory Track(const DetectorTrajectoryOptions& options = {},
                   DetectorTrajectoryStats* stats = nullptr) const {
    return DetectorTrajectory(
        model, camera, keyframes, num_frames - 1, observations, {}, options, stats);
  }
  // Mean distance of the detector's landmarks (and the hand tips) of `t` from the truth, pixels.
  double MeanError(const Trajectory& t) const {
    double sum = 0;
    int n = 0;
    for (int f = 0; f < num_frames; ++f) {
      const auto a = Pixels(t.at(f)), b = Pixels(truth[f]);
      for (int i = 0; i < kNumLandmarks; ++i) {
        if (LandmarkAt(i) == Landmark::kHeadTop || LandmarkAt(i) == Landmark::kChest) continue;
        sum += (a[i] - b[i]).norm();
        ++n;
      }
    }
    return sum / n;
  }
};

// Expects `a` and `b` to be the same pose (root within 1e-9 m, rotations within rounding).
inline void ExpectPose(const BodyPose& a, const BodyPose& b) {
  EXPECT_LT((a.root_position - b.root_position).norm(), 1e-9);
  for (int p = 0; p < kNumParts; ++p)
    EXPECT_GT(std::abs(a.rotation[p].dot(b.rotation[p])), 1 - 1e-12);
}

}  // namespace vmocap::testing
