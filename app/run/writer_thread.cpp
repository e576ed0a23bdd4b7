#include "app/run/writer_thread.hpp"

#include <ctime>

namespace rbcflow::app {

WriterThread::WriterThread(std::size_t capacity) : capacity_(capacity), thread_([this] { run(); }) {}

WriterThread::~WriterThread() {
  {
    std::lock_guard lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void WriterThread::post(std::function<void()> job) {
  std::unique_lock lock(m_);
  cv_.wait(lock, [&] { return jobs_.size() < capacity_ || error_; });
  if (error_) std::rethrow_exception(error_);
  jobs_.push_back(std::move(job));
  cv_.notify_all();
}

void WriterThread::check() {
  std::lock_guard lock(m_);
  if (error_) std::rethrow_exception(error_);
}

void WriterThread::finish() {
  std::unique_lock lock(m_);
  cv_.wait(lock, [&] { return (jobs_.empty() && !busy_) || error_; });
  if (error_) std::rethrow_exception(error_);
}

double WriterThread::cpuSeconds() {
  std::lock_guard lock(m_);
  return cpu_seconds_;
}

namespace {
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
}  // namespace

// Jobs run one at a time, in order; after an error the rest are dropped. Their CPU time adds up.
void WriterThread::run() {
  std::unique_lock lock(m_);
  while (true) {
    cv_.wait(lock, [&] { return !jobs_.empty() || stop_; });
    if (jobs_.empty()) return;
    std::function<void()> job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    std::exception_ptr err;
    const double cpu0 = threadCpuSeconds();
    try {
      job();
    } catch (...) {
      err = std::current_exception();
    }
    const double cpu = threadCpuSeconds() - cpu0;
    lock.lock();
    cpu_seconds_ += cpu;
    busy_ = false;
    if (err && !error_) error_ = err;
    if (error_) jobs_.clear();
    cv_.notify_all();
  }
}

}  // namespace rbcflow::app
