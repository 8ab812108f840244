// Tests of the detector initial trajectory: following the detector between keyframes, keyframes
// exact, left/right swaps undone, outliers and missing frames survived.
#include "vmocap/trajectory/detector_trajectory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vmocap/trajectory/interpolation.h"
#include "vmocap/trajectory/testing/detector_scene.h"
#include "vmocap/trajectory/testing/walk_scene.h"

namespace vmocap {
namespace {

using testing::DetectorScene;
using testing::ExpectPose;

TEST(DetectorTrajectory, FollowsExactDetectionsWhereInterpolationMisses) {
  const DetectorScene scene;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track({}, &stats);
  ASSERT_EQ(t.first_frame, 0);
  ASSERT_EQ(t.poses.size(), 31u);
  const double linear = scene.MeanError(InterpolateKeyframes(scene.keyframes, 30));
  EXPECT_GT(linear, 5);  // the walk's 1.5 cycles are not interpolated
  EXPECT_LT(scene.MeanError(t), 0.5);
  EXPECT_EQ(stats.frames, 29);
  EXPECT_EQ(stats.frames_held, 0);
  EXPECT_EQ(stats.arm_swaps + stats.leg_swaps, 0);
  EXPECT_LT(stats.mean_rms_px, 0.5);
  ExpectPose(t.at(0), scene.keyframes[0].pose);
  ExpectPose(t.at(30), scene.keyframes[1].pose);
}

TEST(DetectorTrajectory, PosesTheFramesTheDetectorSkippedBetweenTheFittedOnes) {
  DetectorScene scene;
  // The detector on every other frame (DetectOptions::every 2) and frame 29 (the last before the
  // keyframe), as vmocap track --detect-every 2 asks for.
  std::vector<LandmarkObservation> every_other;
  for (const LandmarkObservation& o : scene.observations)
    if (o.frame % 2 == 0 || o.frame == 29) every_other.push_back(o);
  scene.observations = every_other;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track({}, &stats);
  EXPECT_EQ(stats.frames, 29);
  EXPECT_EQ(stats.frames_undetected, 14);  // 1, 3, ..., 27
  EXPECT_EQ(stats.frames_held, 0);
  double interpolated = 0, held = 0;
  for (int f = 1; f < 29; f += 2) {
    ExpectPose(t.at(f), InterpolatePoses(t.at(f - 1), t.at(f + 1), 0.5));
    EXPECT_DOUBLE_EQ(stats.confidence[f],
                     std::min(stats.confidence[f - 1], stats.confidence[f + 1]));
    EXPECT_TRUE(stats.targets[f].empty());
    const auto truth = scene.Pixels(scene.truth[f]);
    const auto at = scene.Pixels(t.at(f)), before = scene.Pixels(t.at(f - 1));
    for (int i = 0; i < kNumLandmarks; ++i) {
      interpolated += (at[i] - truth[i]).norm() / kNumLandmarks / 14;
      held += (before[i] - truth[i]).norm() / kNumLandmarks / 14;
    }
  }
  // The walk (1.5 strides in 31 frames, fast) moves about 5.6 px a frame; the pose between two
  // fits misses by about half that (3.0 px), holding the previous one by all of it.
  EXPECT_GT(held, 5);
  EXPECT_LT(interpolated, 0.6 * held);
  EXPECT_GT(stats.confidence[1], 0.5);

  // A gap longer than 3 frames (frames 9-13 not detected), and one holding a frame of too few
  // landmarks (19 not detected, 20 empty): posed between their fitted ends, but not measured.
  DetectorScene gappy;
  std::vector<LandmarkObservation> kept;
  for (LandmarkObservation o : gappy.observations) {
    if ((o.frame >= 9 && o.frame <= 13) || o.frame == 19) continue;
    if (o.frame == 20) o.joints = {};
    kept.push_back(o);
  }
  gappy.observations = kept;
  const Trajectory g = gappy.Track({}, &stats);
  EXPECT_EQ(stats.frames_undetected, 6);
  EXPECT_EQ(stats.frames_held, 1);
  for (int f : {9, 11, 13, 19, 20}) EXPECT_EQ(stats.confidence[f], 0) << f;
  ExpectPose(g.at(11), InterpolatePoses(g.at(8), g.at(14), 0.5));
  ExpectPose(g.at(19), InterpolatePoses(g.at(18), g.at(21), 1.0 / 3));
  EXPECT_GT(stats.confidence[8], 0.5);
}

TEST(DetectorTrajectory, UndoesSwapsAndSurvivesOutliersAndGaps) {
  DetectorScene scene;
  const auto swap = [&](int frame, const std::array<Landmark, 4>& left) {
    auto& joints = scene.observations[frame].joints;
    for (Landmark l : left) std::swap(joints[Index(l)], joints[Index(MirrorLandmark(l))]);
  };
  // Swapped where the limbs are apart (the walk's legs and arms swing widest at frames 5, 15, 25);
  // where they cross, either side fits and the detector's is kept.
  for (int f : {4, 5, 6})
    swap(f, {Landmark::kLHip, Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe});
  swap(25, {Landmark::kLShoulder, Landmark::kLElbow, Landmark::kLWrist, Landmark::kLHandTip});
  // An outlier: the wrist put 60 px off; a frame without a person; a frame of zero scores; a
  // frame of low scores (still used: a hidden limb's landmarks score low but lie near it).
  scene.observations[15].joints[Index(Landmark::kRWrist)]->pixel += Eigen::Vector2d(60, 0);
  scene.observations[20].joints = {};
  for (auto& j : scene.observations[21].joints)
    if (j) j->score = 0;
  for (auto& j : scene.observations[22].joints)
    if (j) j->score = 0.05;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track({}, &stats);
  EXPECT_EQ(stats.leg_swaps, 3);
  EXPECT_EQ(stats.arm_swaps, 1);
  EXPECT_EQ(stats.frames_held, 2);  // frames 20 and 21
  EXPECT_EQ(stats.frames_undetected, 0);
  // Posed between the fitted frames either side, not held at frame 19's pose.
  ExpectPose(t.at(20), InterpolatePoses(t.at(19), t.at(22), 1.0 / 3));
  ExpectPose(t.at(21), InterpolatePoses(t.at(19), t.at(22), 2.0 / 3));
  ASSERT_EQ(stats.confidence.size(), 31u);
  EXPECT_EQ(stats.confidence[0], 1);
  EXPECT_EQ(stats.confidence[30], 1);
  EXPECT_EQ(stats.confidence[20], 0);
  EXPECT_EQ(stats.confidence[21], 0);
  EXPECT_NEAR(stats.confidence[10], 0.9, 0.02);  // the scores, where the model fits them
  EXPECT_NEAR(stats.confidence[22], 0.05, 0.01);
  // The landmarks each fit used, for the refinement: none at the keyframes and held frames, the
  // relabelled sides (frame 5: the swapped left hip is taken as the right one), no outlier.
  ASSERT_EQ(stats.targets.size(), 31u);
  for (int f : {0, 20, 21, 30}) EXPECT_TRUE(stats.targets[f].empty()) << "frame " << f;
  EXPECT_GE(stats.targets[10].size(), 12u);  // most of the landmarks
  const auto used = [&](int frame, Part part) {
    int n = 0;
    for (const PixelTarget& t : stats.targets[frame]) n += t.part == part;
    return n;
  };
  EXPECT_EQ(used(15, Part::kRForearm), used(14, Part::kRForearm) - 1) << "the outlier wrist";
  for (const PixelTarget& target : stats.targets[5]) {
    if (target.part != Part::kRThigh) continue;
    BodyKinematics k;
    ForwardKinematics(scene.model, scene.truth[5], &k);
    EXPECT_LT(
        (scene.camera.Project(k.ToCamera(target.part, target.point_in_part)) - target.pixel).norm(),
        1.0);
  }
  // The wrist at frame 15 is where the truth is, not where the outlier was.
  const auto at15 = scene.Pixels(t.at(15)), truth15 = scene.Pixels(scene.truth[15]);
  EXPECT_LT((at15[Index(Landmark::kRWrist)] - truth15[Index(Landmark::kRWrist)]).norm(), 1.0);
  // Two held frames cost some accuracy there, nowhere near the interpolation's.
  EXPECT_LT(scene.MeanError(t), 1.5);
  ExpectPose(t.at(30), scene.keyframes[1].pose);
}

// A detector that swaps the legs over a few frames often passes through a frame half-way between
// the two labellings on either side (walk131_3q's frames 39 and 43,
// docs/experiments/detector.md#D9): from frame to frame, entering and leaving the swap then costs
// as much as keeping its labels, so the relabelling also weighs each frame against the one two
// frames back on its path.
TEST(DetectorTrajectory, UndoesASwapEnteredAndLeftThroughHalfwayFrames) {
  DetectorScene scene;
  // The walk's widest stride held (legs apart in every frame), the body drifting to the right.
  for (int f = 0; f < scene.num_frames; ++f) {
    scene.truth[f] = testing::WalkPose(5, scene.num_frames);
    scene.truth[f].root_position.x() += 0.01 * f;
  }
  for (FittedKeyframe& kf : scene.keyframes)
    kf = testing::ExactKeyframe(scene.model, scene.camera, kf.frame, scene.truth[kf.frame]);
  scene.observations = scene.Reobserved();
  const std::array<Landmark, 4> legs = {
      Landmark::kLHip, Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe};
  for (int f : {14, 15, 16}) {
    auto& joints = scene.observations[f].joints;
    for (Landmark l : legs) std::swap(joints[Index(l)], joints[Index(MirrorLandmark(l))]);
  }
  scene.observations[12].joints = {};  // no person: the frame before the half-way one
  for (int f : {13, 17}) {             // each leg landmark midway between its left and right
    auto& joints = scene.observations[f].joints;
    for (Landmark l : legs) {
      const Eigen::Vector2d middle =
          0.5 * (joints[Index(l)]->pixel + joints[Index(MirrorLandmark(l))]->pixel);
      joints[Index(l)]->pixel = joints[Index(MirrorLandmark(l))]->pixel = middle;
    }
  }
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track({}, &stats);
  EXPECT_EQ(stats.leg_swaps, 3);
  EXPECT_EQ(stats.arm_swaps, 0);
  for (int f : {14, 15, 16}) {
    const auto fitted = scene.Pixels(t.at(f)), truth = scene.Pixels(scene.truth[f]);
    for (Landmark l : {Landmark::kLKnee, Landmark::kRKnee, Landmark::kLAnkle, Landmark::kRAnkle})
      EXPECT_LT((fitted[Index(l)] - truth[Index(l)]).norm(), 1.0)
          << "frame " << f << " " << LandmarkName(l);
  }
}

TEST(DetectorTrajectory, SaysWhichKeyframesLimbsTheDetectorSeesTheOtherWayRound) {
  DetectorScene scene;
  // Keyframes where the walk's limbs are apart, the second one's arms keyed on the other side.
  scene.keyframes = {testing::ExactKeyframe(scene.model, scene.camera, 5, scene.truth[5]),
                     testing::ExactKeyframe(scene.model, scene.camera, 25, scene.truth[25])};
  for (Landmark l : {Landmark::kLElbow, Landmark::kLWrist})
    std::swap(scene.keyframes[1].pixel[Index(l)],
              scene.keyframes[1].pixel[Index(MirrorLandmark(l))]);
  DetectorTrajectoryStats stats;
  DetectorTrajectory(
      scene.model, scene.camera, scene.keyframes, 30, scene.observations, {}, {}, &stats);
  // KeyframeSideDoubts (side_doubts_test.cc) of the detections as the trajectory takes them.
  ASSERT_EQ(stats.side_doubts.size(), 1u);
  EXPECT_EQ(stats.side_doubts[0].frame, 25);
  EXPECT_FALSE(stats.side_doubts[0].legs);
}

TEST(DetectorTrajectory, KeyframesStayExactWhereTheDetectorDisagrees) {
  DetectorScene scene;
  // The detector sees the whole person 6 px to the right of the keyframes' fit, kept there.
  for (auto& o : scene.observations)
    for (auto& j : o.joints)
      if (j) j->pixel.x() += 6;
  DetectorTrajectoryOptions options;
  options.shift_to_keyframes = false;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track(options, &stats);
  ExpectPose(t.at(0), scene.keyframes[0].pose);
  ExpectPose(t.at(30), scene.keyframes[1].pose);
  EXPECT_EQ(stats.shift_px, Eigen::Vector2d::Zero());
  // Between them the model follows the detector.
  for (int f : {1, 15, 29}) {
    const double dx = scene.Pixels(t.at(f))[Index(Landmark::kPelvis)].x() -
                      scene.Pixels(scene.truth[f])[Index(Landmark::kPelvis)].x();
    EXPECT_NEAR(dx, 6, 1) << "frame " << f;
  }
}

TEST(DetectorTrajectory, TakesTheKeyframesConventionOfWhereALandmarkIs) {
  DetectorScene scene;
  // The detector puts every landmark 6 px above the keyframes' (the model's) place (7 px at the
  // last keyframe), and one frame's right wrist a further 20 px off (its own error, kept); at the
  // last keyframe its left ankle is 40 px off (a wrong detection there: left out of the shift, as
  // the low-scored hip, the unused neck and the unmeasured knee at the first).
  for (auto& o : scene.observations)
    for (auto& j : o.joints)
      if (j) j->pixel.y() -= o.frame == 30 ? 7 : 6;
  // The head's middle at frame 15, as high above the model's as the landmarks.
  BodyKinematics k15;
  ForwardKinematics(scene.model, scene.truth[15], &k15);
  const DetectorTrajectoryOptions defaults;
  const Eigen::Vector2d head15 = scene.camera.Project(
      k15.ToCamera(Part::kHead, defaults.head_fraction * scene.model.end_in_part(Part::kHead)));
  scene.observations[15].head = ObservedLandmark{head15 - Eigen::Vector2d(0, 6), 0.9, {}};
  scene.observations[0].joints[Index(Landmark::kNeck)]->pixel.x() += 5;
  scene.observations[15].joints[Index(Landmark::kRWrist)]->pixel.x() += 20;
  scene.observations[30].joints[Index(Landmark::kLAnkle)]->pixel.x() += 40;
  scene.observations[0].joints[Index(Landmark::kLHip)]->score = 0.3;
  scene.observations[0].joints[Index(Landmark::kLHip)]->pixel.y() += 5;
  // A landmark the keyframe does not measure (the model's guess there) does not count either.
  scene.keyframes[0].measured[Index(Landmark::kRKnee)] = false;
  scene.observations[0].joints[Index(Landmark::kRKnee)]->pixel.x() += 5;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track({}, &stats);
  // The mean over both keyframes' qualifying landmarks: 12 at the first (14 used by the fit, the
  // hip and the knee left out), 13 at the last (the ankle left out).
  EXPECT_TRUE(stats.shifted);
  EXPECT_NEAR(stats.shift_px.x(), 0, 1e-9);
  EXPECT_NEAR(stats.shift_px.y(), (12 * 6 + 13 * 7) / 25.0, 1e-9);
  EXPECT_LT(scene.MeanError(t), 1.0);
  // The head's middle is shifted with the landmarks; the refinement's targets are the shifted ones.
  const auto head_target = std::find_if(stats.targets[15].begin(),
                                        stats.targets[15].end(),
                                        [](const PixelTarget& p) { return p.part == Part::kHead; });
  ASSERT_NE(head_target, stats.targets[15].end());
  EXPECT_NEAR(
      (head_target->pixel - (head15 - Eigen::Vector2d(0, 6 - stats.shift_px.y()))).norm(), 0, 1e-9);
  const double wrist_dx = scene.Pixels(t.at(15))[Index(Landmark::kRWrist)].x() -
                          scene.Pixels(scene.truth[15])[Index(Landmark::kRWrist)].x();
  EXPECT_GT(wrist_dx, 5);  // the frame's own detection error is followed, not averaged away
  ExpectPose(t.at(0), scene.keyframes[0].pose);
  ExpectPose(t.at(30), scene.keyframes[1].pose);

  // Without the shift the model sits 6 px above the keyframes' convention between them (the
  // ankles' and wrists' places along their segments left where they are: they would take some of
  // the offset).
  DetectorTrajectoryOptions off;
  off.shift_to_keyframes = false;
  off.along_from_keyframes = false;
  DetectorTrajectoryStats kept_stats;
  const Trajectory kept = scene.Track(off, &kept_stats);
  EXPECT_FALSE(kept_stats.shifted);
  const double dy = scene.Pixels(kept.at(15))[Index(Landmark::kPelvis)].y() -
                    scene.Pixels(scene.truth[15])[Index(Landmark::kPelvis)].y();
  EXPECT_NEAR(dy, -6, 1);
  EXPECT_GT(scene.MeanError(kept), scene.MeanError(t) + 3);
}

TEST(DetectorTrajectory, TakesTheKeyframesPlaceOfTheWristsAndAnkles) {
  // The detector's ankles 15% of the shin up from the model's (the keyframes'), its wrists 15% of
  // the forearm beyond them, in every frame (the scene's detector gives no knuckles: the wrists
  // stay on the forearm's line).
  DetectorScene scene;
  const auto moved = [&](const DetectorScene& s, int f, Landmark start, Landmark end, double t) {
    const auto pixels = s.Pixels(s.truth[f]);
    const Eigen::Vector2d a = pixels[Index(start)], b = pixels[Index(end)];
    return Eigen::Vector2d(b + t * (b - a));
  };
  const std::pair<Landmark, Landmark> ankles[] = {{Landmark::kLKnee, Landmark::kLAnkle},
                                                  {Landmark::kRKnee, Landmark::kRAnkle}};
  const std::pair<Landmark, Landmark> wrists[] = {{Landmark::kLElbow, Landmark::kLWrist},
                                                  {Landmark::kRElbow, Landmark::kRWrist}};
  for (int f = 0; f < scene.num_frames; ++f) {
    for (const auto& [a, b] : ankles)
      scene.observations[f].joints[Index(b)]->pixel = moved(scene, f, a, b, -0.15);
    for (const auto& [a, b] : wrists)
      scene.observations[f].joints[Index(b)]->pixel = moved(scene, f, a, b, 0.15);
  }
  // Frame 15's fitted ankle and wrist, pixels from the truth's.
  const auto off_by = [&](const Trajectory& t, Landmark l) {
    return (scene.Pixels(t.at(15))[Index(l)] - scene.Pixels(scene.truth[15])[Index(l)]).norm();
  };
  // The shift to the keyframes (the mean offset of all landmarks, these too) left out, to see the
  // places alone.
  DetectorTrajectoryOptions options;
  options.shift_to_keyframes = false;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track(options, &stats);
  for (Landmark l : {Landmark::kLAnkle, Landmark::kRAnkle})
    EXPECT_NEAR(stats.along[Index(l)], -0.15, 0.02) << LandmarkName(l);
  for (Landmark l : {Landmark::kLWrist, Landmark::kRWrist})
    EXPECT_NEAR(stats.along[Index(l)], 0.15, 0.02) << LandmarkName(l);
  EXPECT_EQ(stats.along[Index(Landmark::kLKnee)], 0);  // only the wrists and ankles are placed
  DetectorTrajectoryOptions fixed = options;
  fixed.along_from_keyframes = false;
  DetectorTrajectoryStats fixed_stats;
  const Trajectory at_joints = scene.Track(fixed, &fixed_stats);
  EXPECT_EQ(fixed_stats.along[Index(Landmark::kLAnkle)], 0);
  // Placed at the joints, the displaced detections bend the limbs off the truth (the scene's
  // other landmarks hold them near it); placed where the keyframes show them, they fit.
  for (Landmark l : {Landmark::kLAnkle, Landmark::kRAnkle, Landmark::kLWrist, Landmark::kRWrist}) {
    EXPECT_LT(off_by(t, l), 0.05) << LandmarkName(l);
    EXPECT_GT(off_by(at_joints, l), 0.2) << LandmarkName(l);
  }
  std::cout << "mean error " << scene.MeanError(t) << " px, at the joints "
            << scene.MeanError(at_joints) << " px\n";
  EXPECT_LT(scene.MeanError(t), 0.1);
  EXPECT_GT(scene.MeanError(at_joints), 0.2);
  ExpectPose(t.at(0), scene.keyframes[0].pose);
  ExpectPose(t.at(30), scene.keyframes[1].pose);

  // With the shift (the default), which takes part of these offsets as the landmarks' mean, the
  // places still come out on their sides and the fit closer than at the joints.
  DetectorTrajectoryStats shifted_stats;
  const Trajectory shifted = scene.Track({}, &shifted_stats);
  DetectorTrajectoryOptions shifted_fixed;
  shifted_fixed.along_from_keyframes = false;
  const Trajectory shifted_at_joints = scene.Track(shifted_fixed);
  std::cout << "shifted: ankle " << shifted_stats.along[Index(Landmark::kLAnkle)] << ", wrist "
            << shifted_stats.along[Index(Landmark::kLWrist)] << "; mean error "
            << scene.MeanError(shifted) << " px, at the joints "
            << scene.MeanError(shifted_at_joints) << " px\n";
  EXPECT_LT(shifted_stats.along[Index(Landmark::kLAnkle)], -0.05);
  EXPECT_GT(shifted_stats.along[Index(Landmark::kLWrist)], 0.05);
  EXPECT_LT(scene.MeanError(shifted), scene.MeanError(shifted_at_joints));

  // With one keyframe keying a knee and an ankle, the ankles' place is not estimated (two
  // samples at least).
  for (FittedKeyframe& kf : scene.keyframes)
    for (Landmark l : {Landmark::kLKnee, Landmark::kRKnee}) kf.measured[Index(l)] = false;
  scene.keyframes[0].measured[Index(Landmark::kLKnee)] = true;
  DetectorTrajectoryStats few;
  scene.Track(options, &few);
  EXPECT_EQ(few.along[Index(Landmark::kLAnkle)], 0);
  EXPECT_NEAR(few.along[Index(Landmark::kLWrist)], 0.15, 0.02);
}

TEST(DetectorTrajectory, ExcludedPartsKeepTheInterpolatedPose) {
  const DetectorScene scene;
  const Trajectory t = DetectorTrajectory(scene.model,
                                          scene.camera,
                                          scene.keyframes,
                                          scene.num_frames - 1,
                                          scene.observations,
                                          {Part::kRForearm});
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, 30);
  for (int f = 0; f <= 30; ++f) {
    EXPECT_GT(std::abs(t.at(f).rotation[Index(Part::kRForearm)].dot(
                  linear.at(f).rotation[Index(Part::kRForearm)])),
              1 - 1e-12);
  }
}

TEST(DetectorTrajectory, TurnsTheHeadToTheHeadsMiddleWhenGiven) {
  DetectorScene scene;
  // The head nods; the detector's landmarks say nothing of it but its middle.
  for (int f = 0; f < scene.num_frames; ++f) {
    scene.truth[f].rotation[Index(Part::kHead)] =
        Eigen::AngleAxisd(0.5 * std::sin(0.3 * f), Eigen::Vector3d::UnitX());
  }
  scene.KeyTheEnds();
  const auto head_top_error = [&](const std::vector<LandmarkObservation>& observations) {
    const Trajectory t =
        DetectorTrajectory(scene.model, scene.camera, scene.keyframes, 30, observations, {});
    double sum = 0;
    for (int f = 0; f <= 30; ++f) {
      sum += (scene.Pixels(t.at(f))[Index(Landmark::kHeadTop)] -
              scene.Pixels(scene.truth[f])[Index(Landmark::kHeadTop)])
                 .norm();
    }
    return sum / 31;
  };
  // Re-observe the body (its head changed) and add the head's middle.
  std::vector<LandmarkObservation> observations = scene.Reobserved();
  for (int f = 0; f < scene.num_frames; ++f) {
    BodyKinematics k;
    ForwardKinematics(scene.model, scene.truth[f], &k);
    observations[f].head = ObservedLandmark{
        scene.camera.Project(k.ToCamera(Part::kHead, 0.5 * scene.model.end_in_part(Part::kHead))),
        0.9,
        std::nullopt};
  }
  std::vector<LandmarkObservation> without_head = observations;
  for (auto& o : without_head) o.head.reset();
  const double with = head_top_error(observations), without = head_top_error(without_head);
  EXPECT_LT(with, 1.0);
  EXPECT_GT(without, 3 * with + 1);
}

TEST(DetectorTrajectory, HoldsTheSpineToTheKeyframesInterpolation) {
  const DetectorScene scene;
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, 30);
  for (MotionMode mode : {MotionMode::kPlanar, MotionMode::k3d}) {
    DetectorTrajectoryOptions options;
    options.mode = mode;
    const Trajectory t = DetectorTrajectory(
        scene.model, scene.camera, scene.keyframes, 30, scene.observations, {}, options);
    for (int f = 0; f <= 30; ++f) {
      for (Part part : {Part::kChest, Part::kNeck}) {
        EXPECT_GT(std::abs(t.at(f).rotation[Index(part)].dot(linear.at(f).rotation[Index(part)])),
                  1 - 1e-12)
            << "frame " << f;
      }
    }
    // The walk's trunk does not bend: the rest of the body still follows the detections.
    EXPECT_LT(scene.MeanError(t), mode == MotionMode::kPlanar ? 0.5 : 1.0);
  }
}

