// HeadlessChromium's process handling with stand-in executables (no browser needed): a missing or
// non-executable path is bad input, an early exit and the output are seen, a running child is
// stopped.
#include "vmocap/detect/browser.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path Script(const std::string& name, const std::string& body) {
  const fs::path path = fs::temp_directory_path() / (name + std::to_string(::getpid()));
  std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

TEST(HeadlessChromium, AMissingExecutableIsBadInputNamingWhatToInstall) {
  try {
    HeadlessChromium chromium("/nonexistent/chromium", "http://127.0.0.1:1/");
    ADD_FAILURE() << "started";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/chromium");
    EXPECT_THAT(e.what(), HasSubstr("apt-get install chromium"));
  }
  EXPECT_THROW(CheckChromiumInstalled(fs::temp_directory_path()), InputError);
}

TEST(HeadlessChromium, SeesAnEarlyExitAndKeepsTheOutput) {
  const fs::path fake = Script("vmocap_fake_chromium_exit", "echo \"started with $*\"; exit 3");
  HeadlessChromium chromium(fake, "http://127.0.0.1:1/page/");
  std::optional<int> status;
  for (int i = 0; i < 500 && !status; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    status = chromium.Exited();
  }
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 3);
  const std::string log = chromium.LogTail(5);
  EXPECT_THAT(log, HasSubstr("--headless"));
  EXPECT_THAT(log, HasSubstr("--user-data-dir="));
  EXPECT_THAT(log, HasSubstr("http://127.0.0.1:1/page/"));
  fs::remove(fake);
}

TEST(HeadlessChromium, StopsARunningChildPromptly) {
  const fs::path fake = Script("vmocap_fake_chromium_run", "exec sleep 60");
  const auto start = std::chrono::steady_clock::now();
  {
    HeadlessChromium chromium(fake, "http://127.0.0.1:1/");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_FALSE(chromium.Exited().has_value());
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(4));
  fs::remove(fake);
}

}  // namespace
}  // namespace vmocap
