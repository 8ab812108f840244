// Tests of RefineTrajectory (a linear initial trajectory corrected, keyframes met exactly, threads,
// progress and cancellation, the prediction), RefineOptions::Check and BlendPasses.
#include "vmocap/refine/refine_trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/refine/testing/refine_test_support.h"
#include "vmocap/refine/testing/textured_body.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

using testing::kHeight;
using testing::kWidth;
using testing::LandmarkError;
using testing::RenderTexturedBody;
using testing::StandingPose;

class RefineTrajectoryTest : public testing::RefineTest {};

BodyPose SwingPose(double t) {
  BodyPose pose = StandingPose();
  auto rot_z = [](double a) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
  };
  pose.root_position += Eigen::Vector3d(0.012 * t, 0.01 * std::sin(0.4 * t), 0);
  pose.rotation[Index(Part::kLUpperArm)] = rot_z(-0.45 + 0.3 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kRUpperArm)] = rot_z(0.5 - 0.3 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kLForearm)] = rot_z(-0.3 - 0.25 * std::sin(0.25 * t));
  pose.rotation[Index(Part::kLThigh)] = rot_z(-0.12 + 0.2 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kRThigh)] = rot_z(0.1 - 0.2 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kRShin)] = rot_z(-0.15 * std::sin(0.3 * t));
  return pose;
}

// A 21-frame clip with keyframes at both ends and a linear initial trajectory (wrong in between, as
// in the paper's figure 3a): the refinement must bring every frame close to the truth and pass
// exactly through the keyframes; run twice, it must give the same numbers.
TEST_F(RefineTrajectoryTest, CorrectsALinearInitialTrajectory) {
  constexpr int kFrames = 21;
  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / "refine_trajectory_test.mp4";
  std::vector<BodyPose> truth;
  {
    VideoWriter writer(path, kWidth, kHeight, 30.0);
    for (int i = 0; i < kFrames; ++i) {
      truth.push_back(SwingPose(i));
      cv::Mat bgr;
      cv::cvtColor(RenderTexturedBody(model_, truth.back(), camera_, 2), bgr, cv::COLOR_GRAY2BGR);
      writer.Write(bgr);
    }
    writer.Close();
  }
  Trajectory initial;
  initial.first_frame = 0;
  for (int i = 0; i < kFrames; ++i) {
    initial.poses.push_back(InterpolatePoses(truth.front(), truth.back(), i / (kFrames - 1.0)));
  }
  const DofMask mask = DofMask::Planar();
  const std::vector<int> keyframes = {0, kFrames - 1};
  const auto refine = [&](const RefineProgress& progress, bool parallel = true) {
    VideoReader video(path);
    RefineOptions options;
    options.parallel_passes = parallel;
    return RefineTrajectory(video, model_, camera_, mask, initial, keyframes, options, progress);
  };
  // The forward and backward passes run on two threads; the callback is called one step at a time
  // with the steps counted 1, 2, ... in order.
  std::vector<int> progress_done;
  const RefinedTrajectory refined = refine([&](int done, int total) {
    progress_done.push_back(done);
    EXPECT_EQ(total, 2 * (kFrames - 1));
  });
  ASSERT_EQ(progress_done.size(), 2u * (kFrames - 1));
  for (size_t i = 0; i < progress_done.size(); ++i) EXPECT_EQ(progress_done[i], int(i) + 1);
  ASSERT_EQ(refined.trajectory.poses.size(), truth.size());
  double initial_sum = 0, refined_sum = 0, refined_max = 0;
  for (int i = 0; i < kFrames; ++i) {
    initial_sum += LandmarkError(model_, camera_, initial.poses[i], truth[i]).first;
    const double e = LandmarkError(model_, camera_, refined.trajectory.poses[i], truth[i]).first;
    refined_sum += e;
    refined_max = std::max(refined_max, e);
  }
  EXPECT_GT(initial_sum / kFrames, 4.0);
  EXPECT_LT(refined_sum / kFrames, 0.5) << "initial " << initial_sum / kFrames;
  EXPECT_LT(refined_max, 1.0);
  // Exactly the keyframe poses at the keyframes.
  for (int k : keyframes) {
    EXPECT_EQ(refined.trajectory.at(k).root_position, initial.at(k).root_position);
    EXPECT_EQ(refined.confidence[k], 1.0);
  }
  EXPECT_GT(refined.mean_confidence, 0.5);
  EXPECT_EQ(refined.steps, 2 * (kFrames - 2));

  // The same again, and the same with the passes one after the other, to the last bit.
  for (const bool parallel : {true, false}) {
    const RefinedTrajectory repeated = refine({}, parallel);
    for (int i = 0; i < kFrames; ++i) {
      const BodyPose& a = repeated.trajectory.poses[i];
      const BodyPose& b = refined.trajectory.poses[i];
      EXPECT_EQ(a.root_position, b.root_position) << "frame " << i << " parallel " << parallel;
      for (int p = 0; p < kNumParts; ++p)
        EXPECT_EQ(a.rotation[p].coeffs(), b.rotation[p].coeffs()) << "frame " << i << " part " << p;
      EXPECT_EQ(repeated.residual[i], refined.residual[i]);
      EXPECT_EQ(repeated.confidence[i], refined.confidence[i]);
    }
  }

  // More keyframes, two of them adjacent (no frame between them to track): the initial trajectory
  // is linear between the true poses at the keyframes; every keyframe is met exactly.
  const std::vector<int> more_keyframes = {0, 3, 4, 12, kFrames - 1};
  Trajectory piecewise = initial;
  for (size_t k = 0; k + 1 < more_keyframes.size(); ++k) {
    const int a = more_keyframes[k], b = more_keyframes[k + 1];
    for (int i = a; i <= b; ++i) {
      piecewise.poses[i] =
          InterpolatePoses(truth[a], truth[b], (i - a) / static_cast<double>(b - a));
    }
  }
  VideoReader third(path);
  const RefinedTrajectory keyed =
      RefineTrajectory(third, model_, camera_, mask, piecewise, more_keyframes, RefineOptions());
  double keyed_sum = 0;
  for (int i = 0; i < kFrames; ++i) {
    keyed_sum += LandmarkError(model_, camera_, keyed.trajectory.poses[i], truth[i]).first;
  }
  EXPECT_LT(keyed_sum / kFrames, 0.4);
  for (int k : more_keyframes) {
    EXPECT_EQ(keyed.trajectory.at(k).root_position, truth[k].root_position);
    EXPECT_EQ(keyed.confidence[k], 1.0);
  }

  // A callback that throws cancels the refinement with its own exception, whichever pass's
  // thread it was called from.
  struct Cancel {};
  int calls = 0;
  EXPECT_THROW(refine([&](int, int) {
                 if (++calls == 5) throw Cancel();
               }),
               Cancel);
  EXPECT_EQ(calls, 5);  // the other pass stopped at its next step
  // Thrown on the backward pass's own thread, it still comes out of RefineTrajectory.
  const std::thread::id caller = std::this_thread::get_id();
  EXPECT_THROW(refine([&](int, int) {
                 if (std::this_thread::get_id() != caller) throw Cancel();
               }),
               Cancel);
  std::filesystem::remove(path);
}

