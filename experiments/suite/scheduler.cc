#include "experiments/suite/scheduler.h"

#include <unistd.h>

#include <cstdio>
#include <utility>

namespace pendubench {

Scheduler::Scheduler(std::deque<RunSpec> parallel, std::deque<RunSpec> serial, const std::atomic<bool>* stop)
    : parallel_(std::move(parallel)), serial_(std::move(serial)), stop_(stop) {}

bool Scheduler::Next(RunSpec* spec, bool* serial) {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    if (stop_ && stop_->load()) return false;
    if (!serial_.empty() && !serial_running_) {
      *spec = serial_.front();
      serial_.pop_front();
      serial_running_ = true;
      *serial = true;
      return true;
    }
    if (!parallel_.empty()) {
      *spec = parallel_.front();
      parallel_.pop_front();
      *serial = false;
      return true;
    }
    if (serial_.empty()) return false;
    cv_.wait_for(lock, std::chrono::milliseconds(200));  // a serial run is going; poll the stop flag
  }
}

void Scheduler::Done(bool serial) {
  std::lock_guard<std::mutex> lock(mu_);
  if (serial) serial_running_ = false;
  cv_.notify_all();
}

Progress::Progress(int total, bool enabled) : total_(total), enabled_(enabled), tty_(::isatty(2)) {}

void Progress::Add(bool unsuccessful, bool error) {
  ++done_;
  unsuccessful_ += unsuccessful;
  errors_ += error;
  if (!enabled_ || total_ == 0) return;
  const double t = Elapsed();
  if (tty_) {
    if (t - last_ < 0.1 && done_ < total_) return;
    last_ = t;
    const int width = 30, fill = width * done_ / total_;
    std::string bar(fill, '=');
    bar.resize(width, ' ');
    std::fprintf(stderr, "\r[%s] %d/%d  unsuccessful %d  errors %d  %s\x1b[K", bar.c_str(), done_, total_,
                 unsuccessful_, errors_, Eta(t).c_str());
    if (done_ == total_) std::fprintf(stderr, "\n");
  } else {
    const int bucket = 10 * done_ / total_;
    if (bucket == bucket_ && t - last_ < 10 && done_ < total_) return;
    bucket_ = bucket;
    last_ = t;
    std::fprintf(stderr, "progress %d/%d runs  unsuccessful %d  errors %d  elapsed %.0f s  %s\n", done_, total_,
                 unsuccessful_, errors_, t, Eta(t).c_str());
  }
  std::fflush(stderr);
}

void Progress::Interrupted() {
  if (enabled_)
    std::fprintf(stderr, "%sinterrupted: finishing the running runs, starting no new ones\n", tty_ ? "\n" : "");
}

double Progress::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::Eta(double t) const {
  if (done_ == 0) return "ETA ?";
  char buf[64];
  std::snprintf(buf, sizeof buf, "ETA %.0f s", t / done_ * (total_ - done_));
  return buf;
}

}  // namespace pendubench
