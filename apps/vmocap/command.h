// Subcommands of the vmocap CLI. Each *_command.cc registers itself with VMOCAP_REGISTER_COMMAND,
// so adding a command touches no shared file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace vmocap::cli {

// Adds a subcommand to `app`; its callback does the work and throws InputError on bad input.
using CommandSetup = std::function<void(CLI::App& app)>;

// Returns the registered commands (name, setup), in registration order.
std::vector<std::pair<std::string, CommandSetup>>& Commands();

// Registers a command at static-initialisation time; returns true.
bool RegisterCommand(const std::string& name, CommandSetup setup);

// Adds --threads N to `command` (1..max_threads, stored in `threads`, whose value is the default):
// how many of a job's independent passes run at once (the same result either way).
inline void AddThreadsOption(CLI::App* command, int* threads, int max_threads) {
  command
      ->add_option("--threads",
                   *threads,
                   "threads: " + std::to_string(max_threads) +
                       " (default) runs the forward and backward passes at once, 1 one after the "
                       "other (less memory; the same result)")
      ->check(CLI::Range(1, max_threads));
}

}  // namespace vmocap::cli

#define VMOCAP_REGISTER_COMMAND(name, setup) \
  static const bool vmocap_registered_##name = ::vmocap::cli::RegisterCommand(#name, setup)
