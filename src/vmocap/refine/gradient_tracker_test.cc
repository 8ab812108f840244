#include "vmocap/refine/gradient_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "vmocap/refine/testing/textured_body.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

constexpr int kWidth = 320, kHeight = 240;

cv::Mat RenderTextured(const BodyModel& model,
                       const BodyPose& pose,
                       const PinholeCamera& camera,
                       int supersample = 4) {
  return testing::RenderTexturedBody(model, pose, camera, supersample);
}

BodyPose StandingPose() {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.05, -0.02, 3.0);
  auto rot_z = [](double a) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
  };
  pose.rotation[Index(Part::kLUpperArm)] = rot_z(-0.45);
  pose.rotation[Index(Part::kRUpperArm)] = rot_z(0.5);
  pose.rotation[Index(Part::kLForearm)] = rot_z(-0.3);
  pose.rotation[Index(Part::kRForearm)] = rot_z(0.35);
  pose.rotation[Index(Part::kLThigh)] = rot_z(-0.12);
  pose.rotation[Index(Part::kRThigh)] = rot_z(0.1);
  pose.rotation[Index(Part::kLShin)] = rot_z(0.08);
  return pose;
}

// A known motion: a few pixels of translation and small rotations at several joints.
BodyPose MovedPose(const PoseParameterization& param, const BodyPose& pose) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
  x[param.translation_column(0)] = 0.035;   // ~3.2 px right at 320 px width, 3 m
  x[param.translation_column(1)] = -0.022;  // ~2 px up
  x[param.rotation_column(Part::kWaist, 2)] = 0.02;
  x[param.rotation_column(Part::kLUpperArm, 2)] = 0.06;
  x[param.rotation_column(Part::kRForearm, 2)] = -0.08;
  x[param.rotation_column(Part::kLThigh, 2)] = 0.04;
  x[param.rotation_column(Part::kRShin, 2)] = -0.05;
  x[param.rotation_column(Part::kHead, 2)] = 0.05;
  return param.Apply(pose, x);
}

std::array<Eigen::Vector2d, kNumLandmarks> LandmarkPixels(const BodyModel& model,
                                                          const PinholeCamera& camera,
                                                          const BodyPose& pose) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Landmarks3d l = LandmarkPositions(model, k);
  std::array<Eigen::Vector2d, kNumLandmarks> out;
  for (int i = 0; i < kNumLandmarks; ++i) out[i] = camera.Project(l[i]);
  return out;
}

// Mean and max landmark distance, pixels.
std::pair<double, double> LandmarkError(const BodyModel& model,
                                        const PinholeCamera& camera,
                                        const BodyPose& a,
                                        const BodyPose& b) {
  const auto pa = LandmarkPixels(model, camera, a), pb = LandmarkPixels(model, camera, b);
  double sum = 0, max = 0;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const double d = (pa[i] - pb[i]).norm();
    sum += d;
    max = std::max(max, d);
  }
  return {sum / kNumLandmarks, max};
}

class GradientTrackerTest : public ::testing::Test {
 protected:
  GradientTrackerTest()
      : model_(BodyDimensions::ForHeight(1.7)), camera_(PinholeCamera::Default(kWidth, kHeight)) {}
  BodyModel model_;
  PinholeCamera camera_;
};

TEST_F(GradientTrackerTest, RecoversAKnownPlanarMotionToATenthOfAPixel) {
  const DofMask mask = DofMask::Planar();
  GradientTrackerOptions options;
  GradientTracker tracker(model_, camera_, mask, options);
  const BodyPose start = StandingPose();
  const BodyPose truth = MovedPose(tracker.parameterization(), start);
  const auto [initial_mean, initial_max] = LandmarkError(model_, camera_, start, truth);
  ASSERT_GT(initial_mean, 2.0);  // the motion is several pixels

  ImagePyramid reference, target;
  reference.Build(RenderTextured(model_, start, camera_), options.pyramid_levels);
  target.Build(RenderTextured(model_, truth, camera_), options.pyramid_levels);
  tracker.SetReference(reference, start);
  BodyPose estimate = start;  // no prediction: the whole motion is left to the solver
  const StepSummary summary = tracker.Track(target, start, &estimate);
  const auto [mean, max] = LandmarkError(model_, camera_, estimate, truth);
  EXPECT_LT(mean, 0.1) << "initial " << initial_mean << " px";
  EXPECT_LT(max, 0.3);
  EXPECT_GT(summary.inlier_fraction, 0.8);
  EXPECT_GT(summary.num_pixels, 3000);
  // What is left is mostly bilinear interpolation of the ~8 px texture wavelength and 8-bit
  // rounding.
  EXPECT_LT(summary.residual, 3.5);
  EXPECT_TRUE(summary.converged);
}

