// The track job: result.json's frames, the refinement's pyramid, the options' derived fields and
// checks, and RunTrack end to end on a tiny clip (its frames and stages).
#include "vmocap/pipeline/track_pipeline.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "vmocap/core/error.h"
#include "vmocap/pipeline/track_stages.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/trajectory/keyframe_fit.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

TEST(MotionFromTrajectory, GivesAllLandmarksProjected) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Trajectory t;
  t.first_frame = 5;
  t.poses.resize(3);
  const MotionFile m = MotionFromTrajectory(model, camera, t, "v.mp4", 25, {1, 2, 3}, {});
  ASSERT_EQ(m.frames.size(), 3u);
  EXPECT_EQ(m.frames[0].frame, 5);
  EXPECT_EQ(m.width, 320);
  EXPECT_DOUBLE_EQ(*m.frames[2].residual, 3);
  EXPECT_FALSE(m.frames[0].confidence.has_value());
  ASSERT_TRUE(m.frames[0].joints3d.has_value());
  const Eigen::Vector3d head = (*m.frames[0].joints3d)[Index(Landmark::kHeadTop)];
  EXPECT_LT((m.frames[0].joints[Index(Landmark::kHeadTop)] - camera.Project(head)).norm(), 1e-12);
}

TEST(MotionFromTrajectory, MarksWhatTheModelHides) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Trajectory t;
  t.poses.resize(2);
  // A side view facing image left: the subject's right side is the far side.
  t.poses[0].root_position = Eigen::Vector3d(0, 0.1, 4.0);
  t.poses[0].rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kImageLeft));
  // The same pose beside the image.
  t.poses[1] = t.poses[0];
  t.poses[1].root_position.x() = 10.0;
  const MotionFile m = MotionFromTrajectory(model, camera, t, "v.mp4", 25);
  ASSERT_TRUE(m.frames[0].visible.has_value() && m.frames[1].visible.has_value());
  const auto& side = *m.frames[0].visible;
  for (Landmark l : {Landmark::kHeadTop, Landmark::kLShoulder, Landmark::kLElbow, Landmark::kLKnee})
    EXPECT_TRUE(side[Index(l)]) << LandmarkName(l);
  for (Landmark l : {Landmark::kRShoulder, Landmark::kRElbow, Landmark::kRHip, Landmark::kRKnee})
    EXPECT_FALSE(side[Index(l)]) << LandmarkName(l);
  for (bool v : *m.frames[1].visible) EXPECT_FALSE(v);
}

TEST(HoldRefinementNearStart, KeepsSmallCorrectionsAndUndoesDrift) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Trajectory start;
  start.poses.resize(16);
  for (BodyPose& p : start.poses) p.root_position = Eigen::Vector3d(0, 0, 4);
  const double body_px = 0.25 * camera.fx * 1.7;  // about the figure's height at 4 m
  // The refinement lowers the left arm a little in every frame (a correction, its wrist under 1%
  // of the body: kept) and flings it up in frame 8 (drift: undone there and 2 frames either side).
  Trajectory refined = start;
  const auto arm = [](double angle) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  };
  for (BodyPose& p : refined.poses) p.rotation[Index(Part::kLUpperArm)] = arm(0.02);
  refined.poses[8].rotation[Index(Part::kLUpperArm)] = arm(1.2);
  Trajectory held = refined;
  HoldRefinementNearStart(model, camera, start, body_px, &held);
  const auto angle = [&](int i) {
    return held.poses[i].rotation[Index(Part::kLUpperArm)].angularDistance(
        start.poses[i].rotation[Index(Part::kLUpperArm)]);
  };
  for (int i : {0, 5, 11, 15}) EXPECT_NEAR(angle(i), 0.02, 1e-9) << "frame " << i;
  for (int i : {6, 7, 8, 9, 10}) EXPECT_NEAR(angle(i), 0, 1e-9) << "frame " << i;
  // A move between 1.5% and 3% of the body (the wrist 2.3 px of 118) is faded in proportion, the
  // neighbours by as much.
  refined.poses[8].rotation[Index(Part::kLUpperArm)] = arm(0.06);
  held = refined;
  HoldRefinementNearStart(model, camera, start, body_px, &held);
  EXPECT_GT(angle(8), 0.01);
  EXPECT_LT(angle(8), 0.05);
  EXPECT_NEAR(angle(7), angle(8) * 0.02 / 0.06, 1e-6);
  EXPECT_NEAR(angle(5), 0.02, 1e-9);
  EXPECT_THROW(HoldRefinementNearStart(model, camera, start, 0, &held), std::logic_error);
}

