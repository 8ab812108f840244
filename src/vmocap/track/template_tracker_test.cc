// Tests of the template tracker on generated clips: passes, fusion, loss, guided matching.
#include "vmocap/track/template_tracker.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vmocap_track_test_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Blurred uniform noise scaled to [low, high]: texture as a camera sees it.
cv::Mat Texture(int rows, int cols, double blur, int low, int high, int seed) {
  cv::Mat noise(rows, cols, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 1);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), blur);
  cv::normalize(noise, noise, low, high, cv::NORM_MINMAX);
  return noise;
}

// A clip of a textured 16 x 32 "hand" sliding over a textured background at a constant velocity,
// with an optional "body" (a differently textured rectangle) in front of it, and in
// `covered_frames` a piece of that texture over the whole hand. Truth and keys in pixels.
struct SlideClip {
  fs::path video;
  KeysFile keys;
  std::vector<Eigen::Vector2d> truth;  // the hand's centre per frame
  std::vector<bool> hidden;            // the hand entirely behind the body
  std::vector<bool> clear;             // no part of the hand behind the body
};

// The hand patch is long enough for the hand outline (wrist 6 px above the centre, tip 6 px below:
// the outline reaches 0.9 of the 12 px segment behind the centre into the "forearm").
constexpr int kWidth = 200, kHeight = 140, kHand = 16, kHandLength = 32;

SlideClip MakeSlideClip(const fs::path& dir,
                        int frames,
                        Eigen::Vector2d start,
                        Eigen::Vector2d velocity,
                        std::optional<cv::Rect> body,
                        const std::vector<int>& covered_frames = {},
                        std::optional<Eigen::Vector2d> twin_at = std::nullopt,
                        Eigen::Vector2d jump = Eigen::Vector2d::Zero(),
                        double decoy_noise = -1) {
  const cv::Mat background = Texture(kHeight, kWidth, 2.0, 40, 200, 1);
  const cv::Mat hand = Texture(kHandLength, kHand, 1.2, 0, 255, 2);
  const cv::Mat shirt = Texture(kHeight, kWidth, 4.0, 90, 150, 3);
  SlideClip clip;
  clip.video = dir / "slide.mp4";
  VideoWriter writer(clip.video, kWidth, kHeight, 30);
  // Places the hand with sub-pixel precision: its centre lands on `centre`.
  const auto place_hand = [&](const Eigen::Vector2d& centre, cv::Mat* image) {
    const cv::Mat to_image = (cv::Mat_<double>(2, 3) << 1,
                              0,
                              centre.x() - 0.5 * (kHand - 1),
                              0,
                              1,
                              centre.y() - 0.5 * (kHandLength - 1));
    cv::Mat placed, mask;
    cv::warpAffine(hand, placed, to_image, background.size(), cv::INTER_LINEAR);
    cv::warpAffine(cv::Mat::ones(kHandLength, kHand, CV_32F),
                   mask,
                   to_image,
                   background.size(),
                   cv::INTER_LINEAR);
    *image = image->mul(1 - mask) + placed.mul(mask);
  };
  // A decoy: a copy of the hand with noise of decoy_noise gray levels (sigma) left where the hand
  // starts, which jumps away by `jump` after frame 0.
  cv::Mat decoy_background = background.clone();
  if (decoy_noise >= 0) {
    place_hand(start, &decoy_background);
    const cv::Rect box(static_cast<int>(start.x()) - kHand / 2 - 1,
                       static_cast<int>(start.y()) - kHandLength / 2 - 1,
                       kHand + 2,
                       kHandLength + 2);
    cv::Mat noise(box.size(), CV_32F);
    cv::RNG rng(4);
    rng.fill(noise, cv::RNG::NORMAL, 0, decoy_noise);
    decoy_background(box) += noise;
  }
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector2d centre = start + f * velocity + (f > 0 ? jump : Eigen::Vector2d::Zero());
    cv::Mat image = (f > 0 ? decoy_background : background).clone();
    if (twin_at) place_hand(*twin_at, &image);  // the other hand, identical, standing still
    place_hand(centre, &image);
    if (body) shirt(*body).copyTo(image(*body));
    const bool covered =
        std::find(covered_frames.begin(), covered_frames.end(), f) != covered_frames.end();
    if (covered) {
      const cv::Rect box(cv::Point(static_cast<int>(centre.x()) - kHand / 2 - 4,
                                   static_cast<int>(centre.y()) - kHandLength / 2 - 4),
                         cv::Size(kHand + 8, kHandLength + 8));
      shirt(box).copyTo(image(box));
    }
    cv::Mat gray8, bgr;
    image.convertTo(gray8, CV_8U);
    cv::cvtColor(gray8, bgr, cv::COLOR_GRAY2BGR);
    writer.Write(bgr);
    const double l = centre.x() - kHand / 2.0, r = centre.x() + kHand / 2.0;
    const double t = centre.y() - kHandLength / 2.0, b = centre.y() + kHandLength / 2.0;
    clip.truth.push_back(centre);
    clip.hidden.push_back(covered || (body && l >= body->x && r <= body->x + body->width &&
                                      t >= body->y && b <= body->y + body->height));
    clip.clear.push_back(!covered && (!body || r < body->x || l > body->x + body->width ||
                                      b < body->y || t > body->y + body->height));
  }
  writer.Close();
  // Keyframes at the ends: the hand's wrist and tip around its centre, and a head and an ankle (a
  // whole-body keyframe, though the hand's outline depends on its own segment only).
  for (int f : {0, frames - 1}) {
    Keyframe k;
    k.frame = f;
    k.joints[Index(Landmark::kLWrist)] = clip.truth[f] - Eigen::Vector2d(0, 6);
    k.joints[Index(Landmark::kLHandTip)] = clip.truth[f] + Eigen::Vector2d(0, 6);
    k.joints[Index(Landmark::kHeadTop)] = Eigen::Vector2d(100, -30);
    k.joints[Index(Landmark::kLAnkle)] = Eigen::Vector2d(100, 170);
    if (twin_at) {
      k.joints[Index(Landmark::kRWrist)] = *twin_at - Eigen::Vector2d(0, 6);
      k.joints[Index(Landmark::kRHandTip)] = *twin_at + Eigen::Vector2d(0, 6);
    }
    clip.keys.keyframes.push_back(k);
  }
  return clip;
}

