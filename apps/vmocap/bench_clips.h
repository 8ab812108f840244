// `vmocap bench renders` and `vmocap bench real`: the tracker's variants on realistic renders with
// exact truth and on real clips against reference landmarks (bench_clips.cc).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "vmocap/pipeline/track_pipeline.h"

namespace vmocap::cli {

// A tracker variant the benches run: `vmocap track` with this mode, initial trajectory and
// refinement (and for the detector, its landmarks shifted to the keyframes' or not).
struct BenchVariant {
  std::string id, label;  // "3d-detector", "3d, detector"
  MotionMode mode;
  InitialTrajectoryKind init;
  bool refine;
  bool shift_to_keyframes = true;  // --no-keyframe-shift when false
};
// Every variant, in the order the tables list them.
const std::vector<BenchVariant>& BenchVariants();

// Adds the `renders` and `real` subcommands to `bench`.
void SetupBenchClips(CLI::App* bench);

// The real clips' keys files, KEYS_DIR/*_keys.json in name order. Throws InputError when `keys_dir`
// is not a folder or holds none.
std::vector<std::filesystem::path> RealKeysFiles(const std::filesystem::path& keys_dir);

}  // namespace vmocap::cli
