// vmocap: markerless motion capture from one video. See README.md and ../shared/docs/CONTRACT.md.
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "command.h"
#include "vmocap/core/error.h"

namespace vmocap::cli {

std::vector<std::pair<std::string, CommandSetup>>& Commands() {
  static std::vector<std::pair<std::string, CommandSetup>> commands;
  return commands;
}

bool RegisterCommand(const std::string& name, CommandSetup setup) {
  Commands().emplace_back(name, std::move(setup));
  return true;
}

}  // namespace vmocap::cli

int main(int argc, char** argv) {
  // Ceres logs through glog to stderr ("Terminating: Residual and Jacobian evaluation failed");
  // vmocap reports outcomes itself, so only fatal messages remain.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"vmocap: markerless motion capture from one video of one person"};
  app.set_version_flag("--version", "vmocap " VMOCAP_VERSION);
  app.require_subcommand(1);
  auto commands = vmocap::cli::Commands();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
  for (const auto& [name, setup] : commands) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 returns 0 for --help and 106/105 for usage errors; usage errors are bad input (exit 2).
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const vmocap::InputError& e) {
    std::fprintf(stderr, "vmocap: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vmocap: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