// A forearm and an upper arm that swung 20 degrees between the frames: beyond the reach of the
// gradient steps from an unmoved prediction, within the limb angle search's.
TEST_F(GradientTrackerTest, LimbAngleSearchRecoversASwingBeyondTheGradientStepsReach) {
  const DofMask mask = DofMask::Planar();
  const BodyPose start = StandingPose();
  PoseParameterization param(mask);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
  x[param.rotation_column(Part::kLForearm, 2)] = 0.35;
  x[param.rotation_column(Part::kRUpperArm, 2)] = -0.35;
  const BodyPose truth = param.Apply(start, x);
  ImagePyramid reference, target;
  GradientTrackerOptions options;
  // The search's default level (half resolution) leaves a 320x240 forearm too few pixels.
  options.limb_search_level_offset = 0;
  reference.Build(RenderTextured(model_, start, camera_), options.pyramid_levels);
  target.Build(RenderTextured(model_, truth, camera_), options.pyramid_levels);
  double error[2];
  for (int search = 0; search < 2; ++search) {
    options.limb_search_deg = search ? kLimbSearchDeg : 0.0;
    GradientTracker tracker(model_, camera_, mask, options);
    tracker.SetReference(reference, start);
    BodyPose estimate = start;
    tracker.Track(target, start, &estimate);
    error[search] = LandmarkError(model_, camera_, estimate, truth).second;
  }
  EXPECT_GT(error[0], 3.0) << "the gradient steps alone should not reach this swing";
  EXPECT_LT(error[1], 0.3) << "without the search " << error[0] << " px";
}

TEST_F(GradientTrackerTest, OutputIsDeterministic) {
  const DofMask mask = DofMask::Planar();
  const GradientTrackerOptions options;
  const BodyPose start = StandingPose();
  ImagePyramid reference, target;
  const PoseParameterization param(mask);
  reference.Build(RenderTextured(model_, start, camera_), options.pyramid_levels);
  target.Build(RenderTextured(model_, MovedPose(param, start), camera_), options.pyramid_levels);
  BodyPose a = start, b = start;
  GradientTracker first(model_, camera_, mask, options), second(model_, camera_, mask, options);
  first.SetReference(reference, start);
  second.SetReference(reference, start);
  first.Track(target, start, &a);
  second.Track(target, start, &b);
  EXPECT_EQ(a.root_position, b.root_position);
  for (int i = 0; i < kNumParts; ++i) EXPECT_EQ(a.rotation[i].coeffs(), b.rotation[i].coeffs());
}

