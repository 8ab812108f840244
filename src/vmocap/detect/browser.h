// Headless chromium as a child process: launched on one URL with a fresh profile in a folder of its
// own, watched, and stopped (with that folder removed) when done. Used by the detector to run
// MediaPipe Pose, which ships as a web page's WebAssembly.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>

namespace vmocap {

// A running headless chromium. Not copyable; the destructor stops it.
class HeadlessChromium {
 public:
  // Starts `executable` headless on `url` with a fresh profile in a new temporary folder, its
  // output going to a log file there. Throws InputError naming `executable` (and the Debian package
  // to install) when it is not an executable file. The process gets SIGKILL if vmocap dies first.
  HeadlessChromium(const std::filesystem::path& executable, const std::string& url);
  // Stops chromium (SIGTERM, SIGKILL after 5 s), waits for its helper processes (its process group;
  // SIGKILL after 3 s) and removes its temporary folder.
  ~HeadlessChromium();
  HeadlessChromium(const HeadlessChromium&) = delete;
  HeadlessChromium& operator=(const HeadlessChromium&) = delete;

  // Returns chromium's exit status (the code, or 128 + the signal) once it has exited on its own,
  // nullopt while it runs. Does not block.
  std::optional<int> Exited();
  // Returns the last `lines` lines of chromium's own output (for error messages), without its D-Bus
  // complaints.
  std::string LogTail(int lines) const;

 private:
  std::filesystem::path folder_;  // profile and log, removed by the destructor
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Throws InputError naming `executable` and what to install when it is not an executable file.
void CheckChromiumInstalled(const std::filesystem::path& executable);

}  // namespace vmocap
