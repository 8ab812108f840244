#include "vmocap/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>

namespace vmocap {
namespace {

TEST(RunAtOnce, RunsBothTheSecondOnAnotherThread) {
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id here_id, there_id;
  RunAtOnce([&] { here_id = std::this_thread::get_id(); },
            [&] { there_id = std::this_thread::get_id(); });
  EXPECT_EQ(here_id, caller);
  EXPECT_NE(there_id, caller);
  EXPECT_NE(there_id, std::thread::id());
}

TEST(RunAtOnce, WaitsForTheOtherAndRethrowsHeresFailureFirst) {
  std::atomic<bool> there_done{false};
  EXPECT_THROW(RunAtOnce([] { throw std::runtime_error("here"); },
                         [&] {
                           std::this_thread::sleep_for(std::chrono::milliseconds(50));
                           there_done = true;
                           throw std::logic_error("there");
                         }),
               std::runtime_error);
  EXPECT_TRUE(there_done);  // returned only once `there` had ended
  EXPECT_THROW(RunAtOnce([] {}, [] { throw std::logic_error("there"); }), std::logic_error);
}

}  // namespace
}  // namespace vmocap
