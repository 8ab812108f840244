// Evaluate and its report on small hand-made motions with known errors.
#include "vmocap/eval/evaluation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

MotionFile Figure(int frames) {
  MotionFile m;
  for (int f = 0; f < frames; ++f) {
    MotionFrame frame;
    frame.frame = f;
    // Landmarks spread over 200 px vertically.
    for (int l = 0; l < kNumLandmarks; ++l)
      frame.joints[l] = Eigen::Vector2d(100 + l, 100 + 10 * l + f);
    Landmarks3d p3;
    for (int l = 0; l < kNumLandmarks; ++l) p3[l] = Eigen::Vector3d(0.01 * l, 0.05 * l, 3);
    frame.joints3d = p3;
    m.frames.push_back(frame);
  }
  return m;
}

TEST(Evaluate, IdenticalFilesHaveZeroError) {
  const MotionFile truth = Figure(5);
  const Evaluation ev = Evaluate(truth, truth, {}, "truth.json");
  EXPECT_EQ(ev.frames_compared, 5);
  EXPECT_EQ(ev.error2d_px.max, 0.0);
  EXPECT_EQ(ev.pck5, 1.0);
  ASSERT_TRUE(ev.error3d_m.has_value());
  EXPECT_EQ(ev.error3d_m->max, 0.0);
}

TEST(Evaluate, KnownOffsetsGiveKnownStatistics) {
  const MotionFile truth = Figure(4);
  MotionFile result = truth;
  // Offset one landmark by 3 px in every frame, and a second by 30 px (beyond 10% of 190 px) in
  // frame 2.
  for (MotionFrame& f : result.frames) f.joints[Index(Landmark::kLWrist)] += Eigen::Vector2d(3, 0);
  result.frames[2].joints[Index(Landmark::kRAnkle)] += Eigen::Vector2d(0, 30);
  result.frames.pop_back();  // frame 3 missing: not compared
  const Evaluation ev = Evaluate(result, truth, {}, "r.json");
  EXPECT_EQ(ev.frames_compared, 3);
  EXPECT_EQ(ev.error2d_px.count, 60);
  EXPECT_NEAR(ev.error2d_px.mean, (3 * 3 + 30) / 60.0, 1e-12);
  EXPECT_EQ(ev.error2d_px.max, 30);
  EXPECT_EQ(ev.error2d_px.median, 0);
  EXPECT_EQ(ev.error2d_px.p95, 3);  // nearest rank 57 of 60
  EXPECT_NEAR(ev.pck10, 59.0 / 60.0, 1e-12);
  EXPECT_NEAR(ev.landmark_mean_px[Index(Landmark::kLWrist)], 3.0, 1e-12);
  EXPECT_NEAR(ev.frame_mean_px[2], 33.0 / 20, 1e-12);
}

TEST(Evaluate, ExcludedLandmarksAndVisibility) {
  MotionFile truth = Figure(2);
  std::array<bool, kNumLandmarks> visible;
  visible.fill(true);
  visible[Index(Landmark::kRWrist)] = false;
  for (MotionFrame& f : truth.frames) f.visible = visible;
  MotionFile result = truth;
  for (MotionFrame& f : result.frames) f.joints[Index(Landmark::kRWrist)] += Eigen::Vector2d(10, 0);
  const Evaluation ev = Evaluate(result, truth, {}, "r.json");
  EXPECT_GT(ev.error2d_px.max, 9.9);
  EXPECT_EQ(ev.error2d_visible_px.max, 0.0);
  const Evaluation ex =
      Evaluate(result, truth, ParseLandmarkList("r_forearm", "--exclude"), "r.json");
  EXPECT_EQ(ex.error2d_px.max, 0.0);
  EXPECT_EQ(ex.error2d_px.count, 38);
}

TEST(Evaluate, CountsHowTheResultsHiddenFlagsAgreeWithTheTruth) {
  MotionFile truth = Figure(2);
  std::array<bool, kNumLandmarks> visible;
  visible.fill(true);
  visible[Index(Landmark::kRWrist)] = visible[Index(Landmark::kRElbow)] = false;
  for (MotionFrame& f : truth.frames) f.visible = visible;
  EXPECT_FALSE(Evaluate(Figure(2), truth, {}, "r.json").visibility.has_value());  // no map
  MotionFile result = truth;
  // The result finds the elbow in frame 1 and hides the knee in frame 0.
  (*result.frames[1].visible)[Index(Landmark::kRElbow)] = true;
  (*result.frames[0].visible)[Index(Landmark::kRKnee)] = false;
  const Evaluation ev = Evaluate(result, truth, {}, "r.json");
  ASSERT_TRUE(ev.visibility.has_value());
  EXPECT_EQ(ev.visibility->truth_hidden, 4);
  EXPECT_EQ(ev.visibility->marked_hidden, 3);
  EXPECT_EQ(ev.visibility->truth_visible, 36);
  EXPECT_EQ(ev.visibility->wrongly_hidden, 1);
  EXPECT_NE(FormatEvaluation(ev).find("marks 3 of 4 hidden positions hidden (75.0 %)"),
            std::string::npos)
      << FormatEvaluation(ev);
}

TEST(Evaluate, NoCommonFrameAndBadNamesAreInputErrors) {
  MotionFile truth = Figure(2), result = Figure(2);
  for (MotionFrame& f : result.frames) f.frame += 10;
  EXPECT_THROW(Evaluate(result, truth, {}, "r.json"), InputError);
  EXPECT_THROW(ParseLandmarkList("r_wrist,tail", "--exclude"), InputError);
}

