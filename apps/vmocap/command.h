// Subcommands of the vmocap CLI. Each *_command.cc registers itself with VMOCAP_REGISTER_COMMAND,
// so adding a command touches no shared file.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "vmocap/video/video_io.h"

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

// Adds the positional input "video" (stored in `video`) and --fps (in `fps`) to `command`: a video
// file, a folder of numbered images or a pattern of their names, and the images' frame rate.
inline void AddVideoInput(CLI::App* command, std::string* video, double* fps) {
  command
      ->add_option("video",
                   *video,
                   "the video: a file, a folder of numbered images (.png, .jpg) or a pattern of "
                   "their names such as imgs/%04d.png (with --fps)")
      ->required();
  command->add_option(
      "--fps", *fps, "the frame rate of a folder or pattern of images (required for them)");
}

// Returns the files of `video` (InputFiles: every image of a sequence) and `others`: the inputs no
// output may replace.
inline std::vector<std::filesystem::path> InputsOf(
    const VideoSource& video, std::initializer_list<std::filesystem::path> others) {
  std::vector<std::filesystem::path> inputs = InputFiles(video);
  inputs.insert(inputs.end(), others.begin(), others.end());
  return inputs;
}

}  // namespace vmocap::cli

#define VMOCAP_REGISTER_COMMAND(name, setup) \
  static const bool vmocap_registered_##name = ::vmocap::cli::RegisterCommand(#name, setup)
