// Progress reporting for long commands, per the CLI contract: on a TTY a progress bar with ETA on
// stderr; without a TTY, plain progress lines at most every few seconds; nothing with --quiet.
#ifndef NEUROMOD_CORE_PROGRESS_H_
#define NEUROMOD_CORE_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <string>

namespace neuromod {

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