// The residual of each pixel, moved with the pose and sampled bilinearly, differentiated
// numerically, against the analytic rows (twist structure) - in 3D, with every DOF active.
void CheckJacobian(const BodyModel& model,
                   const PinholeCamera& camera,
                   const DofMask& mask,
                   int level) {
  GradientTrackerOptions options;
  GradientTracker tracker(model, camera, mask, options);
  const BodyPose start = StandingPose();
  BodyPose pose = start;
  pose.rotation[Index(Part::kWaist)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  pose.rotation[Index(Part::kLForearm)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.3, -0.4).normalized()));
  ImagePyramid reference, target;
  reference.Build(RenderTextured(model, start, camera), options.pyramid_levels);
  target.Build(RenderTextured(model, pose, camera), options.pyramid_levels);
  tracker.SetReference(reference, start);
  const PixelEquations eq = tracker.Linearize(target, level, pose);
  const int n = static_cast<int>(eq.points.size());
  ASSERT_GT(n, 100);
  const PoseParameterization& param = tracker.parameterization();
  const PinholeCamera cam = LevelCamera(camera, level);
  const cv::Mat& image = target.image(level);
  BodyKinematics k0;
  ForwardKinematics(model, pose, &k0);
  // Residual of pixel i with the pose moved by x: appearance fixed, target sampled at the moved
  // point.
  auto residual = [&](int i, const BodyKinematics& k) {
    const Eigen::Vector3d local = Rasterizer::PointInPart(k0, eq.parts[i], eq.points[i]);
    const Eigen::Vector2d uv = cam.Project(k.ToCamera(eq.parts[i], local));
    const double appearance =
        image.at<float>(static_cast<int>(std::lround(cam.Project(eq.points[i]).y())),
                        static_cast<int>(std::lround(cam.Project(eq.points[i]).x()))) -
        eq.residual[i];
    return SampleBilinear(image, uv.x(), uv.y()) - appearance;
  };
  // Step per column: ~0.005 px of the largest image motion the column causes. Bilinear
  // interpolation has a kink at pixel centres; a central difference across it equals the
  // central-difference gradient up to the cells' cross terms, which shrink with the step (and the
  // step stays far above float rounding of the surface points, ~1e-6 px).
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_point(3, param.num_parameters());
  Eigen::VectorXd max_px_per_unit = Eigen::VectorXd::Zero(param.num_parameters());
  for (int i = 0; i < n; ++i) {
    param.PointJacobian(model, k0, eq.parts[i], eq.points[i], J_point);
    const Eigen::MatrixXd J_pixel = cam.ProjectJacobian(eq.points[i]) * J_point;
    max_px_per_unit = max_px_per_unit.cwiseMax(J_pixel.colwise().norm().transpose());
  }
  int checked = 0;
  for (int c = 0; c < param.num_parameters(); ++c) {
    if (max_px_per_unit[c] == 0) continue;  // a part not in view
    const double h = 0.005 / max_px_per_unit[c];
    Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
    x[c] = h;
    BodyKinematics kp, km;
    ForwardKinematics(model, param.Apply(pose, x), &kp);
    ForwardKinematics(model, param.Apply(pose, -x), &km);
    for (int i = 0; i < n; i += 7) {
      const double numeric = (residual(i, kp) - residual(i, km)) / (2 * h);
      const double analytic = eq.jacobian(i, c);
      EXPECT_NEAR(analytic, numeric, 0.02 * eq.jacobian.row(i).norm() + 1e-3)
          << "pixel " << i << " column " << c << " level " << level;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // Residual at x = 0 agrees with the sampled definition.
  for (int i = 0; i < n; i += 11) EXPECT_NEAR(residual(i, k0), eq.residual[i], 1e-3);
}

TEST_F(GradientTrackerTest, ResidualJacobianMatchesFiniteDifferences) {
  CheckJacobian(model_, camera_, DofMask::Full3d(), 0);
  CheckJacobian(model_, camera_, DofMask::Full3d(), 1);
}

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
TEST_F(GradientTrackerTest, RefineTrajectoryCorrectsALinearInitialTrajectory) {
  constexpr int kFrames = 21;
  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / "refine_trajectory_test.mp4";
  std::vector<BodyPose> truth;
  {
    VideoWriter writer(path, kWidth, kHeight, 30.0);
    for (int i = 0; i < kFrames; ++i) {
      truth.push_back(SwingPose(i));
      cv::Mat bgr;
      cv::cvtColor(RenderTextured(model_, truth.back(), camera_, 2), bgr, cv::COLOR_GRAY2BGR);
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
    GradientTrackerOptions options;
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
  const RefinedTrajectory keyed = RefineTrajectory(
      third, model_, camera_, mask, piecewise, more_keyframes, GradientTrackerOptions());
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

// A reference pose that has drifted (the steps' accumulated error) is carried into the estimate;
// re-aligning against an anchor with an exact pose (the keyframe) removes it.
TEST_F(GradientTrackerTest, AnchorRemovesTheDriftOfTheReferencePose) {
  const DofMask mask = DofMask::Planar();
  const GradientTrackerOptions options;
  ASSERT_GT(options.anchor_levels, 0);
  const PoseParameterization param(mask);
  const BodyPose anchor_pose = StandingPose();
  Eigen::VectorXd step = Eigen::VectorXd::Zero(param.num_parameters());
  step[param.translation_column(0)] = -0.012;
  step[param.rotation_column(Part::kLUpperArm, 2)] = 0.03;
  const BodyPose reference_pose = param.Apply(anchor_pose, step);
  const BodyPose truth = MovedPose(param, reference_pose);
  // The drifted pose believed for the reference: ~1.5 px right and the forearm turned.
  Eigen::VectorXd drift = Eigen::VectorXd::Zero(param.num_parameters());
  drift[param.translation_column(0)] = 0.016;
  drift[param.rotation_column(Part::kLForearm, 2)] = 0.04;
  const BodyPose drifted = param.Apply(reference_pose, drift);
  const auto [drift_px, drift_max_px] = LandmarkError(model_, camera_, drifted, reference_pose);
  ASSERT_GT(drift_px, 1.0);

  ImagePyramid anchor, reference, target;
  anchor.Build(RenderTextured(model_, anchor_pose, camera_), options.pyramid_levels);
  reference.Build(RenderTextured(model_, reference_pose, camera_), options.pyramid_levels);
  target.Build(RenderTextured(model_, truth, camera_), options.pyramid_levels);
  auto track = [&](bool with_anchor) {
    GradientTracker tracker(model_, camera_, mask, options);
    tracker.SetReference(reference, drifted);
    if (with_anchor) tracker.SetAnchor(anchor, anchor_pose);
    BodyPose estimate = drifted;
    tracker.Track(target, drifted, &estimate);
    return LandmarkError(model_, camera_, estimate, truth).first;
  };
  const double without_anchor_px = track(false), with_anchor_px = track(true);
  EXPECT_GT(without_anchor_px, 0.5 * drift_px) << "the reference's drift is carried over";
  EXPECT_LT(with_anchor_px, 0.15) << "drift " << drift_px << " px, without anchor "
                                  << without_anchor_px << " px";
}

// An out-and-back swing of both legs (0.15 rad per frame at the thigh, ~12 px at
// the foot) between two identical keyframe poses: the linear initial trajectory stands still, so
// predicting by its motion leaves each step's whole motion to the solver, while the constant
// velocity prediction carries the swing from frame to frame.
TEST_F(GradientTrackerTest, ConstantVelocityPredictionFollowsASwingTheInitialTrajectoryMisses) {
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
      cv::cvtColor(RenderTextured(model_, pose, camera_, 2), bgr, cv::COLOR_GRAY2BGR);
      writer.Write(bgr);
    }
    writer.Close();
  }
  Trajectory initial;
  initial.first_frame = 0;
  initial.poses.assign(kFrames, truth.front());  // the keyframes are the same pose
  auto mean_error = [&](double constant_velocity_weight, double limb_search_deg = 0) {
    GradientTrackerOptions options;
    options.constant_velocity_weight = constant_velocity_weight;
    options.limb_search_deg = limb_search_deg;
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

TEST(PoseOffset, RecoversTheIncrementBetweenTwoPoses) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PoseParameterization param(DofMask::Full3d());
  Eigen::VectorXd x(param.num_parameters());
  for (int i = 0; i < x.size(); ++i) x[i] = 0.05 * std::sin(1.3 * i + 0.4);
  const BodyPose from = StandingPose();
  const Eigen::VectorXd recovered = PoseOffset(param, model, from, param.Apply(from, x));
  EXPECT_LT((recovered - x).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(GradientTrackerOptions, CheckRejectsBadValues) {
  GradientTrackerOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why));
  options.finest_level = options.pyramid_levels;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("finest_level"), std::string::npos);
  options = GradientTrackerOptions();
  options.max_iterations = 0;
  EXPECT_FALSE(options.Check(nullptr));
  options = GradientTrackerOptions();
  options.anchor_levels = options.pyramid_levels + 1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("anchor_levels"), std::string::npos);
  options = GradientTrackerOptions();
  options.limb_search_step_deg = 0;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("limb_search"), std::string::npos);
  options = GradientTrackerOptions();
  options.constant_velocity_weight = 1.5;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("constant_velocity_weight"), std::string::npos);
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
  const GradientTrackerOptions options;  // residual power 4: (15 / 5)^4 = 81 to 1
  const BodyPose mid = BlendPasses(p.f, p.b, p.fs, p.bs, 0.5, options);
  EXPECT_NEAR(p.ThighAngle(mid), 0.3 + 0.5 / 82, 1e-9);
  // The distance weights alone split it evenly.
  GradientTrackerOptions plain;
  plain.blend_residual_power = 0;
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 0.5, plain)), 0.55, 1e-9);
  // Parts both passes fit equally keep the distance share (here both poses agree there).
  EXPECT_LT(mid.rotation[Index(Part::kRThigh)].angularDistance(p.b.rotation[Index(Part::kRThigh)]),
            1e-12);
}

TEST(BlendPasses, KeyframesStayExactAndFewPixelsKeepTheDistanceShare) {
  TwoPasses p;
  const GradientTrackerOptions options;
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 0.0, options)), 0.8, 1e-12);
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 1.0, options)), 0.3, 1e-12);
  // A leg with 2 pixels of 16 * 500 (below blend_min_subtree_fraction): its residual says nothing.
  for (Part part : {Part::kLThigh, Part::kLShin, Part::kLFoot})
    p.fs.part_pixels[Index(part)] = p.bs.part_pixels[Index(part)] = 0;
  p.fs.part_pixels[Index(Part::kLFoot)] = p.bs.part_pixels[Index(Part::kLFoot)] = 2;
  EXPECT_NEAR(p.ThighAngle(BlendPasses(p.f, p.b, p.fs, p.bs, 0.25, options)), 0.675, 1e-9);
}

}  // namespace
}  // namespace vmocap
