#include "vmocap/core/error.h"

namespace vmocap {

InputError::InputError(std::string file, std::string place, std::string problem)
    : std::runtime_error(file + (place.empty() ? "" : ": " + place) + ": " + problem),
      file_(std::move(file)),
      place_(std::move(place)) {}

namespace internal {

CheckFailure::CheckFailure(const char* file, int line, const char* condition) {
  stream_ << file << ":" << line << ": check failed: " << condition << ": ";
}

CheckFailure::~CheckFailure() noexcept(false) { throw std::logic_error(stream_.str()); }

}  // namespace internal
}  // namespace vmocap
