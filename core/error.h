// Error types and CHECK macros shared by every module.
//
// Three channels (docs/ARCHITECTURE.md): programmer errors throw nook::InternalError from NOOK_CHECK
// with file:line; bad user input throws nook::InputError whose message names the file and the field;
// algorithm outcomes are returned as result structs, never thrown.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace nook {

// Base of every error nook throws; the CLI prints what() on one line and exits non-zero.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A broken invariant inside nook (a bug), raised by NOOK_CHECK.
class InternalError : public Error {
 public:
  using Error::Error;
};

// The user's input is wrong: a file that cannot be read, a field out of range. The message names
// the file and, for JSON, the path of the field (e.g. "objects[2].z_max_m").
class InputError : public Error {
 public:
  using Error::Error;
};

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);
}  // namespace internal

}  // namespace nook

// NOOK_CHECK(cond) << "context";  throws nook::InternalError("file:line: check failed: cond: context").
// One expression (safe inside an unbraced if/else).
#define NOOK_CHECK(condition)                   \
  (condition) ? (void)0                         \
              : ::nook::internal::CheckVoidify() & \
                    ::nook::internal::CheckMessage(__FILE__, __LINE__, #condition).stream()

namespace nook::internal {
struct CheckVoidify {
  void operator&(std::ostream&) {}
};
// Collects the streamed context of a failed NOOK_CHECK and throws in the destructor's stead.
class CheckMessage {
 public:
  CheckMessage(const char* file, int line, const char* condition)
      : file_(file), line_(line), condition_(condition) {}
  CheckMessage(const CheckMessage&) = delete;
  CheckMessage& operator=(const CheckMessage&) = delete;
  [[noreturn]] ~CheckMessage() noexcept(false) {
    ThrowCheckFailure(file_, line_, condition_, stream_.str());
  }
  std::ostringstream& stream() { return stream_; }

 private:
  const char* file_;
  int line_;
  const char* condition_;
  std::ostringstream stream_;
};
}  // namespace nook::internal
