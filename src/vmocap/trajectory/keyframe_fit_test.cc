// Tests of FitKeyframes: facings, shared lengths, the 3D refit, excluded and unseen limbs.
#include "vmocap/trajectory/keyframe_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/limb_symmetry.h"

namespace vmocap {
namespace {

// A non-nominal person: the fit must recover proportions, not assume them.
BodyDimensions TestPerson() {
  BodyDimensions d = BodyDimensions::ForHeight(1.62);
  d.upper_arm *= 1.06;
  d.thigh *= 0.95;
  d.chest *= 1.04;
  return d;
}

// A side-view pose (walking mid-stride), rotations about the body's x axis (flexion), facing
// `facing`.
BodyPose SideViewPose(Facing facing, double phase, double depth_m) {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.3 * phase, 0.1, depth_m);
  pose.rotation[0] = Eigen::Quaterniond(FacingRotation(facing));
  auto flex = [&](Part p, double angle) {
    pose.rotation[Index(p)] = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX());
  };
  flex(Part::kChest, -0.1);
  flex(Part::kLThigh, -0.4 * phase);
  flex(Part::kLShin, 0.3 + 0.2 * phase);
  flex(Part::kLFoot, -0.1);
  flex(Part::kRThigh, 0.4 * phase);
  flex(Part::kRShin, 0.5);
  flex(Part::kLUpperArm, 0.3 * phase);
  flex(Part::kLForearm, -0.5);
  flex(Part::kRUpperArm, -0.3 * phase);
  flex(Part::kRForearm, -0.3);
  flex(Part::kRHand, 0.2);
  return pose;
}

// A front-view pose (jumping jack), rotations about the body's z axis (abduction).
BodyPose FrontViewPose(Facing facing, double spread) {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(-0.1, 0.05, 3.2);
  pose.rotation[0] = Eigen::Quaterniond(FacingRotation(facing)) *
                     Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ());
  auto abduct = [&](Part p, double angle) {
    pose.rotation[Index(p)] = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ());
  };
  abduct(Part::kLUpperArm, -2.0 * spread);
  abduct(Part::kRUpperArm, 2.0 * spread);
  abduct(Part::kLForearm, -0.3 * spread);
  abduct(Part::kLThigh, -0.3 * spread);
  abduct(Part::kRThigh, 0.3 * spread);
  abduct(Part::kHead, 0.1);
  return pose;
}

// keys.json content: every landmark of `poses` projected by `camera`.
KeysFile KeysOf(const BodyModel& model,
                const PinholeCamera& camera,
                const std::vector<BodyPose>& poses) {
  KeysFile keys;
  for (size_t i = 0; i < poses.size(); ++i) {
    BodyKinematics k;
    ForwardKinematics(model, poses[i], &k);
    const Landmarks3d p = LandmarkPositions(model, k);
    Keyframe kf;
    kf.frame = static_cast<int>(10 * i);
    for (int l = 0; l < kNumLandmarks; ++l) kf.joints[l] = camera.Project(p[l]);
    keys.keyframes.push_back(kf);
  }
  return keys;
}

void ExpectReproduces(const KeysFile& keys, const KeyframeFit& fit, double tolerance_px) {
  ASSERT_EQ(fit.keyframes.size(), keys.keyframes.size());
  for (size_t i = 0; i < keys.keyframes.size(); ++i) {
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (!fit.keyframes[i].measured[l]) continue;
      EXPECT_LT((fit.keyframes[i].pixel[l] - *keys.keyframes[i].joints[l]).norm(), tolerance_px)
          << "keyframe " << i << " " << LandmarkName(LandmarkAt(l));
    }
  }
}

class FitFacing : public testing::TestWithParam<Facing> {};

