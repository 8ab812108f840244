// File helpers: whole-file reads with clear errors, and atomic writes (temporary file + rename) so
// that a failed run never leaves a half-written output.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace vmocap {

// Returns the whole content of `path`; throws InputError naming the file when it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

// Writes `content` to `path` atomically (writes "<path>.tmp-<pid>" then renames). Throws InputError
// when the folder is not writable.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

// Calls `write(temporary_path)` to produce the file, then renames it to `path`; removes the
// temporary on failure. For outputs written by other libraries (video writers, image encoders). The
// extension is kept on the temporary name ("x.tmp123.mp4") because some writers choose the format
// from it.
void WriteWithAtomicRename(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& write);

// Throws InputError when `output` is the same file as `input` (never overwrite an input).
void CheckNotSameFile(const std::filesystem::path& input, const std::filesystem::path& output);

}  // namespace vmocap