// An out-and-back swing of both legs (0.15 rad per frame at the thigh, ~12 px at
// the foot) between two identical keyframe poses: the linear initial trajectory stands still, so
// predicting by its motion leaves each step's whole motion to the solver, while the constant
// velocity prediction carries the swing from frame to frame.
TEST_F(RefineTrajectoryTest, ConstantVelocityPredictionFollowsASwingTheInitialTrajectoryMisses) {
  constexpr int kFrames = 13;
  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / "refine_prediction_test.mp4";
  auto rot_z = [](double a) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
  };
  std::vector<BodyPose> truth;
  {
    VideoWriter writer(path, kWidth, kHeight, 30.0);
    for (int i = 0; i < kFrames; ++i) {
      const double swing = 0.15 * std::min(i, kFrames - 1 - i);  // out and back, radians
      BodyPose pose = StandingPose();
      pose.rotation[Index(Part::kLThigh)] = rot_z(-0.12 - swing);
      pose.rotation[Index(Part::kRThigh)] = rot_z(0.1 + swing);
      truth.push_back(pose);
      cv::Mat bgr;
      cv::cvtColor(RenderTexturedBody(model_, pose, camera_, 2), bgr, cv::COLOR_GRAY2BGR);
      writer.Write(bgr);
    }
    writer.Close();
  }
  Trajectory initial;
  initial.first_frame = 0;
  initial.poses.assign(kFrames, truth.front());  // the keyframes are the same pose
  auto mean_error = [&](double constant_velocity_weight, double limb_search_deg = 0) {
    RefineOptions options;
    options.constant_velocity_weight = constant_velocity_weight;
    options.limb_search.range_deg = limb_search_deg;
    VideoReader video(path);
    const RefinedTrajectory refined = RefineTrajectory(
        video, model_, camera_, DofMask::Planar(), initial, {0, kFrames - 1}, options);
    double sum = 0;
    for (int i = 0; i < kFrames; ++i)
      sum += LandmarkError(model_, camera_, refined.trajectory.poses[i], truth[i]).first;
    return sum / kFrames;
  };
  const double by_initial = mean_error(0.0);
  const double by_velocity = mean_error(1.0);
  std::printf(
      "mean landmark error: initial-trajectory prediction %.3f px, constant velocity %.3f px\n",
      by_initial,
      by_velocity);
  // Measured: 8.0 px by the initial trajectory's motion, 1.0 px by constant velocity (what is left
  // is the turn, where the velocity reverses).
  EXPECT_LT(by_velocity, 1.5);
  EXPECT_GT(by_initial, 3 * by_velocity);
  // The limb angle search finds the swing the initial trajectory's motion misses.
  EXPECT_LT(mean_error(0.0, kLimbSearchDeg), 0.5);
  std::filesystem::remove(path);
}