TEST_P(FitFacing, SideViewReproducesLandmarksAndFindsTheFacing) {
  const Facing facing = GetParam();
  if (facing == Facing::kCamera || facing == Facing::kAway) GTEST_SKIP() << "front views below";
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  const KeysFile keys =
      KeysOf(model, camera, {SideViewPose(facing, 1, 4.0), SideViewPose(facing, -1, 3.8)});
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json");
  ExpectReproduces(keys, fit, 0.5);
  EXPECT_LT(fit.rms_px, 0.05);
  for (const FittedKeyframe& kf : fit.keyframes)
    EXPECT_EQ(kf.facing, facing) << FacingName(kf.facing);
  EXPECT_NEAR(fit.dimensions.Height(), 1.7, 1e-9);
  // Proportions recovered (the scale is fixed to 1.7 m, so compare ratios).
  const BodyDimensions truth = TestPerson();
  EXPECT_NEAR(fit.dimensions.thigh / fit.dimensions.shin, truth.thigh / truth.shin, 0.01);
  EXPECT_NEAR(
      fit.dimensions.upper_arm / fit.dimensions.forearm, truth.upper_arm / truth.forearm, 0.01);
}

TEST_P(FitFacing, FrontViewReproducesLandmarksAndFindsTheFacing) {
  const Facing facing = GetParam();
  if (facing == Facing::kImageLeft || facing == Facing::kImageRight)
    GTEST_SKIP() << "side views above";
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  const KeysFile keys =
      KeysOf(model, camera, {FrontViewPose(facing, 0.1), FrontViewPose(facing, 0.9)});
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json");
  ExpectReproduces(keys, fit, 0.5);
  EXPECT_LT(fit.rms_px, 0.05);
  for (const FittedKeyframe& kf : fit.keyframes)
    EXPECT_EQ(kf.facing, facing) << FacingName(kf.facing);
}

INSTANTIATE_TEST_SUITE_P(
    AllFacings,
    FitFacing,
    testing::Values(Facing::kCamera, Facing::kAway, Facing::kImageLeft, Facing::kImageRight));

TEST(FitKeyframes, ArmsOverheadInAFrontViewFaceTheCamera) {
  // Frame 64 of vmocap synth's CMU 14_14 jumping jacks (front view, 640x480): arms overhead, the
  // feet pointing at the camera. The facing away from the camera reprojects far worse (35 px RMS)
  // but was chosen while the anatomical penalty was added to every facing's RMS (the camera
  // facing's foreshortened feet turned 2.5 rad); the joint fit then shrank the hips. The landmarks
  // come from the CMU skeleton, not the body model, so a few px remain (the chest mark sits 10 px
  // lower on that skeleton).
  const std::vector<std::pair<std::string, Eigen::Vector2d>> landmarks = {
      {"chest", {318.90, 209.78}},      {"head_top", {322.18, 130.98}},
      {"l_ankle", {390.74, 391.35}},    {"l_elbow", {410.73, 141.14}},
      {"l_hand_tip", {385.60, 96.86}},  {"l_hip", {340.29, 254.42}},
      {"l_knee", {374.29, 338.86}},     {"l_shoulder", {360.45, 178.93}},
      {"l_toe", {392.39, 406.10}},      {"l_wrist", {389.89, 104.69}},
      {"neck", {320.32, 169.44}},       {"pelvis", {322.16, 255.79}},
      {"r_ankle", {254.91, 389.99}},    {"r_elbow", {223.48, 146.58}},
      {"r_hand_tip", {248.51, 102.96}}, {"r_hip", {303.98, 257.17}},
      {"r_knee", {283.03, 345.82}},     {"r_shoulder", {279.62, 176.24}},
      {"r_toe", {260.75, 410.36}},      {"r_wrist", {239.71, 106.99}}};
  KeysFile keys;
  Keyframe keyframe;
  keyframe.frame = 64;
  for (const auto& [name, pixel] : landmarks)
    keyframe.joints[Index(*LandmarkFromName(name))] = pixel;
  keys.keyframes.push_back(keyframe);
  const KeyframeFit fit = FitKeyframes(keys, PinholeCamera::Default(640, 480), "keys.json");
  EXPECT_EQ(fit.keyframes[0].facing, Facing::kCamera) << FacingName(fit.keyframes[0].facing);
  EXPECT_LT(fit.rms_px, 1.5);  // measured 0.98 (9.77 facing away)
  // The hips stay apart as keyed (36 px), not shrunk onto the pelvis.
  const auto& px = fit.keyframes[0].pixel;
  EXPECT_NEAR((px[Index(Landmark::kLHip)] - px[Index(Landmark::kRHip)]).norm(), 36.4, 4.0);
}

