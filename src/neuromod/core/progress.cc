#include "neuromod/core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <mutex>
#include <utility>

namespace neuromod {
namespace {
std::mutex& SinkMutex() {
  static std::mutex mutex;
  return mutex;
}
ProgressSink& Sink() {
  static ProgressSink sink;
  return sink;
}
bool HasSink() {
  const std::lock_guard<std::mutex> lock(SinkMutex());
  return static_cast<bool>(Sink());
}

std::string FormatSeconds(double s) {
  char buf[32];
  const int total = static_cast<int>(s + 0.5);
  if (total >= 3600) {
    std::snprintf(buf, sizeof buf, "%dh%02dm", total / 3600, (total / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dm%02ds", total / 60, total % 60);
  }
  return buf;
}
}  // namespace

ProgressSink SetProgressSink(ProgressSink sink) {
  const std::lock_guard<std::mutex> lock(SinkMutex());
  return std::exchange(Sink(), std::move(sink));
}

bool Progress::StderrIsTty() { return ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string label, int64_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(StderrIsTty() && !HasSink()) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  if (!finished_ && tty_ && !quiet_) std::fputc('\n', stderr);
}

void Progress::Update(int64_t done, const std::string& status) {
  done_ = done;
  status_ = status;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since >= (tty_ ? 0.2 : HasSink() ? 1.0 : 5.0)) {
    last_print_ = now;
    Print(false);
  }
}

void Progress::Finish(const std::string& status) {
  done_ = total_;
  if (!status.empty()) status_ = status;
  Print(true);
  finished_ = true;
}

void Progress::Print(bool final_line) {
  if (quiet_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1;
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  {
    const std::lock_guard<std::mutex> lock(SinkMutex());
    if (Sink()) {
      Sink()({label_, done_, total_, status_, elapsed, eta, final_line});
      return;
    }
  }
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %5.1f%% %s elapsed %s ETA %s\033[K", label_.c_str(),
                 bar.c_str(), 100 * fraction, status_.c_str(), FormatSeconds(elapsed).c_str(),
                 FormatSeconds(eta).c_str());
    if (final_line) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "%s: %.1f%% %s (elapsed %s, ETA %s)\n", label_.c_str(), 100 * fraction,
                 status_.c_str(), FormatSeconds(elapsed).c_str(), FormatSeconds(eta).c_str());
  }
  std::fflush(stderr);
}

}  // namespace neuromod
