#include "vmocap/core/files.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;

std::string ReadTextFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "", "no such file");
  if (fs::is_directory(path, ec))
    throw InputError(path.string(), "", "is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot be opened for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

namespace {
fs::path TemporaryNameFor(const fs::path& path) {
  fs::path tmp = path;
  tmp.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) +
                       path.extension().string());
  return tmp;
}
}  // namespace

void WriteWithAtomicRename(const fs::path& path,
                           const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = TemporaryNameFor(path);
  try {
    write(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw InputError(path.string(), "", "cannot be written: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  WriteWithAtomicRename(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path.string(), "", "cannot be written (is the folder there and writable?)");
    out << content;
    out.close();
    if (!out) throw InputError(path.string(), "", "writing failed (disk full?)");
  });
}

void CheckNotSameFile(const fs::path& input, const fs::path& output) {
  std::error_code ec;
  if (fs::exists(output, ec) && fs::equivalent(input, output, ec)) {
    throw InputError(output.string(), "", "is an input of this command; refusing to overwrite it");
  }
}

}  // namespace vmocap