TEST(RefinementLevels, DeepensThePyramidWithTheBodysSize) {
  // A body at most 64 px tall on the coarsest level, and never fewer than the minimum.
  auto levels = [](double body_px, int min_levels) {
    return RefinementLevels(body_px, 64, 400, min_levels).levels;
  };
  EXPECT_EQ(levels(310, 4), 4);  // the 640x480 clips
  EXPECT_EQ(levels(512, 4), 4);
  EXPECT_EQ(levels(513, 4), 5);
  EXPECT_EQ(levels(870, 4), 5);  // the shelf reach at 1920x1440: levels 1..4 solved
  EXPECT_EQ(levels(1500, 4), 6);
  EXPECT_EQ(levels(100, 1), 2);
  EXPECT_EQ(levels(0, 1), 1);
  EXPECT_EQ(RefinementLevels(1e9, 64, 400, 4).levels, 8);  // the tracker's limit
}

TEST(RefinementLevels, StopsWhereTheBodyIsStillLargeEnough) {
  auto finest = [](double body_px) { return RefinementLevels(body_px, 64, 400, 4).finest_level; };
  EXPECT_EQ(finest(310), 0);  // the 640x480 clips
  EXPECT_EQ(finest(436), 0);  // the walk at 1920x1440
  EXPECT_EQ(finest(799), 0);
  EXPECT_EQ(finest(800), 1);
  EXPECT_EQ(finest(870), 1);  // the shelf reach at 1920x1440
  EXPECT_EQ(finest(1600), 2);
  // At least min_levels levels are solved from the finest one.
  const RefinementPyramid p = RefinementLevels(1600, 64, 400, 4);
  EXPECT_EQ(p.levels - p.finest_level, 4);
  EXPECT_EQ(p.levels, 6);
}

TEST(RefinementLevels, KeepsWhatTheCallerGives) {
  // A finest level given stays where the body would allow a finer or a coarser one.
  const RefinementPyramid finest = RefinementLevels(310, 64, 400, 2, std::nullopt, 2);
  EXPECT_EQ(finest.finest_level, 2);
  EXPECT_EQ(finest.levels, 4);
  EXPECT_EQ(RefinementLevels(1600, 64, 400, 4, std::nullopt, 0).finest_level, 0);
  // Levels given: kept, and the derived finest level stays below them.
  const RefinementPyramid levels = RefinementLevels(1600, 64, 400, 4, 2);
  EXPECT_EQ(levels.levels, 2);
  EXPECT_EQ(levels.finest_level, 1);
  const RefinementPyramid both = RefinementLevels(1600, 64, 400, 4, 7, 3);
  EXPECT_EQ(both.levels, 7);
  EXPECT_EQ(both.finest_level, 3);
}

// A fitted body whose keyframe landmarks span `extent_px` pixels.
FittedBody BodyOfExtent(double extent_px) {
  KeyframeFit fit;
  FittedKeyframe kf;
  for (auto& p : kf.pixel) p = Eigen::Vector2d(10, 10);
  kf.pixel[0].y() += extent_px;
  fit.keyframes.push_back(kf);
  return FittedBody{fit, BodyModel(BodyDimensions::ForHeight(1.7)), 0};
}

TEST(SetupRefinement, DerivesWhatTheCallerLeftUnset) {
  TrackOptions options;
  RefinementSetup setup = SetupRefinement(BodyOfExtent(870), {}, options);
  EXPECT_EQ(setup.options.pyramid.levels, 5);  // the shelf reach at 1920x1440
  EXPECT_EQ(setup.options.pyramid.finest_level, 1);
  EXPECT_EQ(setup.options.constant_velocity_weight, RefineOptions{}.constant_velocity_weight);
  options.init = InitialTrajectoryKind::kLinear;
  EXPECT_EQ(SetupRefinement(BodyOfExtent(870), {}, options).options.constant_velocity_weight, 1.0);
}

TEST(SetupRefinement, KeepsWhatTheCallerSet) {
  TrackOptions options;
  options.init = InitialTrajectoryKind::kLinear;
  options.pyramid_levels = 3;
  options.finest_level = 0;
  options.constant_velocity_weight = 0.25;
  const RefinementSetup setup = SetupRefinement(BodyOfExtent(870), {}, options);
  EXPECT_EQ(setup.options.pyramid.levels, 3);
  EXPECT_EQ(setup.options.pyramid.finest_level, 0);
  EXPECT_EQ(setup.options.constant_velocity_weight, 0.25);
}