TEST(FitKeyframes, AForeshortenedForearmTurnsOutOfThePlaneIn3d) {
  // Front view; in the second keyframe the left elbow flexes 70 degrees, the hand toward the
  // camera: in the image plane only a shorter forearm could reach the keyed wrist, and the first
  // keyframe shows the forearm's full length. Fitted in 3D, both reproject exactly, and the
  // elbow's limit puts the hand in front of the elbow.
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyPose flexed = FrontViewPose(Facing::kCamera, 0.1);
  flexed.rotation[Index(Part::kLForearm)] = Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX());
  const KeysFile keys = KeysOf(model, camera, {FrontViewPose(Facing::kCamera, 0.1), flexed});
  const KeyframeFit planar = FitKeyframes(keys, camera, "keys.json");
  EXPECT_GT(planar.keyframes[1].rms_px, 1.0);
  KeyframeFitOptions options;
  options.mode = MotionMode::k3d;
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json", options);
  ExpectReproduces(keys, fit, 0.5);
  EXPECT_EQ(fit.keyframes[1].depth[Index(Part::kLForearm)], DepthHint::kToward);
}

TEST(FitKeyframes, AHintFlipsAForearmToTheOtherDepthSide) {
  // As above; hinted "away", the forearm points away from the camera and still reproduces.
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyPose flexed = FrontViewPose(Facing::kCamera, 0.1);
  flexed.rotation[Index(Part::kLForearm)] = Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX());
  KeysFile keys = KeysOf(model, camera, {FrontViewPose(Facing::kCamera, 0.1), flexed});
  keys.keyframes[1].depth[Index(Part::kLForearm)] = DepthHint::kAway;
  KeyframeFitOptions options;
  options.mode = MotionMode::k3d;
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json", options);
  EXPECT_LT(fit.keyframes[1].rms_px, 1.0);
  EXPECT_EQ(fit.keyframes[1].depth[Index(Part::kLForearm)], DepthHint::kAway);
}

TEST(FitKeyframes, SideViewsIn3dKeepHumanWidths) {
  // Side views show neither the hip nor the shoulder width (issue 19: a 3D fit of a side-view walk
  // ran to a 3.66 m hip width); the prior keeps both human, near its mean proportions (the hips'
  // 20% narrower than TestPerson's), while the keys are still reproduced.
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  const KeysFile keys =
      KeysOf(model,
             camera,
             {SideViewPose(Facing::kImageLeft, 1, 4.0), SideViewPose(Facing::kImageLeft, -1, 3.8)});
  KeyframeFitOptions options;
  options.mode = MotionMode::k3d;
  options.nominal_height_m = TestPerson().Height();
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json", options);
  EXPECT_LT(fit.rms_px, 1.0);
  const BodyDimensions truth = TestPerson();
  EXPECT_NEAR(fit.dimensions.hip_half_width / truth.hip_half_width, 1.0, 0.25);
  EXPECT_NEAR(fit.dimensions.shoulder_half_width / truth.shoulder_half_width, 1.0, 0.15);
  EXPECT_NEAR(fit.dimensions.Height(), truth.Height(), 1e-9);
}

TEST(FitKeyframes, MissingAndExcludedLandmarksAreFilledFromTheModel) {
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  KeysFile keys = KeysOf(model, camera, {SideViewPose(Facing::kImageLeft, 1, 4.0)});
  keys.exclude = {Part::kRUpperArm, Part::kRForearm, Part::kRHand};
  keys.keyframes[0].joints[Index(Landmark::kLToe)].reset();
  keys.keyframes[0].joints[Index(Landmark::kRElbow)] =
      Eigen::Vector2d(0, 0);  // excluded: must be ignored
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json");
  const FittedKeyframe& kf = fit.keyframes[0];
  EXPECT_FALSE(kf.measured[Index(Landmark::kLToe)]);
  EXPECT_FALSE(kf.measured[Index(Landmark::kRElbow)]);
  EXPECT_FALSE(kf.measured[Index(Landmark::kRShoulder)]);  // anchored on the excluded upper arm
  EXPECT_TRUE(kf.measured[Index(Landmark::kLElbow)]);
  ExpectReproduces(keys, fit, 0.5);
  for (const Eigen::Vector2d& p : kf.pixel) EXPECT_TRUE(p.allFinite());
  // The unmarked toe is filled from the model near its true place (the foot keeps its rest angle).
  BodyKinematics k;
  ForwardKinematics(model, SideViewPose(Facing::kImageLeft, 1, 4.0), &k);
  const Eigen::Vector2d true_toe =
      camera.Project(LandmarkPositions(model, k)[Index(Landmark::kLToe)]);
  EXPECT_LT((kf.pixel[Index(Landmark::kLToe)] - true_toe).norm(), 10.0);
}

