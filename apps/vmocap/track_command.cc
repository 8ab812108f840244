// vmocap track VIDEO --keys keys.json --out result.json [--init linear|template-ik|detector]
//   [--detections FILE] [--no-keyframe-shift] [--no-refine | --refine] [--mode planar|3d]
//   [--height M] [--fov DEG]
//   [--bvh out.bvh [--bvh-units cm|m]] [--gltf out.glb] [--csv out.csv] [--overlay out.mp4]
//   [--limb-search] [--foot-lock] [--smooth [--smooth-hz HZ]] [--frames A:B]: the whole
//   measurement (CONTRACT.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "command.h"
#include "detect_run.h"
#include "options_parse.h"
#include "stage_progress.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/core/output_files.h"
#include "vmocap/core/progress.h"
#include "vmocap/eval/suggest.h"
#include "vmocap/export/bvh_export.h"
#include "vmocap/export/csv_export.h"
#include "vmocap/export/model_overlay.h"
#include "vmocap/gltf/gltf_export.h"
#include "vmocap/pipeline/track_pipeline.h"

namespace vmocap::cli {
namespace {

// --suggest-keyframes: how many frames, at least how far from a keyframe and from each other.
constexpr int kSuggestions = 3, kSuggestionSpacing = 10;

// Above this standard deviation of the pitch (degrees; the level camera's prior has 5.7) the feet
// have said little of it.
constexpr double kUnsurePitchDeg = 4;

// One line on the floor under the person: the camera's tilt and height over it, and how sure the
// feet make the tilt.
std::string FloorLine(const Ground& ground) {
  constexpr double kDeg = 180 / std::numbers::pi;
  const double pitch = ground.tilt.pitch_rad * kDeg, roll = ground.tilt.roll_rad * kDeg;
  const double pitch_sd = ground.pitch_sd_rad * kDeg;
  char sd[2][32] = {"", ""};
  if (!ground.tilt_given) {
    std::snprintf(sd[0], sizeof sd[0], " (+-%.1f)", pitch_sd);
    std::snprintf(sd[1], sizeof sd[1], " (+-%.1f)", ground.roll_sd_rad * kDeg);
  }
  char line[400];
  std::snprintf(
      line,
      sizeof line,
      "%s: the camera looks %.1f degrees %s%s, roll %.1f%s, %.2f m above the floor%s",
      ground.tilt_given ? "floor, the camera's tilt from keys.json" : "floor from the resting feet",
      std::abs(pitch),
      pitch >= 0 ? "down" : "up",
      sd[0],
      roll,
      sd[1],
      ground.camera_height_m,
      !ground.tilt_given && pitch_sd > kUnsurePitchDeg
          ? "; the feet leave the pitch uncertain: give keys.json a camera_tilt if you know it"
          : "");
  return line;
}

void SetupTrack(CLI::App& app) {
  struct Args {
    std::string video, keys, out, init = "auto", mode = "3d", bvh, overlay;
    std::string csv, gltf, bvh_units = "cm", frames, detections, detector_model = "full";
    bool no_refine = false, refine = false, suggest_keyframes = false, limb_search = false;
    bool foot_lock = false, smooth = false, no_keyframe_shift = false;
    double smooth_hz = SmoothingOptions{}.cutoff_hz;
    int threads = kMaxTrackThreads;
    int detect_every = 1;
    bool no_detector_cache = false;
    double fps = 0;
    double height_m = KeyframeFitOptions{}.nominal_height_m;
    std::optional<double> fov_deg;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("track", "Measure the motion in VIDEO from the keyframes in keys.json");
  AddVideoInput(cmd, &args->video, &args->fps);
  cmd->add_option("--keys", args->keys, "keyframes (keys.json)")->required();
  cmd->add_option("--out", args->out, "result.json to write")->required();
  cmd->add_option(
      "--init",
      args->init,
      "initial trajectory: linear, template-ik, detector (MediaPipe Pose's landmarks lifted "
      "onto the model; runs vmocap detect unless --detections is given) or auto (default: "
      "detector where it is installed, else template-ik)");
  cmd->add_option("--detections",
                  args->detections,
                  "detections.json of this video (vmocap detect) for --init detector (implies it)");
  cmd->add_option("--detector-model",
                  args->detector_model,
                  "--init detector without --detections: MediaPipe Pose's model, lite, full "
                  "(default) or heavy");
  cmd->add_option("--detect-every",
                  args->detect_every,
                  "--init detector without --detections: run the detector on every N-th frame "
                  "and the keyframes only, the frames between posed from the fits on either "
                  "side (faster; less accurate on real footage: MediaPipe smooths over the "
                  "frames it sees)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag(
      "--no-detector-cache",
      args->no_detector_cache,
      "the detector's trajectory without --detections: run the detector even where an earlier "
      "run of the same frames is kept (in $VMOCAP_CACHE_DIR, else "
      "$XDG_CACHE_HOME/vmocap/detections or ~/.cache/vmocap/detections), and keep "
      "nothing");
  cmd->add_flag("--no-keyframe-shift",
                args->no_keyframe_shift,
                "--init detector: keep the detector's landmarks where it puts them (by default "
                "they are shifted by their mean offset from the keyframes' landmarks, and its "
                "wrists and ankles placed along the forearm and shin where the keyframes show "
                "them)");
  cmd->add_flag("--no-refine", args->no_refine, "skip the spatio-temporal gradient refinement");
  cmd->add_flag("--refine",
                args->refine,
                "refine also the detector trajectory (--init detector skips the refinement by "
                "default: held near the detector trajectory it gains a little on clean footage "
                "at up to twice the time)");
  cmd->add_option("--mode",
                  args->mode,
                  "motion model: 3d (default) or planar (the paper's, in the image plane)");
  cmd->add_option("--height",
                  args->height_m,
                  "the person's standing height in metres (default 1.7): the scale of every 3D "
                  "position and of the BVH");
  cmd->add_option("--fov",
                  args->fov_deg,
                  "the camera's horizontal field of view in degrees where keys.json gives no "
                  "camera (default 60)");
  cmd->add_option("--bvh", args->bvh, "also write the motion as BVH (on a level floor)");
  cmd->add_option("--bvh-units", args->bvh_units, "the BVH's length unit: cm (default) or m");
  cmd->add_option("--gltf",
                  args->gltf,
                  "also write the motion as glTF 2.0 binary (.glb): a skinned mannequin of the "
                  "person's shape with the skeleton and the animation (metres, Y up, level floor)");
  cmd->add_option(
      "--csv", args->csv, "also write the motion as CSV (a row per frame and landmark)");
  cmd->add_flag("--foot-lock",
                args->foot_lock,
                "hold planted feet still on the floor (by bending the legs; keyframes unchanged)");
  cmd->add_flag(
      "--smooth", args->smooth, "smooth the motion (keyframes kept exactly; see --smooth-hz)");
  cmd->add_option("--smooth-hz",
                  args->smooth_hz,
                  "smooth (as --smooth) with this cutoff: where the smoothing halves a movement's "
                  "amplitude, Hz (default " +
                      std::to_string(static_cast<int>(SmoothingOptions{}.cutoff_hz)) + ")");
  cmd->add_option("--frames",
                  args->frames,
                  "output only video frames A:B (inclusive, within the first to the last keyframe; "
                  "A: or :B for one end)");
  cmd->add_flag("--limb-search",
                args->limb_search,
                "planar mode: after each refinement step, try each limb turned up to " +
                    std::to_string(static_cast<int>(kLimbSearchDeg)) +
                    " degrees either way (for limbs that swing fast between frames; can also "
                    "fling a limb off)");
  cmd->add_flag("--suggest-keyframes",
                args->suggest_keyframes,
                "print the frames where another keyframe would help most (the middles of the least "
                "confident stretches)");
  cmd->add_option(
      "--overlay", args->overlay, "also write the video with the model drawn over it (mp4)");
  AddThreadsOption(cmd, &args->threads, kMaxTrackThreads);
  cmd->callback([args, cmd] {
    TrackOptions options;
    // auto: the detector where it is installed (docs/ACCURACY.md: it carries the limbs that the
    // template matching loses on real footage), else the paper's template-ik.
    const bool auto_init = args->init == "auto";
    // (auto without --detections is resolved once the inputs are read: a bad input fails first.)
    options.init =
        auto_init ? InitialTrajectoryKind::kDetector : ParseInitialTrajectory(args->init, "--init");
    if (!args->detections.empty()) {
      if (!auto_init && options.init != InitialTrajectoryKind::kDetector) {
        throw InputError("command line",
                         "--detections",
                         "the detector's landmarks are the detector initial trajectory's: not with "
                         "--init " +
                             args->init);
      }
      options.init = InitialTrajectoryKind::kDetector;
    }
    if (args->detect_every != 1 && !args->detections.empty()) {
      throw InputError("command line",
                       "--detect-every",
                       "runs the detector on every N-th frame: not with --detections (a file "
                       "of every N-th frame is `vmocap detect --every N`)");
    }
    if (args->detect_every != 1 && !auto_init && options.init != InitialTrajectoryKind::kDetector) {
      throw InputError(
          "command line", "--detect-every", "the detector's: not with --init " + args->init);
    }
    if (args->detector_model != "lite" && args->detector_model != "full" &&
        args->detector_model != "heavy") {
      throw InputError("command line",
                       "--detector-model",
                       "expected lite, full or heavy, got \"" + args->detector_model + "\"");
    }
    const PoseModel detector_model = ParsePoseModel(args->detector_model);
    if (args->refine && args->no_refine) {
      throw InputError("command line", "--refine", "not with --no-refine");
    }
    options.mode = ParseMotionMode(args->mode, "--mode");
    UseThreads(args->threads, &options);
    if (!(args->height_m >= 0.5 && args->height_m <= 2.5)) {
      throw InputError("command line", "--height", "expected metres in 0.5..2.5");
    }
    options.fit.nominal_height_m = args->height_m;
    if (args->fov_deg && !(*args->fov_deg >= 10 && *args->fov_deg <= 170)) {
      throw InputError("command line", "--fov", "expected degrees in 10..170");
    }
    options.horizontal_fov_deg = args->fov_deg;
    if (args->limb_search) {
      // The search turns limbs about the optical axis; 3D mode was measured worse with it.
      if (options.mode != MotionMode::kPlanar) {
        throw InputError("command line", "--limb-search", "planar mode only (--mode planar)");
      }
      options.refinement.limb_search.range_deg = kLimbSearchDeg;
    }
    const BvhUnits bvh_units = ParseBvhUnits(args->bvh_units, "--bvh-units");
    options.world.foot_lock = args->foot_lock;
    if (!(args->smooth_hz > 0 && std::isfinite(args->smooth_hz))) {
      throw InputError("command line",
                       "--smooth-hz",
                       "expected a frequency > 0 Hz, got " + std::to_string(args->smooth_hz));
    }
    // --smooth-hz alone asks for smoothing too.
    if (args->smooth || cmd->count("--smooth-hz") > 0)
      options.smoothing = SmoothingOptions{args->smooth_hz};
    if (!args->frames.empty()) options.output_frames = ParseFrameRange(args->frames, "--frames");
    // Every output is checked before the work and staged: all of them appear, or none.
    const VideoSource source(args->video, args->fps);
    OutputFiles outputs(InputsOf(source, {args->keys, args->detections}));
    auto output = [&](const std::string& path, const std::string& option) {
      return path.empty() ? std::filesystem::path() : outputs.Add(path, option);
    };
    const std::filesystem::path out = outputs.Add(args->out, "--out");
    const std::filesystem::path bvh = output(args->bvh, "--bvh");
    const std::filesystem::path overlay = output(args->overlay, "--overlay");
    const std::filesystem::path csv = output(args->csv, "--csv");
    const std::filesystem::path gltf = output(args->gltf, "--gltf");
    const KeysFile keys = ReadKeysFile(args->keys);
    if (auto_init && args->detections.empty()) options.init = AutoInitialTrajectory("vmocap track");
    // The detector trajectory is refined only on request
    // (docs/experiments/initial-trajectory.md#I6).
    options.refine =
        options.init == InitialTrajectoryKind::kDetector ? args->refine : !args->no_refine;
    options.detector.shift_to_keyframes = !args->no_keyframe_shift;
    options.detector.along_from_keyframes = !args->no_keyframe_shift;
    const DetectionCache cache = DetectionCache::Default();
    std::optional<BackgroundDetection> detecting;
    if (options.init == InitialTrajectoryKind::kDetector) {
      VideoReader video(source);
      if (!args->detections.empty()) {
        options.detections =
            ObservationsOf(ReadDetectionsFile(args->detections), args->detections, video);
      } else {
        const DetectOptions detect = TrackDetectOptions(keys, args->detect_every, detector_model);
        CheckKeyframesInVideo(keys, video.num_frames(), args->keys);
        // The detector runs while the keyframes are fitted (unless an earlier run of the same
        // frames is kept).
        detecting.emplace(source,
                          detect,
                          "vmocap track",
                          args->no_detector_cache ? nullptr : &cache,
                          KeyOfDetection(source, detect, video.num_frames() - 1));
        options.detections_later = [&detecting] { return detecting->Get(); };
      }
    }
    StageProgress progress;
    const TrackResult result = RunTrack(source, keys, args->keys, options, progress.Callback());
    progress.Finish();
    WriteFileAtomically(out, MotionToJson(result.motion));
    if (!bvh.empty()) {
      WriteBvhFile(bvh,
                   result.model,
                   result.world.poses,
                   result.motion.fps,
                   BvhPoseFrame::kScene,
                   bvh_units);
    }
    if (!csv.empty()) WriteCsvFile(csv, result.motion);
    if (!gltf.empty()) {
      WriteGlbFile(
          gltf, result.model, result.world.poses, result.motion.fps, result.world.first_frame);
    }
    if (!overlay.empty()) {
      ProgressReporter overlay_progress("overlay",
                                        static_cast<int>(result.trajectory.poses.size()));
      WriteOverlayVideo(source,
                        overlay,
                        result.model,
                        result.camera,
                        result.trajectory,
                        keys,
                        &result.motion,
                        [&](int done, int) { overlay_progress.Update(done); });
    }
    outputs.Commit();
    std::cerr << "vmocap track: " << result.summary << "\n";
    std::cerr << "vmocap track: " << FitQualityLine(result.fit_quality) << "\n";
    if (const std::string guesses = DepthGuessesLine(result.motion.keyframe_depth);
        !guesses.empty())
      std::cerr << "vmocap track: " << guesses << "\n";
    if (const std::string doubts = SideDoubtsLine(result.motion.keyframe_side_doubts);
        !doubts.empty())
      std::cerr << "vmocap track: " << doubts << "\n";
    std::cerr << "vmocap track: " << FloorLine(result.world.ground) << "\n";
    if (const auto& d = result.detector) {
      char shift[80] = "not shifted to the keyframes";
      if (d->shifted) {
        std::snprintf(shift,
                      sizeof shift,
                      "shifted by (%.1f, %.1f) px to the keyframes",
                      d->shift_px.x(),
                      d->shift_px.y());
      }
      const double wrist = d->along[Index(Landmark::kLWrist)];
      const double ankle = d->along[Index(Landmark::kLAnkle)];
      char along[128] = "its wrists and ankles at the model's joints";
      if (wrist != 0 || ankle != 0) {
        std::snprintf(along,
                      sizeof along,
                      "its wrists and ankles placed %+.0f%% of the forearm and %+.0f%% of the shin "
                      "from the model's joints, as the keyframes show them",
                      100 * wrist,
                      100 * ankle);
      }
      std::fprintf(
          stderr,
          "vmocap track: detector landmarks fitted in %d frames to %.1f px RMS (weighted); "
          "%d frames with too few landmarks and %d not detected posed from the frames either "
          "side; left and right swapped back in %d frames (arms) and %d (legs); %s; %s\n",
          d->frames - d->frames_held - d->frames_undetected,
          d->mean_rms_px,
          d->frames_held,
          d->frames_undetected,
          d->arm_swaps,
          d->leg_swaps,
          shift,
          along);
    }
    if (args->suggest_keyframes) {
      // Ranked from result.json's per-frame confidence (residual where a frame has none), the same
      // ranking the editor's strip shows.
      std::vector<int> keyframes;
      for (const Keyframe& k : keys.keyframes) keyframes.push_back(k.frame);
      const std::vector<int> suggested =
          SuggestKeyframes(result.motion, keyframes, kSuggestions, kSuggestionSpacing);
      std::cout << "suggested keyframes:";
      for (int frame : suggested) std::cout << " " << frame;
      if (suggested.empty()) {
        std::cout << " none: " << WhyNoSuggestion(result.motion, keyframes, kSuggestionSpacing);
      }
      std::cout << "\n";
    }
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(track, SetupTrack);
}  // namespace vmocap::cli
