// Output validation and staging (output_files.h).
#include "vmocap/core/output_files.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;

namespace {

bool SameExistingFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace

OutputFiles::OutputFiles(std::vector<fs::path> inputs) : inputs_(std::move(inputs)) {}

fs::path OutputFiles::Add(const fs::path& path, const std::string& option) {
  auto refuse = [&](const std::string& problem) {
    return InputError(path.string(), option, problem);
  };
  if (path.empty()) throw refuse("expected a file name");
  const fs::path resolved = ResolveOutputPath(path, option);
  const fs::path folder = resolved.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw refuse("its folder " + folder.string() + " does not exist");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw refuse("its folder " + folder.string() + " is not writable (" + std::strerror(errno) +
                 ")");
  }
  const long name_max = ::pathconf(folder.c_str(), _PC_NAME_MAX);
  const std::size_t name_bytes = resolved.filename().string().size();
  if (name_max > 0 && name_bytes > static_cast<std::size_t>(name_max)) {
    throw refuse("the file name is " + std::to_string(name_bytes) + " bytes, longer than the " +
                 std::to_string(name_max) + " its folder allows");
  }
  for (const fs::path& input : inputs_) {
    if (input.empty()) continue;
    if (SameExistingFile(input, resolved) || fs::weakly_canonical(input, ec) == resolved) {
      throw refuse("is an input of this command (" + input.string() +
                   "); refusing to overwrite it");
    }
  }
  for (const auto& staged : staged_) {
    if (staged->destination() == resolved || SameExistingFile(staged->destination(), resolved)) {
      throw refuse("is the same file as another output of this command (" +
                   staged->destination().string() + ")");
    }
  }
  staged_.push_back(std::make_unique<TemporaryFile>(resolved));
  return staged_.back()->path();
}

void OutputFiles::Commit() {
  for (const auto& staged : staged_) staged->Commit();
}

}  // namespace vmocap
