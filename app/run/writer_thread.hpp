// WriterThread: runs output jobs in order on a thread of its own, so that writing files never
// happens on the stepping thread. The queue is bounded: post() waits while it is full, which
// bounds the memory held by queued snapshots. A job that throws stops the thread; its message
// is rethrown by the next post(), check() or finish() on the posting thread.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace rbcflow::app {

class WriterThread {
 public:
  explicit WriterThread(std::size_t capacity = 4);
  ~WriterThread();  // finishes the queued jobs
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;

  void post(std::function<void()> job);
  // Rethrow the first job error, if any.
  void check();
  // Wait until every queued job has run, then rethrow the first job error, if any.
  void finish();
  // CPU time the jobs took on this thread so far [s] (work they hand to other threads excluded).
  double cpuSeconds();

 private:
  void run();

  std::size_t capacity_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool busy_ = false, stop_ = false;
  double cpu_seconds_ = 0;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace rbcflow::app
