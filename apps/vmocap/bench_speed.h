// `vmocap bench speed`: the track job's speed end to end and per stage (bench_speed.cc).
#pragma once

#include <CLI/CLI.hpp>

namespace vmocap::cli {

// Adds the `speed` subcommand to `bench`.
void SetupBenchSpeed(CLI::App* bench);

}  // namespace vmocap::cli
