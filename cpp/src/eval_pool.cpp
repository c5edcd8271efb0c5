#include "eval_pool.hpp"

namespace bezga::detail {

EvalPool::EvalPool(int workers) {
  threads_.reserve(workers > 0 ? workers : 0);
  for (int slot = 1; slot <= workers; ++slot) threads_.emplace_back([this, slot] { work(slot); });
}

EvalPool::~EvalPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void EvalPool::run(int count, const std::function<void(int, int)>& body) {
  if (count <= 0) return;
  std::uint32_t job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job = ++job_;
    body_ = &body;
    count_.store(count, std::memory_order_relaxed);
    finished_.store(0, std::memory_order_relaxed);
    ticket_.store(static_cast<std::uint64_t>(job) << 32, std::memory_order_release);
  }
  if (!threads_.empty()) wake_.notify_all();
  drain(job, 0);
  if (finished_.load(std::memory_order_acquire) == count) return;
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return finished_.load(std::memory_order_acquire) == count; });
}

void EvalPool::drain(std::uint32_t job, int slot) {
  std::uint64_t t = ticket_.load(std::memory_order_acquire);
  for (;;) {
    if (static_cast<std::uint32_t>(t >> 32) != job) return;                 // a later job began
    const int item = static_cast<int>(static_cast<std::uint32_t>(t));
    if (item >= count_.load(std::memory_order_relaxed)) return;                                         // none left to claim
    if (!ticket_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    (*body_)(item, slot);
    if (finished_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_.load(std::memory_order_relaxed) && slot != 0) {
      std::lock_guard<std::mutex> lock(mutex_);  // so the caller cannot miss the notification
      done_.notify_one();
    }
    t = ticket_.load(std::memory_order_acquire);
  }
}

void EvalPool::work(int slot) {
  std::uint32_t seen = 0;
  for (;;) {
    std::uint32_t job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || job_ != seen; });
      if (stop_) return;
      job = seen = job_;
    }
    drain(job, slot);
  }
}

}  // namespace bezga::detail
