// A small fixed thread pool with one operation, ParallelFor. Work items are independent and their
// results are written to their own slots, so the outcome never depends on the thread count.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pendubench {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // threads <= 1: everything runs on the caller's thread
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(i) for i in [0, n), spread over the pool and the calling thread; returns when all
  // are done. fn must not throw. Not re-entrant: one ParallelFor at a time per pool.
  void ParallelFor(int n, const std::function<void(int)>& fn);

 private:
  void Work();
  void RunChunk();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0, next_ = 0, active_ = 0;
  long generation_ = 0;
  bool stop_ = false;
};

}  // namespace pendubench