TEST(ComputeStats, OddAndEvenMedians) {
  EXPECT_EQ(ComputeStats({3, 1, 2}).median, 2);
  EXPECT_EQ(ComputeStats({4, 1, 2, 3}).median, 2.5);
  EXPECT_EQ(ComputeStats({}).count, 0);
}

// A 3D figure with distinct limb joints (not collinear), so that the similarity alignment is
// unique.
MotionFile Figure3d(int frames) {
  MotionFile m = Figure(frames);
  for (MotionFrame& f : m.frames) {
    for (int l = 0; l < kNumLandmarks; ++l)
      (*f.joints3d)[l] = Eigen::Vector3d(0.1 * std::sin(l), 0.08 * l, 3 + 0.05 * std::cos(3 * l));
  }
  return m;
}

TEST(Evaluate, PaMpjpeIgnoresASimilarityTransformAndMpjpeOnlyTheRootShift) {
  const MotionFile truth = Figure3d(3);
  MotionFile result = truth;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (MotionFrame& f : result.frames) {
    for (Eigen::Vector3d& p : *f.joints3d) p = 1.3 * rotation * p + Eigen::Vector3d(0.2, -0.1, 1);
  }
  Evaluation ev = Evaluate(result, truth, {}, "r.json");
  ASSERT_TRUE(ev.pa_mpjpe_m && ev.mpjpe_root_m);
  EXPECT_EQ(ev.pa_mpjpe_m->count, 3);
  EXPECT_LT(ev.pa_mpjpe_m->max, 1e-9);
  EXPECT_GT(ev.mpjpe_root_m->mean, 0.01);  // rotated and scaled: not undone by a root shift

  // A pure translation is undone by the root alignment; one wrist 0.1 m off adds 0.1 / 12 m.
  result = truth;
  for (MotionFrame& f : result.frames) {
    for (Eigen::Vector3d& p : *f.joints3d) p += Eigen::Vector3d(0.5, 0, 0);
    (*f.joints3d)[Index(Landmark::kLWrist)] += Eigen::Vector3d(0, 0.1, 0);
  }
  ev = Evaluate(result, truth, {}, "r.json");
  ASSERT_TRUE(ev.mpjpe_root_m);
  EXPECT_NEAR(ev.mpjpe_root_m->mean, 0.1 / 12, 1e-12);
  // The least-squares alignment spreads the outlier over the joints.
  EXPECT_GT(ev.pa_mpjpe_m->mean, 0.0);
  EXPECT_LT(ev.pa_mpjpe_m->max, 0.1);
}

TEST(Evaluate, PartialReferenceComparesOnlyWhatBothGive) {
  const MotionFile result = Figure3d(4);
  MotionFile reference = result;
  for (MotionFrame& f : reference.frames) {
    f.has_joint[Index(Landmark::kHeadTop)] = false;
    f.has_joint[Index(Landmark::kLHandTip)] = false;
    f.joints[Index(Landmark::kHeadTop)] = Eigen::Vector2d(1e6, 1e6);  // never read
    f.joints[Index(Landmark::kRKnee)] += Eigen::Vector2d(0, 6);
    f.has_joint3d.fill(false);
    f.has_joint3d[Index(Landmark::kLHip)] = f.has_joint3d[Index(Landmark::kRHip)] = true;
    f.has_joint3d[Index(Landmark::kLKnee)] = f.has_joint3d[Index(Landmark::kRKnee)] = true;
  }
  const Evaluation ev = Evaluate(result, reference, {}, "r.json", {1, 3});
  EXPECT_EQ(ev.frames_compared, 2);
  EXPECT_EQ(ev.frames, (std::vector<int>{0, 2}));
  EXPECT_EQ(ev.error2d_px.count, 2 * 18);
  EXPECT_NEAR(ev.error2d_px.mean, 6.0 / 18, 1e-12);
  EXPECT_TRUE(std::isnan(ev.landmark_mean_px[Index(Landmark::kHeadTop)]));
  // Body height: the reference's extent without its head top, landmarks 1..19: 180 px.
  EXPECT_NEAR(ev.body_height_px, 180.0, 1e-9);
  ASSERT_TRUE(ev.mpjpe_root_m && ev.pa_mpjpe_m);  // 4 limb joints, root from the hips
  EXPECT_LT(ev.mpjpe_root_m->max, 1e-12);
  EXPECT_THROW(Evaluate(result, reference, {}, "r.json", {0, 1, 2, 3}), InputError);
}

TEST(ParseFrameList, FramesAndRanges) {
  EXPECT_EQ(ParseFrameList("0,45:47,99", "--skip-frames"), (std::vector<int>{0, 45, 46, 47, 99}));
  EXPECT_TRUE(ParseFrameList("", "--skip-frames").empty());
  EXPECT_THROW(ParseFrameList("3:1", "--skip-frames"), InputError);
  EXPECT_THROW(ParseFrameList("x", "--skip-frames"), InputError);
  EXPECT_THROW(ParseFrameList("-2", "--skip-frames"), InputError);
  EXPECT_THROW(ParseFrameList("4294967316", "--skip-frames"), InputError);
}

}  // namespace
}  // namespace vmocap