TEST(FitKeyframes, AnUnseenFarLegCopiesTheNearOne) {
  // A side view whose right leg the user never keyed (hidden behind the near leg): the fit gives it
  // the left leg's pose, mirrored, so its knee bends the way the left one does.
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyPose truth = SideViewPose(Facing::kImageLeft, 1, 4.0);
  truth.rotation[Index(Part::kLShin)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX()));  // knee bent
  KeysFile keys = KeysOf(model, camera, {truth});
  for (Landmark l : {Landmark::kRKnee, Landmark::kRAnkle, Landmark::kRToe})
    keys.keyframes[0].joints[Index(l)].reset();
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json");
  const BodyPose& pose = fit.keyframes[0].pose;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Quaterniond& left = pose.rotation[Index(Part::kLThigh) + k];
    const Eigen::Quaterniond& right = pose.rotation[Index(Part::kRThigh) + k];
    EXPECT_NEAR(right.w(), left.w(), 1e-12) << k;
    EXPECT_NEAR(right.x(), left.x(), 1e-12) << k;
    EXPECT_NEAR(right.y(), -left.y(), 1e-12) << k;
    EXPECT_NEAR(right.z(), -left.z(), 1e-12) << k;
  }
  EXPECT_GT(std::abs(Eigen::AngleAxisd(pose.rotation[Index(Part::kRShin)]).angle()), 0.5);
  // An excluded far arm is not guessed from the near one (whose forearm is bent 0.5 rad).
  keys.exclude = {Part::kRUpperArm, Part::kRForearm, Part::kRHand};
  const BodyPose& kept = FitKeyframes(keys, camera, "keys.json").keyframes[0].pose;
  const Eigen::Quaterniond& near_forearm = kept.rotation[Index(Part::kLForearm)];
  EXPECT_FALSE(kept.rotation[Index(Part::kRForearm)].isApprox(
      Eigen::Quaterniond(near_forearm.w(), near_forearm.x(), -near_forearm.y(), -near_forearm.z()),
      1e-3));
}

TEST(FitKeyframes, AnArmAKeyframeShowsNoneOfCopiesItsTwinThereThoughAnotherKeyframeShowsIt) {
  // A side view: the first and last keyframes show the far (right) arm; the middle one, where the
  // near arm is raised, shows nothing of it. The far arm there takes the near arm's pose, mirrored,
  // not the joint angles of the nearest keyframe showing it (measured in keyframe_fit.cc).
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  const BodyPose first = SideViewPose(Facing::kImageLeft, 1, 4.0);
  BodyPose middle = first;
  middle.rotation[Index(Part::kLUpperArm)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitX()));  // raised forwards
  KeysFile keys = KeysOf(model, camera, {first, middle, SideViewPose(Facing::kImageLeft, -1, 3.8)});
  keys.keyframes[1].frame = 6;  // nearer the first keyframe (0) than the last (20)
  for (Landmark l : {Landmark::kRElbow, Landmark::kRWrist, Landmark::kRHandTip})
    keys.keyframes[1].joints[Index(l)].reset();
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json");
  ExpectReproduces(keys, fit, 0.5);
  const BodyPose& pose = fit.keyframes[1].pose;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Quaterniond& far = pose.rotation[Index(Part::kRUpperArm) + k];
    EXPECT_TRUE(far.isApprox(MirrorRotation(pose.rotation[Index(Part::kLUpperArm) + k]), 1e-12))
        << k;
  }
  // The nearest keyframe showing the arm holds it otherwise (the near arm is raised only here).
  EXPECT_GT(pose.rotation[Index(Part::kRUpperArm)].angularDistance(
                fit.keyframes[0].pose.rotation[Index(Part::kRUpperArm)]),
            1.0);
}