TEST(FitOptionsFor, FitsIn3dFor3dMotion) {
  TrackOptions options;
  EXPECT_EQ(FitOptionsFor(options).mode, MotionMode::kPlanar);
  options.mode = MotionMode::k3d;
  EXPECT_EQ(FitOptionsFor(options).mode, MotionMode::k3d);
}

TEST(CameraFor, TheFieldOfViewSetsTheFocalLengthWhereTheKeysGiveNoCamera) {
  KeysFile keys;
  EXPECT_EQ(CameraFor(keys, 640, 480, std::nullopt).fx, PinholeCamera::Default(640, 480).fx);
  EXPECT_NEAR(CameraFor(keys, 640, 480, 90.0).fx, 320.0, 1e-9);
  keys.camera = CameraIntrinsics{500, 500, 300, 200};
  EXPECT_EQ(CameraFor(keys, 640, 480, 90.0).fx, 500);
}

TEST(TrackOptions, CheckRejectsFieldsTheOptionalsStandFor) {
  TrackOptions{}.Check();
  TrackOptions options;
  options.refinement.pyramid.levels = 6;  // would be replaced: set options.pyramid_levels
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.refinement.constant_velocity_weight = 1;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.fit.mode = MotionMode::k3d;  // set options.mode
  EXPECT_THROW(options.Check(), std::logic_error);
}

TEST(TrackOptions, CheckRejectsValuesOutOfRange) {
  TrackOptions options;
  options.pyramid_levels = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.pyramid_levels = 3;
  options.finest_level = 3;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.constant_velocity_weight = 1.5;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.init = InitialTrajectoryKind::kLinear;
  options.given_tracks = [](TrackedPoint, int) { return std::optional<GivenTrackSample>(); };
  EXPECT_THROW(options.Check(), std::logic_error);
  // The detector trajectory needs detections, and only it takes them.
  options = {};
  options.init = InitialTrajectoryKind::kDetector;
  EXPECT_THROW(options.Check(), std::logic_error);
  options.detections.push_back({});
  EXPECT_NO_THROW(options.Check());
  options.init = InitialTrajectoryKind::kTemplateIk;
  EXPECT_THROW(options.Check(), std::logic_error);
  EXPECT_STREQ(InitialTrajectoryName(InitialTrajectoryKind::kDetector), "detector");
}

TEST(TrackStageName, NamesTheProgressLines) {
  EXPECT_STREQ(TrackStageName(TrackStage::kFit), "fit");
  EXPECT_STREQ(TrackStageName(TrackStage::kMatch), "track");
  EXPECT_STREQ(TrackStageName(TrackStage::kInitial), "initial");
  EXPECT_STREQ(TrackStageName(TrackStage::kRefine), "refine");
  EXPECT_STREQ(TrackStageName(TrackStage::kRematch), "retrack");
  EXPECT_STREQ(TrackStageName(TrackStage::kOutput), "output");
}

// A grey 160x120 clip of `frames` frames and keys with the landmarks of `pose` (default: a standing
// body) at `keyframes`.
struct TinyClip {
  std::filesystem::path video;
  KeysFile keys;
  int num_frames = 0;
  TinyClip(const std::string& name,
           int frames,
           const std::vector<int>& keyframes,
           BodyPose pose = StandingPose())
      : num_frames(frames) {
    video = std::filesystem::path(testing::TempDir()) /
            (name + "_" + std::to_string(::getpid()) + ".mp4");
    VideoWriter writer(video, 160, 120, 25);
    for (int i = 0; i < frames; ++i)
      writer.Write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 100, 110)));
    writer.Close();
    const BodyModel model(BodyDimensions::ForHeight(1.7));
    const PinholeCamera camera = PinholeCamera::Default(160, 120);
    BodyKinematics k;
    ForwardKinematics(model, pose, &k);
    const Landmarks3d p = LandmarkPositions(model, k);
    for (int frame : keyframes) {
      Keyframe kf;
      kf.frame = frame;
      for (int l = 0; l < kNumLandmarks; ++l) kf.joints[l] = camera.Project(p[l]);
      keys.keyframes.push_back(kf);
    }
  }
  ~TinyClip() { std::filesystem::remove(video); }
  static BodyPose StandingPose() {
    BodyPose pose;
    pose.root_position = Eigen::Vector3d(0, 0.1, 3.5);
    return pose;
  }
};

