// Headless chromium launched with fork/exec, watched with waitpid and stopped with signals.
#include "vmocap/detect/browser.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include "vmocap/core/error.h"

namespace vmocap {
namespace fs = std::filesystem;

namespace {

// The flags this machine class needs (tests/e2e/run_e2e.sh uses the same): no GPU (WebGL falls back
// to SwiftShader, which chromium only allows when asked), no sandbox (it cannot start as root or in
// many containers; the page is vmocap's own and the browser reaches nothing but vmocap's loopback
// server), and none of chromium's own network traffic.
const char* const kFlags[] = {
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--mute-audio",
};

fs::path MakeTemporaryFolder() {
  std::string pattern = (fs::temp_directory_path() / "vmocap-chromium-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary folder " + pattern + ": " +
                             std::generic_category().message(errno));
  }
  return pattern;
}

}  // namespace

void CheckChromiumInstalled(const fs::path& executable) {
  if (::access(executable.c_str(), X_OK) != 0 || fs::is_directory(executable)) {
    throw InputError(executable.string(),
                     "",
                     "chromium is not installed there: vmocap detect runs the detector in headless "
                     "chromium (Debian: sudo apt-get install chromium; or set VMOCAP_CHROMIUM to "
                     "its path)");
  }
}

HeadlessChromium::HeadlessChromium(const fs::path& executable, const std::string& url) {
  CheckChromiumInstalled(executable);
  folder_ = MakeTemporaryFolder();
  const fs::path log = folder_ / "chromium.log";
  std::vector<std::string> args = {executable.string()};
  args.insert(args.end(), std::begin(kFlags), std::end(kFlags));
  args.push_back("--user-data-dir=" + (folder_ / "profile").string());
  args.push_back(url);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (log_fd < 0 || null_fd < 0) {
    if (log_fd >= 0) ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    std::error_code ec;
    fs::remove_all(folder_, ec);
    throw std::runtime_error("cannot open " + log.string() + " for chromium's output");
  }
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ == 0) {
    // The child: only async-signal-safe calls until exec. Chromium dies with vmocap (the forking
    // thread is the caller's, which outlives this object).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    // A process group of its own: the browser's helper processes (renderer, GPU, network) can be
    // waited for and stopped together after the browser itself has exited.
    ::setpgid(0, 0);
    ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(log_fd);
  ::close(null_fd);
  if (pid_ > 0) ::setpgid(pid_, pid_);  // also here, so that it holds before the first kill()
  if (pid_ < 0) {
    std::error_code ec;
    fs::remove_all(folder_, ec);
    throw std::runtime_error("cannot start " + executable.string() + ": fork failed");
  }
}

HeadlessChromium::~HeadlessChromium() {
  using std::chrono::milliseconds;
  // Polls `done` every 20 ms for at most `limit`; returns whether it became true.
  auto wait_for = [](const std::function<bool()>& done, milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!done()) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(milliseconds(20));
    }
    return true;
  };
  if (pid_ > 0) {
    if (!Exited()) ::kill(pid_, SIGTERM);
    if (!wait_for([this] { return Exited().has_value(); }, milliseconds(5000))) {
      ::kill(-pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    // The helpers outlive the browser briefly and still write into the profile: wait for the whole
    // group to be gone before removing it.
    auto group_gone = [this] { return ::kill(-pid_, 0) != 0 && errno == ESRCH; };
    if (!wait_for(group_gone, milliseconds(3000))) {
      ::kill(-pid_, SIGKILL);
      wait_for(group_gone, milliseconds(1000));
    }
  }
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::error_code ec;
    fs::remove_all(folder_, ec);
    if (!ec) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

std::optional<int> HeadlessChromium::Exited() {
  if (status_ || pid_ <= 0) return status_;
  int status = 0;
  const pid_t done = ::waitpid(pid_, &status, WNOHANG);
  if (done == pid_) {
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  return status_;
}

std::string HeadlessChromium::LogTail(int lines) const {
  std::ifstream in(folder_ / "chromium.log");
  std::deque<std::string> tail;
  for (std::string line; std::getline(in, line);) {
    // Chromium reports on every start that it finds no D-Bus session (there is none headless).
    if (line.find("dbus") != std::string::npos) continue;
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > lines) tail.pop_front();
  }
  std::string text;
  for (const std::string& line : tail) text += "  " + line + "\n";
  return text.empty() ? "  (no output)\n" : text;
}

}  // namespace vmocap