TEST(DetectorTrajectory, TurnsTheHandToTheKnuckles) {
  DetectorScene scene;
  // Hands as large as the renders' (25-35 px long): a smaller one turns too little to see.
  scene.camera = PinholeCamera::Default(1280, 960);
  // The wrists flex; of the hands the detector gives the knuckles only.
  for (int f = 0; f < scene.num_frames; ++f) {
    for (Part hand : {Part::kLHand, Part::kRHand}) {
      scene.truth[f].rotation[Index(hand)] =
          Eigen::AngleAxisd(0.8 * std::sin(0.25 * f), Eigen::Vector3d::UnitX());
    }
  }
  scene.KeyTheEnds();
  const DetectorTrajectoryOptions options;
  std::vector<LandmarkObservation> observations = scene.Reobserved();
  for (int f = 0; f < scene.num_frames; ++f) {
    BodyKinematics k;
    ForwardKinematics(scene.model, scene.truth[f], &k);
    for (Part hand : {Part::kLHand, Part::kRHand}) {
      const Landmark tip = *LandmarkAtPartEnd(hand);
      observations[f].joints[Index(tip)] =
          ObservedLandmark{scene.camera.Project(k.ToCamera(
                               hand, options.hand_fraction * scene.model.end_in_part(hand))),
                           0.9,
                           std::nullopt};
    }
  }
  std::vector<LandmarkObservation> without_knuckles = observations;
  for (auto& o : without_knuckles)
    o.joints[Index(Landmark::kLHandTip)] = o.joints[Index(Landmark::kRHandTip)] = std::nullopt;
  const auto tip_error = [&](const std::vector<LandmarkObservation>& given) {
    const Trajectory t =
        DetectorTrajectory(scene.model, scene.camera, scene.keyframes, 30, given, {}, options);
    double sum = 0;
    for (int f = 0; f <= 30; ++f) {
      const auto a = scene.Pixels(t.at(f)), b = scene.Pixels(scene.truth[f]);
      for (Landmark tip : {Landmark::kLHandTip, Landmark::kRHandTip})
        sum += (a[Index(tip)] - b[Index(tip)]).norm();
    }
    return sum / 62;
  };
  const double with = tip_error(observations), without = tip_error(without_knuckles);
  EXPECT_LT(with, 0.5);
  EXPECT_GT(without, 3 * with + 1);
}

