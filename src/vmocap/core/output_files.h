// A command's outputs as one all-or-nothing set: validated before any work, staged in temporary
// files, renamed into place only when the whole run has succeeded.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "vmocap/core/files.h"

namespace vmocap {

// The outputs of one command run. Add() validates each before the work starts: its folder exists
// and is writable, its name fits the folder, it is no folder, device, FIFO or socket, not one of
// the inputs and not another output once links are resolved. Each output is written to a staged
// TemporaryFile; Commit() renames them all into place. Without Commit() (an error, a signal)
// every staged file is removed and no existing file is touched.
class OutputFiles {
 public:
  // `inputs`: the run's input files, which no output may be (empty paths are skipped).
  explicit OutputFiles(std::vector<std::filesystem::path> inputs);

  // Validates `path`, named `option` in errors ("--out"), and returns the staged path to write
  // it to. Throws InputError naming `path` and `option`.
  std::filesystem::path Add(const std::filesystem::path& path, const std::string& option);
  // Renames every staged output onto its path, in the order added. Throws InputError when a
  // rename fails.
  void Commit();

 private:
  std::vector<std::filesystem::path> inputs_;
  std::vector<std::unique_ptr<TemporaryFile>> staged_;
};

}  // namespace vmocap
