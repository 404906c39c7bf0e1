#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace nook {

bool StderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

ProgressReporter::ProgressReporter(std::string label, int64_t total)
    : ProgressReporter(std::move(label), total, StderrIsTerminal()) {}

ProgressReporter::ProgressReporter(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled),
      start_(std::chrono::steady_clock::now()) {}

ProgressReporter::~ProgressReporter() { Finish(); }

void ProgressReporter::Advance(int64_t count) {
  done_ += count;
  if (!enabled_) return;
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::steady_clock::now() - start_).count();
  int64_t last = last_draw_ms_;
  if (now_ms - last < 100) return;
  if (!last_draw_ms_.compare_exchange_strong(last, now_ms)) return;  // another thread draws
  Draw(false);
}

void ProgressReporter::Finish() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) Draw(true);
}

void ProgressReporter::Draw(bool final_line) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int64_t done = done_;
  if (total_ > 0) {
    std::fprintf(stderr, "\r%s: %lld/%lld (%.0f%%) %.1f s", label_.c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_),
                 100.0 * static_cast<double>(done) / static_cast<double>(total_), seconds);
  } else {
    std::fprintf(stderr, "\r%s: %lld %.1f s", label_.c_str(), static_cast<long long>(done), seconds);
  }
  if (final_line) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace nook
