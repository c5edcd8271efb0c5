#include "eval_pool.hpp"

#include <algorithm>
#include <chrono>

namespace bezga::detail {

EvalPool::EvalPool(int workers) : workers_(workers > 0 ? workers : 0) {}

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
  const auto start = std::chrono::steady_clock::now();
  const auto since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto learn = [&](int items, double seconds) {  // the caller's seconds per item, for the next job's choice
    if (items <= 0) return;
    const double per_item = seconds / items;
    item_seconds_ = item_seconds_ > 0 ? 0.5 * (item_seconds_ + per_item) : per_item;
  };
  if (!parallel_pays(count)) {
    for (int item = 0; item < count; ++item) body(item, 0);
    const double seconds = since_start();
    learn(count, seconds);
    alone_item_seconds_ = seconds / count;
    return;
  }
  start_workers();
  std::uint32_t job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job = ++job_;
    body_ = &body;
    count_.store(count, std::memory_order_relaxed);
    finished_.store(0, std::memory_order_relaxed);
    ticket_.store(static_cast<std::uint64_t>(job) << 32, std::memory_order_release);
  }
  wake_.notify_all();
  learn(drain(job, 0), since_start());
  if (finished_.load(std::memory_order_acquire) != count) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_.load(std::memory_order_acquire) == count; });
  }
  judge(since_start(), alone_item_seconds_ * count);
}

// The first job, any job too small to pay for waking a worker (and for waiting on a preempted
// one), the jobs of a serial run after a loss and each probe of the pace alone run on the caller.
bool EvalPool::parallel_pays(int count) {
  if (workers_ == 0 || item_seconds_ == 0 || count * item_seconds_ < kMinParallelSeconds) return false;
  if (serial_left_ > 0) {
    --serial_left_;
    return false;
  }
  if (++parallel_in_a_row_ >= kSerialProbe) {
    parallel_in_a_row_ = 0;
    return false;
  }
  return true;
}

void EvalPool::judge(double parallel_seconds, double alone_seconds) {
  if (parallel_seconds <= alone_seconds) {
    serial_run_ = 0;
    return;
  }
  ++lost_jobs_;
  serial_run_ = serial_run_ == 0 ? 1 : std::min(2 * serial_run_, kMaxSerialRun);
  serial_left_ = serial_run_;
}

// The workers start with the first job that needs them. When the machine refuses one, the
// workers already started are stopped and joined before ThreadStartFailed says how many ran.
void EvalPool::start_workers() {
  if (!threads_.empty()) return;
  threads_.reserve(workers_);
  for (int slot = 1; slot <= workers_; ++slot) {
    try {
      threads_.emplace_back([this, slot] { work(slot); });
    } catch (const std::system_error& e) {
      const int started = static_cast<int>(threads_.size());
      {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
      }
      wake_.notify_all();
      for (std::thread& t : threads_) t.join();
      threads_.clear();
      stop_ = false;
      throw ThreadStartFailed(started + 1, e.code().message());  // + 1: the caller's own thread
    }
  }
}

int EvalPool::drain(std::uint32_t job, int slot) {
  int items = 0;
  std::uint64_t t = ticket_.load(std::memory_order_acquire);
  for (;;) {
    if (static_cast<std::uint32_t>(t >> 32) != job) return items;  // a later job began
    const int item = static_cast<int>(static_cast<std::uint32_t>(t));
    if (item >= count_.load(std::memory_order_relaxed)) return items;  // none left to claim
    if (!ticket_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    (*body_)(item, slot);
    ++items;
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