// Expects frame f of `track` tracked within tolerance_px of the clip's truth.
void ExpectTrackedNear(const PointTrack& track,
                       const SlideClip& clip,
                       int f,
                       double tolerance_px = 0.5) {
  EXPECT_EQ(track.state[f], TrackState::kTracked) << "frame " << f;
  EXPECT_LT((track.position[f] - clip.truth[f]).norm(), tolerance_px) << "frame " << f;
}

TEST(TemplateTracker, FollowsASlidingTextureToSubpixelAccuracy) {
  const fs::path dir = TempDir("slide");
  const SlideClip clip = MakeSlideClip(dir, 30, {30.3, 40.6}, {4.35, 1.7}, std::nullopt);
  VideoReader video(clip.video);
  const PointTracks tracks =
      TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, TemplateTrackerOptions{});
  ASSERT_EQ(tracks.first_frame, 0);
  ASSERT_EQ(tracks.last_frame, 29);
  ASSERT_EQ(tracks.tracks.size(), 1u);
  const PointTrack& track = tracks.tracks[0];
  // The outline reaches 0.9 * 12 px + radius 0.17 * 12 + 1 px from the anchor: 31 px windows.
  EXPECT_EQ(track.template_size, 31);
  double error_sum = 0;
  for (int f = 0; f < 30; ++f) {
    const double error = (track.position[f] - clip.truth[f]).norm();
    EXPECT_LT(error, 0.5) << "frame " << f;
    error_sum += error;
    if (f == 0 || f == 29) {
      EXPECT_EQ(track.state[f], TrackState::kKeyframe);
      EXPECT_EQ(track.position[f], clip.truth[f]);  // exactly through the keyframes
      EXPECT_EQ(track.confidence[f], 1.0);
    } else {
      EXPECT_EQ(track.state[f], TrackState::kTracked) << "frame " << f;
      EXPECT_GT(track.confidence[f], 0.3) << "frame " << f;
    }
  }
  EXPECT_LT(error_sum / 30, 0.2);
  fs::remove_all(dir);
}