TEST(FitKeyframes, AFarLegKeyedByItsToeAloneBendsLikeTheNearOne) {
  // A side view of a squat: the far leg is hidden but for its toe. One point leaves its three
  // angles one degree of freedom, which the near leg's pose fills (not the straight rest pose).
  const BodyModel model(TestPerson());
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyPose truth = SideViewPose(Facing::kImageLeft, 0, 4.0);
  for (Part thigh : {Part::kLThigh, Part::kRThigh})
    truth.rotation[Index(thigh)] = Eigen::AngleAxisd(-0.9, Eigen::Vector3d::UnitX());
  for (Part shin : {Part::kLShin, Part::kRShin})
    truth.rotation[Index(shin)] = Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitX());
  for (Part foot : {Part::kLFoot, Part::kRFoot})
    truth.rotation[Index(foot)] = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitX());
  KeysFile keys = KeysOf(model, camera, {truth});
  const Eigen::Vector2d true_knee = *keys.keyframes[0].joints[Index(Landmark::kRKnee)];
  for (Landmark l : {Landmark::kRKnee, Landmark::kRAnkle})
    keys.keyframes[0].joints[Index(l)].reset();
  const FittedKeyframe kf = FitKeyframes(keys, camera, "keys.json").keyframes[0];
  EXPECT_LT(
      (kf.pixel[Index(Landmark::kRToe)] - *keys.keyframes[0].joints[Index(Landmark::kRToe)]).norm(),
      0.5);
  EXPECT_LT((kf.pixel[Index(Landmark::kRKnee)] - true_knee).norm(), 2.0);
}

TEST(FitKeyframes, SharedLengthsAreALeastSquaresCompromise) {
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyDimensions short_shins = TestPerson(), long_shins = TestPerson();
  short_shins.shin *= 0.9;
  long_shins.shin *= 1.1;
  KeysFile keys =
      KeysOf(BodyModel(short_shins), camera, {SideViewPose(Facing::kImageLeft, 1, 4.0)});
  const KeysFile other =
      KeysOf(BodyModel(long_shins), camera, {SideViewPose(Facing::kImageLeft, -1, 4.0)});
  keys.keyframes.push_back(other.keyframes[0]);
  keys.keyframes.back().frame = 20;
  const KeyframeFit fit = FitKeyframes(keys, camera, "keys.json");
  const double ratio = fit.dimensions.shin / fit.dimensions.thigh;
  EXPECT_GT(ratio, short_shins.shin / short_shins.thigh);
  EXPECT_LT(ratio, long_shins.shin / long_shins.thigh);
  EXPECT_GT(fit.rms_px, 0.5);  // the disagreement cannot be fitted away
}

TEST(KeyframeFitOptions, CheckNamesTheFieldOutOfRange) {
  KeyframeFitOptions options;
  EXPECT_NO_THROW(options.Check());
  options.max_iterations = -1;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.nominal_height_m = 0;
  EXPECT_THAT([&] { options.Check(); },
              testing::ThrowsMessage<std::logic_error>(testing::HasSubstr("nominal_height_m = 0")));
}

TEST(FitKeyframes, TooFewLandmarksIsAnInputErrorNamingTheKeyframe) {
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  KeysFile keys;
  Keyframe kf;
  kf.frame = 12;
  kf.joints[Index(Landmark::kHeadTop)] = Eigen::Vector2d(300, 100);
  kf.joints[Index(Landmark::kLWrist)] = Eigen::Vector2d(330, 250);
  kf.joints[Index(Landmark::kRWrist)] = Eigen::Vector2d(280, 250);
  keys.keyframes.push_back(kf);
  try {
    FitKeyframes(keys, camera, "my_keys.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "my_keys.json");
    EXPECT_NE(std::string(e.what()).find("frame 12"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vmocap