TEST(DetectorTrajectory, ConfidenceDropsWhereTheModelCannotFollowTheDetector) {
  DetectorScene scene;
  // Frame 12's landmarks scattered as no body can stand: each 12 px off in its own direction.
  int i = 0;
  for (auto& j : scene.observations[12].joints) {
    if (!j) continue;
    j->pixel += 12 * Eigen::Vector2d(std::cos(2.4 * i), std::sin(2.4 * i));
    ++i;
  }
  DetectorTrajectoryStats stats;
  scene.Track({}, &stats);
  EXPECT_LT(stats.confidence[12], 0.5);
  EXPECT_GT(stats.confidence[8], 0.85);
  EXPECT_GT(stats.confidence[16], 0.85);
}

TEST(DetectorTrajectory, TheSecondStartIsKeptOnlyWhereItFitsBetter) {
  DetectorScene scene;
  const auto run = [&](const std::vector<LandmarkObservation>& observations,
                       double gain,
                       DetectorTrajectoryStats* stats) {
    DetectorTrajectoryOptions options;
    options.mode = MotionMode::k3d;
    options.restart_gain = gain;
    return DetectorTrajectory(
        scene.model, scene.camera, scene.keyframes, 30, observations, {}, options, stats);
  };
  DetectorTrajectoryStats single, both;
  const Trajectory a = run(scene.observations, 0, &single);
  const Trajectory b = run(scene.observations, 0.5, &both);
  for (int f = 0; f <= 30; ++f) ExpectPose(a.at(f), b.at(f));
  std::vector<LandmarkObservation> noisy = scene.observations;
  for (int f = 1; f <= 8; ++f) noisy[f].joints = {};  // a gap: the pose held from frame 0
  int i = 0;
  for (auto& o : noisy) {
    for (auto& j : o.joints) {
      if (!j) continue;
      j->pixel += 6 * Eigen::Vector2d(std::cos(2.4 * i), std::sin(1.7 * i));
      ++i;
    }
  }
  run(noisy, 0, &single);
  run(noisy, 1, &both);
  EXPECT_LE(both.mean_rms_px, single.mean_rms_px + 1e-9);
  EXPECT_GT(both.mean_rms_px, 0);
}

