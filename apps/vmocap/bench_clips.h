// `vmocap bench renders` and `vmocap bench real`: the tracker's variants on realistic renders with
// exact truth and on real clips against reference landmarks (bench_clips.cc).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <vector>

namespace vmocap::cli {

// Adds the `renders` and `real` subcommands to `bench`.
void SetupBenchClips(CLI::App* bench);

// The real clips' keys files, KEYS_DIR/*_keys.json in name order. Throws InputError when `keys_dir`
// is not a folder or holds none.
std::vector<std::filesystem::path> RealKeysFiles(const std::filesystem::path& keys_dir);

}  // namespace vmocap::cli
