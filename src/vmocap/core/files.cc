// Bounded reads, temporary files cleaned up on failure and on signals, atomic writes (files.h).
#include "vmocap/core/files.h"

#include <limits.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;

namespace {

// The temporaries a signal handler removes: fixed slots, so that the handler only reads memory and
// calls unlink (async-signal-safe). state: 0 free, 1 being filled, 2 holds a path.
constexpr int kSlots = 64;
struct Slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
Slot g_slots[kSlots];

extern "C" void RemoveTemporariesAndReraise(int signal_number) {
  for (Slot& slot : g_slots) {
    if (slot.state.load() == 2) ::unlink(slot.path);
  }
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

// Installs the handler for the stop signals whose action is still the default (a program that
// handles or blocks them itself, such as `vmocap edit`, keeps its own way).
void InstallSignalCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(signal_number, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction action {};
      action.sa_handler = RemoveTemporariesAndReraise;
      sigemptyset(&action.sa_mask);
      ::sigaction(signal_number, &action, nullptr);
    }
  });
}

// Returns the slot now recording `path` for the signal handler, or -1 (all slots busy, or too
// long).
int Record(const fs::path& path) {
  InstallSignalCleanup();
  std::error_code ec;
  const std::string absolute = fs::absolute(path, ec).string();
  if (ec || absolute.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, absolute.c_str(), absolute.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;
}

void Forget(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

constexpr int kMaxLinkHops = 40;  // as the kernel's ELOOP limit

std::string Megabytes(std::uintmax_t bytes) { return std::to_string(bytes >> 20) + " MB"; }

}  // namespace

std::string ReadTextFile(const fs::path& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "", "no such file");
  if (fs::is_directory(path, ec))
    throw InputError(path.string(), "", "is a folder, expected a file");
  const InputError too_large(
      path.string(),
      "",
      "is larger than " + Megabytes(max_bytes) + ", the limit for this file (docs/FORMATS.md)");
  std::string text;
  if (fs::is_regular_file(path, ec)) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > max_bytes) throw too_large;
    if (!ec) text.reserve(size);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot be opened for reading");
  // Read in pieces and stop at the limit: devices and pipes have no size to check first.
  static constexpr std::size_t kPiece = 1 << 16;
  char piece[kPiece];
  while (in) {
    in.read(piece, kPiece);
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (text.size() + got > max_bytes) throw too_large;
    text.append(piece, got);
  }
  if (in.bad()) throw InputError(path.string(), "", "read error");
  return text;
}

fs::path ResolveOutputPath(const fs::path& path, const std::string& option) {
  auto refuse = [&](const std::string& problem) {
    return InputError(path.string(), option, problem);
  };
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // follows links
  if (fs::is_directory(status)) throw refuse("is a folder, expected a file name");
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw refuse("is a device, FIFO or socket, not a regular file; refusing to replace it");
  }
  fs::path resolved = path;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(resolved, ec)); ++hops) {
    if (hops == kMaxLinkHops) throw refuse("is a loop of symbolic links");
    const fs::path target = fs::read_symlink(resolved, ec);
    if (ec) throw refuse("is a symbolic link that cannot be read: " + ec.message());
    resolved = target.is_absolute() ? target : resolved.parent_path() / target;
  }
  const fs::path absolute = fs::weakly_canonical(fs::absolute(resolved, ec), ec);
  return ec ? fs::absolute(resolved).lexically_normal() : absolute;
}

TemporaryFile::TemporaryFile(const fs::path& destination)
    : TemporaryFile(destination, destination.extension().string()) {}

TemporaryFile::TemporaryFile(const fs::path& destination, const std::string& extension)
    : destination_(destination) {
  static std::atomic<int> counter{0};
  const std::string kept = extension.size() <= 16 ? extension : "";
  std::error_code ec;
  do {
    path_ = destination;
    path_.replace_filename(".vmocap-" + std::to_string(::getpid()) + "-" +
                           std::to_string(++counter) + kept);
  } while (fs::exists(fs::symlink_status(path_, ec)));
  slot_ = Record(path_);
}

TemporaryFile::~TemporaryFile() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove(path_, ignored);
  }
  Forget(slot_);
}

void TemporaryFile::Commit() {
  std::error_code ec;
  fs::rename(path_, destination_, ec);
  if (ec) throw InputError(destination_.string(), "", "cannot be written: " + ec.message());
  committed_ = true;
  Forget(slot_);
  slot_ = -1;
}

void WriteWithAtomicRename(const fs::path& path,
                           const std::function<void(const fs::path&)>& write) {
  TemporaryFile temporary(ResolveOutputPath(path, ""));
  write(temporary.path());
  temporary.Commit();
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  WriteWithAtomicRename(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      const std::string reason = std::strerror(errno);
      throw InputError(path.string(), "", "cannot be written (" + reason + ")");
    }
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
