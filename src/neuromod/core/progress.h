// Progress reporting for long commands, per the CLI contract: on a TTY a progress bar with ETA on
// stderr; without a TTY, plain progress lines at most every few seconds; nothing with --quiet.
// A process-wide sink can take the lines instead of stderr (the Python bindings hand them to a
// Python callback, so that progress goes through sys.stderr or a notebook's bar).
#ifndef NEUROMOD_CORE_PROGRESS_H_
#define NEUROMOD_CORE_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace neuromod {

// One progress line as data.
struct ProgressEvent {
  std::string label;
  int64_t done = 0;
  int64_t total = 0;
  std::string status;
  double elapsed_seconds = 0;
  double eta_seconds = 0;
  bool final_line = false;
};
using ProgressSink = std::function<void(const ProgressEvent&)>;
// Sends every non-quiet progress line to `sink` instead of stderr (an empty sink: stderr again);
// returns the previous sink. Calls are serialised, from whichever thread reports progress.
ProgressSink SetProgressSink(ProgressSink sink);

class Progress {
 public:
  // `total` units of work (e.g. environment steps); `label` prefixes every line.
  Progress(std::string label, int64_t total, bool quiet);
  ~Progress();

  // Sets the amount of work done and an optional status text (e.g. "task 3/8").
  void Update(int64_t done, const std::string& status = "");
  void Finish(const std::string& status = "");

  static bool StderrIsTty();

 private:
  void Print(bool final_line);

  std::string label_;
  int64_t total_;
  int64_t done_ = 0;
  std::string status_;
  bool quiet_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace neuromod

#endif  // NEUROMOD_CORE_PROGRESS_H_