// Returns what options.Check() threw, or "" when it did not throw.
std::string CheckMessage(const RefineOptions& options) {
  try {
    options.Check();
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "";
}

TEST(RefineOptions, CheckThrowsNamingTheFieldAndValue) {
  using ::testing::HasSubstr;
  RefineOptions options;
  EXPECT_NO_THROW(options.Check());
  options.pyramid.finest_level = options.pyramid.levels;
  EXPECT_THROW(options.Check(), std::logic_error);
  EXPECT_THAT(CheckMessage(options), HasSubstr("pyramid.finest_level 4"));
  options = RefineOptions();
  options.solve.max_iterations = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = RefineOptions();
  options.anchor.levels = options.pyramid.levels + 1;
  EXPECT_THROW(options.Check(), std::logic_error);
  EXPECT_THAT(CheckMessage(options), HasSubstr("anchor.levels 5"));
  options = RefineOptions();
  options.limb_search.step_deg = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
  EXPECT_THAT(CheckMessage(options), HasSubstr("limb_search.step_deg 0"));
  options = RefineOptions();
  options.constant_velocity_weight = 1.5;
  EXPECT_THROW(options.Check(), std::logic_error);
  EXPECT_THAT(CheckMessage(options), HasSubstr("constant_velocity_weight 1.5"));
}

// Two passes that agree on everything but the left leg, where the forward pass is 0.5 rad off.
struct TwoPasses {
  BodyPose f, b;
  StepSummary fs, bs;
  TwoPasses() {
    b.rotation[Index(Part::kLThigh)] = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX());
    f = b;
    f.rotation[Index(Part::kLThigh)] = Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitX());
    for (StepSummary* s : {&fs, &bs}) {
      s->part_pixels.fill(500);
      s->part_residual.fill(5.0);
    }
    // The forward pass's leg lies off the leg in the image: its pixels fit the keyframe's look
    // worse.
    for (Part p : {Part::kLThigh, Part::kLShin, Part::kLFoot}) fs.part_residual[Index(p)] = 15.0;
  }
  double ThighAngle(const BodyPose& pose) const {
    return Eigen::AngleAxisd(pose.rotation[Index(Part::kLThigh)]).angle();
  }
};

TEST(BlendPasses, ALimbGoesToThePassThatFitsItBetter) {
  const TwoPasses p;
  const RefineOptions options;  // residual power 4: (15 / 5)^4 = 81 to 1
  const BodyPose mid = BlendPasses(p.f, p.b, p.fs, p.bs, 0.5, options.blend);
  EXPECT_NEAR(p.ThighAngle(mid), 0.3 + 0.5 / 82, 1e-9);
  // The distance weights alone split it evenly.
  RefineOptions plain;
  plain.blend.residual_power = 0;
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 0.5, plain.blend)), 0.55, 1e-9);
  // Parts both passes fit equally keep the distance share (here both poses agree there).
  EXPECT_LT(mid.rotation[Index(Part::kRThigh)].angularDistance(p.b.rotation[Index(Part::kRThigh)]),
            1e-12);
}

TEST(BlendPasses, KeyframesStayExactAndFewPixelsKeepTheDistanceShare) {
  TwoPasses p;
  const RefineOptions options;
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 0.0, options.blend)), 0.8, 1e-12);
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 1.0, options.blend)), 0.3, 1e-12);
  // A leg with 2 pixels of 16 * 500 (below blend.min_subtree_fraction): its residual says nothing.
  for (Part part : {Part::kLThigh, Part::kLShin, Part::kLFoot})
    p.fs.part_pixels[Index(part)] = p.bs.part_pixels[Index(part)] = 0;
  p.fs.part_pixels[Index(Part::kLFoot)] = p.bs.part_pixels[Index(Part::kLFoot)] = 2;
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 0.25, options.blend)), 0.675, 1e-9);
}

}  // namespace
}  // namespace vmocap