TEST(RunTrack, OneKeyframeCoversTheRestOfTheVideo) {
  const TinyClip clip("vmocap_pipeline_one_key", 8, {3});
  TrackOptions options;
  options.init = InitialTrajectoryKind::kLinear;
  options.refine = false;
  const TrackResult result = RunTrack(clip.video, clip.keys, "keys.json", options);
  ASSERT_EQ(result.motion.frames.size(), 5u);  // frames 3..7
  EXPECT_EQ(result.motion.frames.front().frame, 3);
  EXPECT_EQ(result.motion.frames.back().frame, 7);
  EXPECT_LT(result.fit.rms_px, 0.5);
  EXPECT_EQ(result.motion.width, 160);
}

TEST(Refine, HoldsADetectorTrajectorysRefinementNearIt) {
  // A detector trajectory whose frame 4 has an observation 30 px right of its left wrist: the
  // refinement alone follows it (the clip is plain grey), the held one stays within 3% of the
  // body of the trajectory.
  const TinyClip clip("vmocap_pipeline_hold", 9, {0, 8});
  TrackOptions options;
  options.mode = MotionMode::kPlanar;
  const PinholeCamera camera = PinholeCamera::Default(160, 120);
  const FittedBody body = FitBody(clip.keys, camera, "keys.json", 9, FitOptionsFor(options));
  const RefinementSetup setup = SetupRefinement(body, {}, options);
  InitialTrajectory start = LinearInitialTrajectory(body);
  const auto wrist = [&](const BodyPose& pose) {
    return LandmarkPixels(body.model, camera, pose)[Index(Landmark::kLWrist)];
  };
  DetectorTrajectoryStats stats;
  stats.targets.resize(start.trajectory.poses.size());
  const LandmarkAnchor& anchor = body.model.anchor(Landmark::kLWrist);
  stats.targets[4] = {
      {anchor.part, anchor.point_in_part, wrist(start.trajectory.at(4)) + Eigen::Vector2d(30, 0)}};
  start.detector = stats;
  VideoReader video(clip.video);
  const RefinedTrajectory alone = RefineTrajectory(video,
                                                   body.model,
                                                   camera,
                                                   setup.mask,
                                                   start.trajectory,
                                                   setup.keyframes,
                                                   setup.options,
                                                   {},
                                                   &stats.targets);
  const double body_px = 0.25 * camera.fx * 1.7 * 4 / 3.5;  // the figure's height at 3.5 m
  const double followed = (wrist(alone.trajectory.at(4)) - wrist(start.trajectory.at(4))).norm();
  EXPECT_GT(followed, 0.03 * body_px);
  const TrackedMotion held = Refine(video, body, camera, setup, start);
  EXPECT_LE((wrist(held.trajectory.at(4)) - wrist(start.trajectory.at(4))).norm(),
            0.03 * body_px + 1e-6);
}

// The stages `options` runs on `clip`, each once per run of consecutive reports.
std::vector<TrackStage> StagesRun(const TinyClip& clip, const TrackOptions& options) {
  std::vector<TrackStage> stages;
  RunTrack(clip.video, clip.keys, "keys.json", options, [&](TrackStage stage, int, int) {
    if (stages.empty() || stages.back() != stage) stages.push_back(stage);
  });
  return stages;
}

TEST(RunTrack, ReportsItsStagesInOrder) {
  using S = TrackStage;
  const TinyClip clip("vmocap_pipeline_stages", 6, {0, 5});
  TrackOptions options;
  options.init = InitialTrajectoryKind::kLinear;
  options.refine = false;
  EXPECT_EQ(StagesRun(clip, options), (std::vector<S>{S::kFit, S::kInitial, S::kOutput}));
  options.refine = true;
  EXPECT_EQ(StagesRun(clip, options),
            (std::vector<S>{S::kFit, S::kInitial, S::kRefine, S::kOutput}));
  options.init = InitialTrajectoryKind::kTemplateIk;
  EXPECT_EQ(StagesRun(clip, options),
            (std::vector<S>{
                S::kFit, S::kMatch, S::kInitial, S::kRefine, S::kRematch, S::kRefine, S::kOutput}));
  options.final_tracks = true;  // the tracks matched once more, along the final model
  EXPECT_EQ(StagesRun(clip, options),
            (std::vector<S>{S::kFit,
                            S::kMatch,
                            S::kInitial,
                            S::kRefine,
                            S::kRematch,
                            S::kRefine,
                            S::kRematch,
                            S::kOutput}));
}

