// The one logging facade of nook: leveled messages on stderr. Library code logs through this,
// never through printf or std::cout (stdout belongs to the commands' results).
#pragma once

#include <sstream>
#include <string>

namespace nook {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kSilent = 4 };

// Messages below this level are dropped. Default kInfo; the CLI sets it from --verbose/--quiet.
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();

// Writes "[level] message\n" to stderr when level >= the current level. Thread-safe.
void LogMessage(LogLevel level, const std::string& message);

namespace internal {
class LogLine {
 public:
  explicit LogLine(LogLevel level) : level_(level) {}
  LogLine(const LogLine&) = delete;
  LogLine& operator=(const LogLine&) = delete;
  ~LogLine() { LogMessage(level_, stream_.str()); }
  std::ostringstream& stream() { return stream_; }

 private:
  LogLevel level_;
  std::ostringstream stream_;
};
}  // namespace internal

}  // namespace nook

namespace nook::internal {
// Turns the streamed expression into void so the macro is one expression (safe inside an
// unbraced if/else, the glog idiom).
struct LogVoidify {
  void operator&(std::ostream&) {}
};
}  // namespace nook::internal

// NOOK_LOG(kInfo) << "planned " << n << " viewpoints";
#define NOOK_LOG(level)                                   \
  (::nook::LogLevel::level < ::nook::GetLogLevel())       \
      ? (void)0                                           \
      : ::nook::internal::LogVoidify() & ::nook::internal::LogLine(::nook::LogLevel::level).stream()
