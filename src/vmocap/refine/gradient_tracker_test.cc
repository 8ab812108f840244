// Tests of GradientTracker's frame step: known motions recovered, the limb search, determinism,
// the analytic Jacobian against finite differences, the anchor, PoseOffset.
#include "vmocap/refine/gradient_tracker.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vmocap/refine/testing/refine_test_support.h"
#include "vmocap/refine/testing/textured_body.h"

namespace vmocap {
namespace {

using testing::LandmarkError;
using testing::RenderTexturedBody;
using testing::StandingPose;

class GradientTrackerTest : public testing::RefineTest {};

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

TEST_F(GradientTrackerTest, RecoversAKnownPlanarMotionToATenthOfAPixel) {
  const DofMask mask = DofMask::Planar();
  RefineOptions options;
  GradientTracker tracker(model_, camera_, mask, options);
  const BodyPose start = StandingPose();
  const BodyPose truth = MovedPose(tracker.parameterization(), start);
  const auto [initial_mean, initial_max] = LandmarkError(model_, camera_, start, truth);
  ASSERT_GT(initial_mean, 2.0);  // the motion is several pixels

  ImagePyramid reference, target;
  reference.Build(RenderTexturedBody(model_, start, camera_), options.pyramid.levels);
  target.Build(RenderTexturedBody(model_, truth, camera_), options.pyramid.levels);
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
  RefineOptions options;
  // The search's default level (half resolution) leaves a 320x240 forearm too few pixels.
  options.limb_search.level_offset = 0;
  reference.Build(RenderTexturedBody(model_, start, camera_), options.pyramid.levels);
  target.Build(RenderTexturedBody(model_, truth, camera_), options.pyramid.levels);
  double error[2];
  for (int search = 0; search < 2; ++search) {
    options.limb_search.range_deg = search ? kLimbSearchDeg : 0.0;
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
  const RefineOptions options;
  const BodyPose start = StandingPose();
  ImagePyramid reference, target;
  const PoseParameterization param(mask);
  reference.Build(RenderTexturedBody(model_, start, camera_), options.pyramid.levels);
  target.Build(RenderTexturedBody(model_, MovedPose(param, start), camera_),
               options.pyramid.levels);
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
  RefineOptions options;
  GradientTracker tracker(model, camera, mask, options);
  const BodyPose start = StandingPose();
  BodyPose pose = start;
  pose.rotation[Index(Part::kWaist)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized()));
  pose.rotation[Index(Part::kLForearm)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.3, -0.4).normalized()));
  ImagePyramid reference, target;
  reference.Build(RenderTexturedBody(model, start, camera), options.pyramid.levels);
  target.Build(RenderTexturedBody(model, pose, camera), options.pyramid.levels);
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

// A reference pose that has drifted (the steps' accumulated error) is carried into the estimate;
// re-aligning against an anchor with an exact pose (the keyframe) removes it.
TEST_F(GradientTrackerTest, AnchorRemovesTheDriftOfTheReferencePose) {
  const DofMask mask = DofMask::Planar();
  const RefineOptions options;
  ASSERT_GT(options.anchor.levels, 0);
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
  anchor.Build(RenderTexturedBody(model_, anchor_pose, camera_), options.pyramid.levels);
  reference.Build(RenderTexturedBody(model_, reference_pose, camera_), options.pyramid.levels);
  target.Build(RenderTexturedBody(model_, truth, camera_), options.pyramid.levels);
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

// The landmarks of `pose` where `camera` sees them, as observations of weight 1.
std::vector<PixelTarget> SeenLandmarks(const BodyModel& model,
                                       const PinholeCamera& camera,
                                       const BodyPose& pose) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  std::vector<PixelTarget> seen;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const LandmarkAnchor& anchor = model.anchor(LandmarkAt(l));
    seen.push_back({anchor.part,
                    anchor.point_in_part,
                    camera.Project(k.ToCamera(anchor.part, anchor.point_in_part)),
                    1.0});
  }
  return seen;
}

// A uniform gray frame: the image gives no gradients, only the prior and the observations act.
struct BlankFrames {
  explicit BlankFrames(int levels) {
    const cv::Mat gray(testing::kHeight, testing::kWidth, CV_8U, cv::Scalar(128));
    reference.Build(gray, levels);
    target.Build(gray.clone(), levels);
  }
  ImagePyramid reference, target;
};