TEST(RunTrack, TimesTheStagesThatRanWithinTheWholeRun) {
  const TinyClip clip("vmocap_pipeline_timing", 6, {0, 5});
  TrackOptions options;
  options.init = InitialTrajectoryKind::kTemplateIk;
  const TrackTiming t = RunTrack(clip.video, clip.keys, "keys.json", options).timing;
  auto stage = [&](TrackStage s) { return t.stage_s[static_cast<int>(s)]; };
  double sum = 0;
  for (double s : t.stage_s) {
    EXPECT_GT(s, 0);  // template-ik + refine runs every stage
    sum += s;
  }
  EXPECT_LE(sum, t.total_s);
  EXPECT_GT(t.decode_s, 0);
  EXPECT_LT(t.decode_s,
            stage(TrackStage::kMatch) + stage(TrackStage::kRefine) + stage(TrackStage::kRematch));
  options.init = InitialTrajectoryKind::kLinear;
  options.refine = false;
  const TrackTiming linear = RunTrack(clip.video, clip.keys, "keys.json", options).timing;
  EXPECT_EQ(linear.stage_s[static_cast<int>(TrackStage::kMatch)], 0);
  EXPECT_EQ(linear.stage_s[static_cast<int>(TrackStage::kRefine)], 0);
  EXPECT_EQ(linear.decode_s, 0);  // no stage read a frame
}

TEST(RunTrack, KeyframeBeyondTheVideoIsAnInputErrorNamingTheKeys) {
  const TinyClip clip("vmocap_pipeline_beyond", 4, {0, 9});
  try {
    RunTrack(clip.video, clip.keys, "my_keys.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "my_keys.json");
  }
}

// The depth side of `part` at `frame` in result.json's keyframe_depth, "" where none is given.
std::string DepthSideIn(const nlohmann::json& result, int frame, const char* part) {
  for (const nlohmann::json& k : result.at("keyframe_depth")) {
    if (k.at("frame") == frame) return k.at("depth").value(part, "");
  }
  ADD_FAILURE() << "no keyframe_depth entry for frame " << frame;
  return "";
}

TEST(RunTrack, In3dResultJsonGivesTheChosenDepthSidesAndAHintFlipsThem) {
  // Both forearms turned half out of the image plane: each could point toward or away.
  BodyPose pose = TinyClip::StandingPose();
  pose.rotation[Index(Part::kRForearm)] = Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitX());
  pose.rotation[Index(Part::kLForearm)] = Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitX());
  TinyClip clip("vmocap_pipeline_depth", 6, {0, 5}, pose);
  TrackOptions options;
  options.init = InitialTrajectoryKind::kLinear;
  options.refine = false;
  options.mode = MotionMode::k3d;
  const nlohmann::json chosen =
      nlohmann::json::parse(MotionToJson(RunTrack(clip.video, clip.keys, "k", options).motion));
  ASSERT_EQ(chosen.at("keyframe_depth").size(), 2u);
  const std::string side = DepthSideIn(chosen, 0, "r_forearm");
  ASSERT_TRUE(side == "toward" || side == "away") << side;
  EXPECT_EQ(DepthSideIn(chosen, 5, "r_forearm"), side);

  // A hint for the other side at keyframe 0 flips that keyframe's choice.
  const DepthHint other = side == "toward" ? DepthHint::kAway : DepthHint::kToward;
  clip.keys.keyframes[0].depth[Index(Part::kRForearm)] = other;
  const nlohmann::json hinted =
      nlohmann::json::parse(MotionToJson(RunTrack(clip.video, clip.keys, "k", options).motion));
  EXPECT_EQ(DepthSideIn(hinted, 0, "r_forearm"), DepthHintName(other));

  // Planar results carry no keyframe_depth.
  options.mode = MotionMode::kPlanar;
  const nlohmann::json planar =
      nlohmann::json::parse(MotionToJson(RunTrack(clip.video, clip.keys, "k", options).motion));
  EXPECT_FALSE(planar.contains("keyframe_depth"));
}

