// `vmocap bench renders` and `vmocap bench real`: the tracker's variants on realistic renders with
// exact truth and on real clips against reference landmarks (bench_clips.cc).
#pragma once

#include <CLI/CLI.hpp>

namespace vmocap::cli {

// Adds the `renders` and `real` subcommands to `bench`.
void SetupBenchClips(CLI::App* bench);

}  // namespace vmocap::cli