// Where the image shows nothing, soft observations of the landmarks move the model toward them, by
// their weight against the prior's; in the plane and in 3D.
TEST_F(GradientTrackerTest, ObservationsPullTheModelWhereTheImageShowsNothing) {
  for (const bool in_3d : {false, true}) {
    const DofMask mask = in_3d ? DofMask::Full3d() : DofMask::Planar();
    RefineOptions options;
    const BodyPose start = StandingPose();
    const PoseParameterization param(mask);
    BodyPose truth = MovedPose(PoseParameterization(DofMask::Planar()), start);
    if (in_3d) {
      // Out of the image plane too: a step toward the camera and a forearm turned in depth.
      Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
      x[param.translation_column(2)] = -0.1;
      x[param.rotation_column(Part::kRForearm, 0)] = 0.3;
      truth = param.Apply(truth, x);
    }
    const double initial_px = LandmarkError(model_, camera_, start, truth).first;
    ASSERT_GT(initial_px, 2.0);
    const std::vector<PixelTarget> seen = SeenLandmarks(model_, camera_, truth);
    const BlankFrames frames(options.pyramid.levels);
    auto track = [&](const std::vector<PixelTarget>* observations, double weight) {
      options.solve.observation_weight = weight;
      GradientTracker tracker(model_, camera_, mask, options);
      tracker.SetReference(frames.reference, start);
      BodyPose estimate = start;
      tracker.Track(frames.target, start, &estimate, observations);
      return LandmarkError(model_, camera_, estimate, truth).first;
    };
    EXPECT_NEAR(track(nullptr, 1000), initial_px, 1e-9) << "nothing seen: the prior holds";
    EXPECT_NEAR(track(&seen, 0), initial_px, 1e-9) << "weight 0: observations unused";
    const double weak_px = track(&seen, 100), strong_px = track(&seen, 1000);
    EXPECT_LT(strong_px, 0.3 * initial_px) << (in_3d ? "3D" : "planar");
    EXPECT_LT(strong_px, weak_px);
  }
}

// The depth hold: a forearm seen the same in the image whether it points toward or away from the
// camera goes to the prior's side when the hold is on, and stays put without it (the prior's own
// pull made negligible).
TEST_F(GradientTrackerTest, DepthHoldTurnsASegmentToThePriorsDepth) {
  const DofMask mask = DofMask::Full3d();
  const PoseParameterization param(mask);
  const BodyPose standing = StandingPose();
  auto forearm_turned = [&](double rad) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
    x[param.rotation_column(Part::kLForearm, 0)] = rad;
    return param.Apply(standing, x);
  };
  // The forearm's depth extent, metres (its end behind its start).
  auto depth_extent = [&](const BodyPose& pose) {
    BodyKinematics k;
    ForwardKinematics(model_, pose, &k);
    return k.ToCamera(Part::kLForearm, model_.end_in_part(Part::kLForearm)).z() -
           k.joint_position[Index(Part::kLForearm)].z();
  };
  const BodyPose start = forearm_turned(0.25), prior = forearm_turned(-0.25);
  ASSERT_LT(depth_extent(start) * depth_extent(prior), 0) << "the two sides";
  ASSERT_LT(LandmarkError(model_, camera_, start, prior).first, 1.0) << "seen alike";
  const std::vector<PixelTarget> seen = SeenLandmarks(model_, camera_, start);
  RefineOptions options;
  options.solve.prior_weight = 1e-3;
  options.solve.observation_weight = 1e6;  // the image position pinned
  const BlankFrames frames(options.pyramid.levels);
  auto track = [&](double hold) {
    options.solve.depth_hold_weight = hold;
    GradientTracker tracker(model_, camera_, mask, options);
    tracker.SetReference(frames.reference, start);
    BodyPose estimate = start;
    tracker.Track(frames.target, prior, &estimate, &seen);
    return estimate;
  };
  const BodyPose free = track(0), held = track(1e5);
  EXPECT_NEAR(depth_extent(free), depth_extent(start), 0.01);
  EXPECT_NEAR(depth_extent(held), depth_extent(prior), 0.02);
  EXPECT_LT(LandmarkError(model_, camera_, held, start).first, 1.0) << "the image position kept";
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

}  // namespace
}  // namespace vmocap
