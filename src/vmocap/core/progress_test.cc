// Tests of the progress reporter's log mode (stderr not a terminal, as under ctest).
#include "vmocap/core/progress.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <string>

namespace vmocap {
namespace {

TEST(ProgressReporter, WritesPlainLinesToALog) {
  if (::isatty(STDERR_FILENO)) GTEST_SKIP() << "stderr is a terminal: the refreshed-line mode";
  testing::internal::CaptureStderr();
  {
    ProgressReporter progress("refine", 10, 0, /*log_interval_s=*/0);
    EXPECT_FALSE(progress.enabled());
    progress.Update(4);
    progress.Update(10);
    progress.Update(10);  // completes once
  }
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("refine: 4/10 frames, "), std::string::npos) << log;
  EXPECT_NE(log.find("refine: 10/10 frames, "), std::string::npos) << log;
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 2) << log;
}

TEST(ProgressReporter, KeepsAShortRunQuietInALog) {
  if (::isatty(STDERR_FILENO)) GTEST_SKIP() << "stderr is a terminal: the refreshed-line mode";
  testing::internal::CaptureStderr();
  {
    ProgressReporter progress("fit", 3);  // the default interval: seconds
    progress.Update(1);
    progress.Update(3);
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace vmocap