TEST(DetectorTrajectory, RejectsBadOptions) {
  const DetectorScene scene;
  // Each option out of its range alone.
  const auto rejected = [&](void (*change)(DetectorTrajectoryOptions*)) {
    DetectorTrajectoryOptions options;
    change(&options);
    EXPECT_THROW(
        DetectorTrajectory(scene.model, scene.camera, scene.keyframes, 30, {}, {}, options),
        std::logic_error);
  };
  rejected([](DetectorTrajectoryOptions* o) { o->min_score = 2; });
  rejected([](DetectorTrajectoryOptions* o) { o->limit_px_per_rad = -1; });
  rejected([](DetectorTrajectoryOptions* o) { o->restart_gain = 1.5; });
  rejected([](DetectorTrajectoryOptions* o) { o->restart_depth_weight = -1; });
  rejected([](DetectorTrajectoryOptions* o) { o->shrunk_limb_max_s = -1; });
  rejected([](DetectorTrajectoryOptions* o) { o->fps = 0; });
  rejected([](DetectorTrajectoryOptions* o) { o->nose_in_head = Eigen::Vector2d(0.5, -0.1); });
  rejected([](DetectorTrajectoryOptions* o) { o->along[Index(Landmark::kLWrist)] = -1; });
  rejected([](DetectorTrajectoryOptions* o) { o->along[Index(Landmark::kRAnkle)] = NAN; });
}

}  // namespace
}  // namespace vmocap