TEST(TemplateTracker, MatchesOnACoarserPyramidLevelInFullResolutionPixels) {
  const fs::path dir = TempDir("level");
  const SlideClip clip = MakeSlideClip(dir, 30, {30.3, 40.6}, {4.35, 1.7}, std::nullopt);
  VideoReader video(clip.video);
  // The 12 px anchor segment is still 6 px at level 1 (and 3 px at level 2): matched at level 1.
  TemplateTrackerOptions options;
  options.templates.match_segment_px = 6;
  const PointTracks tracks = TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, options);
  const PointTrack& track = tracks.tracks[0];
  EXPECT_EQ(track.template_size, 31);  // the full-resolution window, as tracks.json states it
  double error_sum = 0;
  for (int f = 0; f < 30; ++f) {
    const double error = (track.position[f] - clip.truth[f]).norm();
    if (f == 0 || f == 29) {
      EXPECT_EQ(track.position[f], clip.truth[f]);
    } else {
      EXPECT_EQ(track.state[f], TrackState::kTracked) << "frame " << f;
      EXPECT_LT(error, 1.0) << "frame " << f;  // half a level-1 pixel
    }
    error_sum += error;
  }
  EXPECT_LT(error_sum / 30, 0.5);
  fs::remove_all(dir);
}

TEST(TemplateTracker, PassesRunOnThroughAKeyframeThatDoesNotGiveThePoint) {
  const fs::path dir = TempDir("middle");
  SlideClip clip = MakeSlideClip(dir, 30, {30.3, 40.6}, {4.35, 1.7}, std::nullopt);
  // A keyframe at 12 with the body but not the hand: the interval boundary there must not end the
  // hand's forward pass.
  Keyframe middle;
  middle.frame = 12;
  middle.joints[Index(Landmark::kHeadTop)] = Eigen::Vector2d(100, -30);
  middle.joints[Index(Landmark::kLAnkle)] = Eigen::Vector2d(100, 170);
  clip.keys.keyframes.insert(clip.keys.keyframes.begin() + 1, middle);
  VideoReader video(clip.video);
  const PointTracks tracks =
      TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, TemplateTrackerOptions{});
  const PointTrack& track = tracks.tracks[0];
  for (int f = 1; f < 29; ++f) {
    ExpectTrackedNear(track, clip, f);
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, BothPassesLostButFindingTheSamePlaceIsTracked) {
  const fs::path dir = TempDir("redetect");
  // Covered briefly twice: the forward pass is lost from frame 6 on, the backward pass from 23
  // down, each unable to recover (residual.recover_ratio near 0): in between, only their agreeing
  // re-detections can say where the hand is.
  const SlideClip clip =
      MakeSlideClip(dir, 30, {40.3, 50.6}, {1.1, 0.4}, std::nullopt, {6, 7, 22, 23});
  VideoReader video(clip.video);
  TemplateTrackerOptions options;
  options.residual.recover_ratio = 1e-6;
  const PointTracks agreeing = TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, options);
  options.fusion.redetect_agreement_fraction = 0;
  const PointTracks alone = TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, options);
  for (int f = 9; f <= 20; ++f) {
    ExpectTrackedNear(agreeing.tracks[0], clip, f, 1.0);
    EXPECT_GT(agreeing.tracks[0].confidence[f], 0.0) << "frame " << f;
    EXPECT_EQ(alone.tracks[0].state[f], TrackState::kLost) << "frame " << f;
  }
  for (int f : {6, 7, 22, 23}) {
    EXPECT_EQ(agreeing.tracks[0].state[f], TrackState::kLost) << "frame " << f;
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, OfTwoDisagreeingPassesAClearlyBetterMatchIsKept) {
  const fs::path dir = TempDir("decoy");
  // The hand jumps 30 px after frame 0, beyond the forward pass's reach, and a copy of it stays
  // where it was: the forward pass "tracks" the copy while the backward pass follows the hand.
  for (const double noise : {20.0, 0.0}) {
    const SlideClip clip = MakeSlideClip(
        dir, 20, {50.3, 60.6}, {1.1, 0.4}, std::nullopt, {}, std::nullopt, {30, 0}, noise);
    VideoReader video(clip.video);
    const PointTracks tracks =
        TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, TemplateTrackerOptions{});
    TemplateTrackerOptions off;
    off.fusion.clearly_better_fraction = 0;
    const PointTracks without = TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, off);
    int kept = 0;
    for (int f = 2; f < 18; ++f) {
      EXPECT_EQ(without.tracks[0].state[f], TrackState::kLost) << "frame " << f;
      if (tracks.tracks[0].state[f] != TrackState::kTracked) continue;
      ++kept;
      if (noise > 0) ExpectTrackedNear(tracks.tracks[0], clip, f);
    }
    if (noise > 0) {
      // A noisy copy matches far worse than the hand: the backward pass is kept.
      EXPECT_GE(kept, 13);
    } else {
      // An exact copy matches about as well as the hand: which pass is right cannot be told.
      EXPECT_LE(kept, 1);
    }
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, AgreeingReDetectionsOnTheTwinsTrackAreLost) {
  const fs::path dir = TempDir("twin");
  // The left hand is covered in frames 8-21; the right hand, identical, stands 22-28 px away: both
  // passes' re-detections (searching wide, never recovering alone) find it.
  std::vector<int> covered;
  for (int f = 8; f <= 21; ++f) covered.push_back(f);
  const Eigen::Vector2d twin(92.0, 70.4);
  const SlideClip clip =
      MakeSlideClip(dir, 30, {60.2, 70.4}, {0.5, 0.0}, std::nullopt, covered, twin);
  VideoReader video(clip.video);
  TemplateTrackerOptions options;
  options.residual.recover_ratio = 1e-6;
  options.search.lost_growth_fraction = 1.0;
  options.search.lost_max_fraction = 3.0;
  // Tracked alone, the left hand's agreeing re-detections land on the right hand...
  const PointTracks alone = TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, options);
  int on_twin = 0;
  for (int f : covered) {
    on_twin += alone.tracks[0].state[f] == TrackState::kTracked &&
               (alone.tracks[0].position[f] - twin).norm() < 1.0;
  }
  EXPECT_GE(on_twin, 3);
  // ...tracked with it, they sit on its track and are lost.
  const PointTracks both =
      TrackPoints(video, clip.keys, {TrackedPoint::kLHand, TrackedPoint::kRHand}, options);
  ASSERT_EQ(both.tracks[1].point, TrackedPoint::kRHand);
  for (int f : covered) {
    EXPECT_EQ(both.tracks[0].state[f], TrackState::kLost) << "frame " << f;
    EXPECT_EQ(both.tracks[1].state[f], TrackState::kTracked) << "frame " << f;
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, HandBehindTheBodyIsLostNotTrackedOnTheShirt) {
  const fs::path dir = TempDir("occlusion");
  const SlideClip clip =
      MakeSlideClip(dir, 40, {20.2, 70.4}, {4.1, 0.3}, cv::Rect(70, 20, 70, 100));
  VideoReader video(clip.video);
  const PointTracks tracks =
      TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, TemplateTrackerOptions{});
  const PointTrack& track = tracks.tracks[0];
  int hidden = 0, hidden_lost = 0, clear = 0, clear_lost = 0;
  for (int f = 1; f < 39; ++f) {
    const bool lost = track.state[f] == TrackState::kLost;
    if (clip.hidden[f]) {
      ++hidden;
      hidden_lost += lost;
      EXPECT_EQ(track.confidence[f], 0.0) << "frame " << f;
    } else if (clip.clear[f]) {
      ++clear;
      clear_lost += lost;
      EXPECT_LT((track.position[f] - clip.truth[f]).norm(), 0.5) << "frame " << f;
    }
  }
  ASSERT_GE(hidden, 10);
  ASSERT_GE(clear, 15);
  EXPECT_EQ(hidden_lost, hidden);
  EXPECT_EQ(clear_lost, 0);
  // The forward and backward passes ran on two threads; one after the other gives the same tracks
  // to the last bit.
  TemplateTrackerOptions sequential;
  sequential.parallel_passes = false;
  VideoReader again(clip.video);
  const PointTrack one_thread =
      TrackPoints(again, clip.keys, {TrackedPoint::kLHand}, sequential).tracks[0];
  for (int f = 0; f < 40; ++f) {
    EXPECT_EQ(one_thread.position[f], track.position[f]) << "frame " << f;
    EXPECT_EQ(one_thread.angle_rad[f], track.angle_rad[f]) << "frame " << f;
    EXPECT_EQ(one_thread.confidence[f], track.confidence[f]) << "frame " << f;
    EXPECT_EQ(one_thread.state[f], track.state[f]) << "frame " << f;
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, AlongAGuideMatchesNearItAndIsLostWhereTheGuideSaysCovered) {
  const fs::path dir = TempDir("guide");
  const SlideClip clip =
      MakeSlideClip(dir, 40, {20.2, 70.4}, {4.1, 0.3}, cv::Rect(70, 20, 70, 100));
  VideoReader video(clip.video);
  // The guide is 1.5 px off the truth (a fitted model is never exact) and, like a model that
  // knows the body is in front, calls the hand covered where it is wholly behind the body.
  const PointGuideFunction guide = [&](TrackedPoint, int frame) {
    PointGuide g;
    g.position = clip.truth[frame] + Eigen::Vector2d(1.2, -0.9);
    g.angle_rad = std::atan2(1.0, 0.0);  // the hand points down the image (wrist above the tip)
    g.visible_fraction = clip.hidden[frame] ? 0.0 : 1.0;
    return g;
  };
  const PointTracks tracks = TrackPointsAlongGuide(
      video, clip.keys, {TrackedPoint::kLHand}, guide, TemplateTrackerOptions{});
  ASSERT_EQ(tracks.first_frame, 0);
  ASSERT_EQ(tracks.last_frame, 39);
  const PointTrack& track = tracks.tracks[0];
  int hidden = 0, clear = 0;
  for (int f = 1; f < 39; ++f) {
    if (clip.hidden[f]) {
      ++hidden;
      EXPECT_EQ(track.state[f], TrackState::kLost) << "frame " << f;
      EXPECT_EQ(track.confidence[f], 0.0) << "frame " << f;
    } else if (clip.clear[f]) {
      ++clear;
      // The match, not the guide: of the 1.5 px offset, the motion prior's pull leaves at most a
      // little (0.50 px measured at worst).
      ExpectTrackedNear(track, clip, f, 0.6);
    }
  }
  EXPECT_GE(hidden, 10);
  EXPECT_GE(clear, 15);
  EXPECT_EQ(track.state[0], TrackState::kKeyframe);
  EXPECT_EQ(track.position[39], clip.truth[39]);
  fs::remove_all(dir);
}