// Planar, unrefined detector-trajectory options whose detector sees, in each of `clip`'s frames,
// the first keyframe's landmarks (score 0.9).
TrackOptions PlanarDetectorSeeingTheFirstKeyframe(const TinyClip& clip) {
  TrackOptions options;
  options.init = InitialTrajectoryKind::kDetector;
  options.refine = false;
  options.mode = MotionMode::kPlanar;
  for (int f = 0; f < clip.num_frames; ++f) {
    LandmarkObservation o;
    o.frame = f;
    for (int l = 0; l < kNumLandmarks; ++l)
      o.joints[l] = ObservedLandmark{*clip.keys.keyframes[0].joints[l], 0.9, std::nullopt};
    options.detections.push_back(o);
  }
  return options;
}

// The detector trajectory's per-landmark confidence reaches result.json, trimmed with --frames; the
// other trajectories write none.
TEST(RunTrack, ResultJsonCarriesTheDetectorsLandmarkConfidenceInStepWithTheFrames) {
  TinyClip clip("vmocap_pipeline_landmark_confidence", 6, {0, 5}, TinyClip::StandingPose());
  TrackOptions options = PlanarDetectorSeeingTheFirstKeyframe(clip);
  for (LandmarkObservation& o : options.detections)
    o.joints[Index(Landmark::kRWrist)]->score = 0.1 * o.frame;  // a wrist ever surer
  const MotionFile all = RunTrack(clip.video, clip.keys, "k", options).motion;
  ASSERT_EQ(all.frames.size(), 6u);
  for (const MotionFrame& f : all.frames) ASSERT_TRUE(f.landmark_confidence.has_value()) << f.frame;
  EXPECT_EQ((*all.frames[0].landmark_confidence)[Index(Landmark::kRWrist)], 1);  // keyed
  const auto wrist = [](const MotionFrame& f) {
    return (*f.landmark_confidence)[Index(Landmark::kRWrist)];
  };
  EXPECT_LT(wrist(all.frames[1]), wrist(all.frames[2]));
  EXPECT_LT(wrist(all.frames[2]), wrist(all.frames[4]));
  options.output_frames = FrameRange{2, 4};
  const MotionFile part = RunTrack(clip.video, clip.keys, "k", options).motion;
  ASSERT_EQ(part.frames.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(part.frames[i].frame, 2 + i);
    EXPECT_EQ(*part.frames[i].landmark_confidence, *all.frames[2 + i].landmark_confidence);
  }
  options.output_frames.reset();
  options.init = InitialTrajectoryKind::kLinear;
  options.detections.clear();
  for (const MotionFrame& f : RunTrack(clip.video, clip.keys, "k", options).motion.frames)
    EXPECT_FALSE(f.landmark_confidence.has_value()) << f.frame;
}

// A side view mid-stride, its legs apart; keyframes at 0 and 5, the detector seeing the truth.
TEST(RunTrack, ResultJsonNamesTheKeyframesWhoseLegsTheDetectorSeesTheOtherWayRound) {
  BodyPose stride = TinyClip::StandingPose();
  stride.rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kImageLeft));
  stride.rotation[Index(Part::kLThigh)] = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitX());
  stride.rotation[Index(Part::kRThigh)] = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX());
  TinyClip clip("vmocap_pipeline_side_doubts", 6, {0, 5}, stride);
  TrackOptions options = PlanarDetectorSeeingTheFirstKeyframe(clip);
  const auto doubts = [&](const KeysFile& keys, const TrackOptions& o) {
    return nlohmann::json::parse(MotionToJson(RunTrack(clip.video, keys, "k", o).motion))
        .value("keyframe_side_doubts", nlohmann::json::array());
  };
  EXPECT_TRUE(doubts(clip.keys, options).empty());
  // The last keyframe's legs keyed on the other side: named, and left out of an output that ends
  // before it.
  KeysFile swapped = clip.keys;
  for (Landmark l : {Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe}) {
    std::swap(swapped.keyframes[1].joints[Index(l)],
              swapped.keyframes[1].joints[Index(MirrorLandmark(l))]);
  }
  const nlohmann::json found = doubts(swapped, options);
  ASSERT_EQ(found.size(), 1u) << found;
  EXPECT_EQ(found[0].at("frame"), 5);
  EXPECT_EQ(found[0].at("limb"), "legs");
  options.output_frames = FrameRange{0, 3};
  EXPECT_TRUE(doubts(swapped, options).empty());
}

}  // namespace
}  // namespace vmocap
