// Error kinds of vmocap, kept apart as in STYLE.md:
//  - InputError: bad input from outside (a file, a field, a value). The CLI catches it once and
//  exits 2.
//  - VMOCAP_CHECK: a programming error (a broken invariant). Throws std::logic_error with file:line
//  and the
//    values; the CLI exits 1.
//  - Algorithm outcomes (lost track, diverged) are not errors: they are reported in result structs.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace vmocap {

// Bad input from outside: names the file, the place in it and what was expected.
class InputError : public std::runtime_error {
 public:
  // `file`: the path as the user gave it; `place`: field, line or frame; `expected`: what would be
  // valid.
  InputError(std::string file, std::string place, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& place() const { return place_; }

 private:
  std::string file_;
  std::string place_;
};

namespace internal {
// Builds the message of a failed VMOCAP_CHECK and throws std::logic_error when destroyed.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  [[noreturn]] ~CheckFailure() noexcept(false);
  template <typename T>
  CheckFailure& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};
}  // namespace internal

}  // namespace vmocap

// Checks an invariant; on failure throws std::logic_error("file:line: check failed: cond: <streamed
// values>").
#define VMOCAP_CHECK(cond) \
  if (cond) {              \
  } else                   \
    ::vmocap::internal::CheckFailure(__FILE__, __LINE__, #cond)