// A guide on the hand pointing down the image, `offset` pixels off the truth in frames 5..9.
PointGuideFunction GuideOffInFrames5To9(const SlideClip& clip, const Eigen::Vector2d& offset) {
  return [&clip, offset](TrackedPoint, int frame) {
    PointGuide g;
    g.position = clip.truth[frame] + (frame >= 5 && frame <= 9 ? offset : Eigen::Vector2d(0, 0));
    g.angle_rad = std::atan2(1.0, 0.0);
    return g;
  };
}

TEST(TemplateTracker, AlongAGuideAPoorMatchIsLost) {
  const fs::path dir = TempDir("guide_far");
  const SlideClip clip = MakeSlideClip(dir, 20, {30.3, 40.6}, {4.35, 1.7}, std::nullopt);
  VideoReader video(clip.video);
  // A guide 20 px off (beyond the search radius) in frames 5..9: nothing there looks like the
  // hand, so those frames are lost rather than matched to the background.
  const PointGuideFunction guide = GuideOffInFrames5To9(clip, {0, 20});
  // The textured background matches the hand at 0.95-1.31 of its texture, the hand itself at
  // 0.2-0.5: a threshold between them (the default 1.2 admits some such matches as IK targets, as
  // measured best for the refined result) must reject the background.
  TemplateTrackerOptions options;
  options.guided.lost_residual_ratio = 0.9;
  const PointTracks tracks =
      TrackPointsAlongGuide(video, clip.keys, {TrackedPoint::kLHand}, guide, options);
  const PointTrack& track = tracks.tracks[0];
  for (int f = 1; f < 19; ++f) {
    if (f >= 5 && f <= 9) {
      EXPECT_EQ(track.state[f], TrackState::kLost) << "frame " << f;
    } else {
      ExpectTrackedNear(track, clip, f);
    }
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, AlongAGuideAGoodMatchBeyondTheWindowIsFoundByTheWideSearch) {
  const fs::path dir = TempDir("guide_wide");
  const SlideClip clip = MakeSlideClip(dir, 20, {30.3, 40.6}, {4.35, 1.7}, std::nullopt);
  VideoReader video(clip.video);
  // A guide 8 px off in frames 5..9: beyond the guide's window (0.3 of the 12 px hand segment),
  // within the wide search's (1.0 of it); the hand itself matches at 0.2-0.5 of its texture.
  const PointGuideFunction guide = GuideOffInFrames5To9(clip, {8, 0});
  for (const double wide : {0.0, 1.0}) {
    TemplateTrackerOptions options;
    // Around the offset guide the background matches the hand above 0.75 (one frame at 0.9 or
    // below): both thresholds under that, and the hand itself well under both.
    options.guided.lost_residual_ratio = 0.75;
    options.guided.wide.lost_residual_ratio = 0.6;
    options.guided.wide.hand = wide;
    const PointTracks tracks =
        TrackPointsAlongGuide(video, clip.keys, {TrackedPoint::kLHand}, guide, options);
    const PointTrack& track = tracks.tracks[0];
    for (int f = 5; f <= 9; ++f) {
      if (wide > 0) {
        ExpectTrackedNear(track, clip, f);
      } else {
        EXPECT_EQ(track.state[f], TrackState::kLost) << "frame " << f;
      }
    }
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, PointLeavingTheImageIsLost) {
  const fs::path dir = TempDir("leave");
  // One keyframe: tracking runs forward to the video's end; the hand exits on the right at frame
  // ~13.
  SlideClip clip = MakeSlideClip(dir, 24, {130.5, 60.5}, {5.0, 0.0}, std::nullopt);
  clip.keys.keyframes.pop_back();
  VideoReader video(clip.video);
  const PointTracks tracks =
      TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, TemplateTrackerOptions{});
  ASSERT_EQ(tracks.last_frame, 23);
  const PointTrack& track = tracks.tracks[0];
  for (int f = 1; f < 24; ++f) {
    const double right_edge = clip.truth[f].x() + kHand / 2.0;
    if (right_edge < kWidth - 1) {
      ExpectTrackedNear(track, clip, f);
    } else if (clip.truth[f].x() > kWidth) {
      EXPECT_EQ(track.state[f], TrackState::kLost) << "frame " << f;
    }
  }
  fs::remove_all(dir);
}

TEST(TemplateTracker, BadKeysAreInputErrorsNamingTheField) {
  const fs::path dir = TempDir("bad");
  const SlideClip clip = MakeSlideClip(dir, 10, {60, 60}, {1, 0}, std::nullopt);
  VideoReader video(clip.video);
  const auto message = [&](const KeysFile& keys, TrackedPoint point) -> std::string {
    try {
      TrackPoints(video, keys, {point}, TemplateTrackerOptions{}, "k.json");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "k.json");
      return e.what();
    }
    return "no error";
  };
  // No keyframe gives r_ankle / r_toe.
  EXPECT_NE(message(clip.keys, TrackedPoint::kRFoot).find("r_ankle"), std::string::npos);
  // A hand keyed beyond the left border: most of its outline is outside the image.
  KeysFile outside = clip.keys;
  outside.keyframes[1].joints[Index(Landmark::kLWrist)] = Eigen::Vector2d(-4, 54);
  outside.keyframes[1].joints[Index(Landmark::kLHandTip)] = Eigen::Vector2d(-4, 66);
  const std::string outside_message = message(outside, TrackedPoint::kLHand);
  EXPECT_NE(outside_message.find("keyframes[1].joints.l_wrist"), std::string::npos)
      << outside_message;
  EXPECT_NE(outside_message.find("outside"), std::string::npos) << outside_message;
  // A keyframe beyond the video's 10 frames.
  KeysFile beyond = clip.keys;
  beyond.keyframes[1].frame = 10;
  const std::string beyond_message = message(beyond, TrackedPoint::kLHand);
  EXPECT_NE(beyond_message.find("keyframes[1].frame"), std::string::npos) << beyond_message;
  fs::remove_all(dir);
}

TEST(TemplateTracker, PointNearTheBorderIsTrackedWithItsOutlineClipped) {
  const fs::path dir = TempDir("border");
  // The hand's centre 5.5 px from the left edge: about a third of its outline's width is outside
  // the image at the keyframe and is left out of the match.
  const SlideClip clip = MakeSlideClip(dir, 12, {5.5, 60.5}, {1.0, 0.5}, std::nullopt);
  VideoReader video(clip.video);
  const PointTracks tracks =
      TrackPoints(video, clip.keys, {TrackedPoint::kLHand}, TemplateTrackerOptions{});
  const PointTrack& track = tracks.tracks[0];
  for (int f = 1; f < 11; ++f) {
    ExpectTrackedNear(track, clip, f);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vmocap
