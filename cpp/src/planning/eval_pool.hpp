#pragma once
// A small pool of worker threads for the GA's evaluations, one job per generation.
//
// Why not an OpenMP team: libgomp's threads spin at the end of a parallel region (its default
// wait policy, fixed when the library loads, so the core cannot change it). On a machine where
// the other core is busy, the spinning worker is a CPU hog to the scheduler, gets time slices of
// milliseconds, and the generation waits for whichever item it was preempted in: two threads
// ran slower than one (bench/RESULTS.md, "A busy machine"). Here the workers sleep on a
// condition variable between generations (a woken sleeper is scheduled promptly) and items are
// handed out one at a time from an atomic counter, so the calling thread takes every item a
// late or preempted worker has not claimed yet. The caller never waits for a worker that has
// not started; it waits only for items already claimed. A job too small to gain from a second
// thread (under 0.3 ms by the caller's own timing of earlier jobs) runs on the caller alone, as
// does the first job (which gives that timing); the threads start when a job first needs them.
//
//
// A worker preempted in the middle of an item still makes the caller wait for it, and on a
// machine with more runnable threads than cores (or where the scheduler gives the process, not
// each thread, its share) that wait can cost more than the second thread gains. So every
// parallel job is timed against the caller's pace in its latest job alone (seconds per item
// times the count: what the caller alone would have taken); a job that came out slower sends
// the next jobs to the caller alone, 1 after the first loss, twice as many after each further
// loss in a row (at most kMaxSerialRun), and the pool is tried again after them. Every
// kSerialProbe-th job in a row that would run in parallel runs alone instead, to keep that pace
// current as the machine's load changes.
//
// run(count, body) calls body(item, slot) once for every item in [0, count): slot 0 is the
// calling thread, 1..workers the pool's threads (each slot is used by one thread at a time, so
// per-slot scratch space needs no lock). body must not throw (catch inside it).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace bezga::detail {

// The machine refused to start a worker thread (std::thread's std::system_error, as under a
// limit on processes): the threads started before it, and the system's words.
struct ThreadStartFailed : std::runtime_error {
  ThreadStartFailed(int started, std::string reason)
      : std::runtime_error("cannot start a thread: " + reason), started(started), reason(std::move(reason)) {}
  int started;
  std::string reason;
};

class EvalPool {
 public:
  explicit EvalPool(int workers);
  ~EvalPool();
  EvalPool(const EvalPool&) = delete;
  EvalPool& operator=(const EvalPool&) = delete;

  // Throws ThreadStartFailed when the first parallel job cannot start its workers.
  void run(int count, const std::function<void(int item, int slot)>& body);

  // How many parallel jobs came out slower than the caller alone (each one started a serial run).
  int lost_jobs() const { return lost_jobs_; }

 private:
  void work(int slot);
  void start_workers();
  int drain(std::uint32_t job, int slot);  // returns the items this thread ran
  bool parallel_pays(int count);           // false: this job runs on the caller alone
  void judge(double parallel_seconds, double alone_seconds);

  // Jobs expected to take less than this on the caller alone skip the workers. The estimate is
  // the caller's own time per item in earlier jobs, so the choice never changes a result.
  static constexpr double kMinParallelSeconds = 300e-6;
  double item_seconds_ = 0;
  int workers_ = 0;

  static constexpr int kMaxSerialRun = 64;
  static constexpr int kSerialProbe = 16;
  double alone_item_seconds_ = 0;  // the caller's seconds per item in its latest job alone
  int serial_run_ = 0;             // the length of the last serial run after a loss, 0 after a gain
  int serial_left_ = 0;            // jobs still to run on the caller alone
  int parallel_in_a_row_ = 0;
  int lost_jobs_ = 0;

  // The job's number in the high 32 bits, the next unclaimed item in the low 32: a worker that
  // wakes late for job k cannot claim an item of job k + 1.
  std::atomic<std::uint64_t> ticket_{0};
  std::atomic<int> finished_{0};
  std::atomic<int> count_{0};  // atomic: a worker late from the last job may read it as the next one starts
  const std::function<void(int, int)>* body_ = nullptr;

  std::mutex mutex_;
  std::condition_variable wake_;  // workers: a new job, or stop
  std::condition_variable done_;  // caller: the last claimed item finished
  std::uint32_t job_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace bezga::detail
