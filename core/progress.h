// Progress of long work (images rendered, views evaluated) on stderr. Draws a single updating
// line when stderr is a terminal and stays quiet otherwise, so logs and CI output stay clean.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace nook {

class ProgressReporter {
 public:
  // `label` names the unit of work ("images rendered"); `total` may be 0 when unknown.
  ProgressReporter(std::string label, int64_t total);
  // Forces the terminal check (tests); `enabled` false makes every call a no-op.
  ProgressReporter(std::string label, int64_t total, bool enabled);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // Adds `count` finished units; thread-safe, redraws at most ~10 times a second.
  void Advance(int64_t count = 1);
  // Ends the line (called by the destructor too).
  void Finish();
  int64_t done() const { return done_; }
  bool enabled() const { return enabled_; }

 private:
  void Draw(bool final_line);

  std::string label_;
  int64_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<int64_t> done_{0};
  std::atomic<int64_t> last_draw_ms_{-1000};
  std::chrono::steady_clock::time_point start_;
};

// True when stderr is an interactive terminal.
bool StderrIsTerminal();

}  // namespace nook
