#include "vmocap/core/parallel.h"

#include <exception>
#include <future>

namespace vmocap {

void RunAtOnce(const std::function<void()>& here, const std::function<void()>& there) {
  std::future<void> other = std::async(std::launch::async, there);
  std::exception_ptr error;
  try {
    here();
  } catch (...) {
    error = std::current_exception();
  }
  // Waited for on every path: `there` may refer to the caller's locals.
  try {
    other.get();
  } catch (...) {
    if (!error) error = std::current_exception();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace vmocap
