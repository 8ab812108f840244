// File helpers: bounded whole-file reads with clear errors, temporary files removed on failure and
// on SIGINT/SIGTERM/SIGHUP, and atomic writes (temporary file + rename) so that a failed run never
// leaves a half-written output. A command's outputs as a whole: output_files.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace vmocap {

// Largest text file ReadTextFile reads unless told otherwise (docs/FORMATS.md).
inline constexpr std::uintmax_t kMaxTextFileBytes = 256u << 20;

// Returns the whole content of `path`; throws InputError naming the file when it cannot be read or
// holds more than `max_bytes` (checked while reading, so /dev/zero or a pipe stops at the limit).
std::string ReadTextFile(const std::filesystem::path& path,
                         std::uintmax_t max_bytes = kMaxTextFileBytes);

// Returns where writing `path` lands: symbolic links followed to their target, made absolute and
// normal. Throws InputError naming `path` (and `option`, such as "--out", when not empty) when it
// is an existing folder, device, FIFO or socket: those are never replaced.
std::filesystem::path ResolveOutputPath(const std::filesystem::path& path,
                                        const std::string& option);

// A temporary file beside `destination` (same folder, so the rename is atomic), with a short name
// ".vmocap-PID-N<extension>" whatever the destination's name. It is removed by the destructor
// unless committed, and by SIGINT, SIGTERM and SIGHUP (whose default action then follows).
class TemporaryFile {
 public:
  // `extension` defaults to the destination's (some writers choose the format from it); an
  // extension longer than 16 bytes is left out.
  explicit TemporaryFile(const std::filesystem::path& destination);
  TemporaryFile(const std::filesystem::path& destination, const std::string& extension);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& destination() const { return destination_; }
  // Renames the temporary onto the destination; throws InputError (naming the destination) when
  // the rename fails.
  void Commit();

 private:
  std::filesystem::path destination_, path_;
  int slot_ = -1;  // the signal handler's record of path_, -1 when not recorded
  bool committed_ = false;
};

// Writes `content` to `path` atomically (a TemporaryFile, then rename). An existing symbolic link
// is followed (its target is replaced, not the link); an existing device, FIFO, socket or folder
// at `path` is refused. Throws InputError when the file cannot be written.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

// Calls `write(temporary_path)` to produce the file, then renames it to `path` as
// WriteFileAtomically does; removes the temporary on failure. For outputs written by other
// libraries (video writers, image encoders).
void WriteWithAtomicRename(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& write);

// Throws InputError when `output` is the same file as `input` (never overwrite an input).
void CheckNotSameFile(const std::filesystem::path& input, const std::filesystem::path& output);

}  // namespace vmocap
