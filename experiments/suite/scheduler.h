// Who runs what next: the scheduler hands parallel runs to any worker and serial-only runs
// (OptimizerInfo::serial_only, e.g. Ipopt whose linear solver is not thread-safe) one at a time,
// so the other workers keep taking parallel runs meanwhile and wait only when nothing else is left;
// the progress line on stderr counts what finished.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>

#include "experiments/suite/run_list.h"

namespace pendubench {

class Scheduler {
 public:
  Scheduler(std::deque<RunSpec> parallel, std::deque<RunSpec> serial, const std::atomic<bool>* stop);
  // False when nothing is left (or a stop was requested).
  bool Next(RunSpec* spec, bool* serial);
  void Done(bool serial);

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<RunSpec> parallel_, serial_;
  bool serial_running_ = false;
  const std::atomic<bool>* stop_;
};

// Progress on stderr: a redrawn bar on a terminal, a plain line every 10% or 10 s otherwise.
class Progress {
 public:
  Progress(int total, bool enabled);
  void Add(bool unsuccessful, bool error);
  void Interrupted();

 private:
  double Elapsed() const;
  std::string Eta(double t) const;
  int total_, done_ = 0, unsuccessful_ = 0, errors_ = 0;
  bool enabled_, tty_;
  int bucket_ = 0;
  double last_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace pendubench
