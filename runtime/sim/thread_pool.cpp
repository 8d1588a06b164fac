#include "sim/thread_pool.h"

#include <utility>

namespace sds {

namespace {
// A spin-wait hint to the processor (no system call).
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}
}  // namespace

ThreadPool::ThreadPool(int threads) {
  for (int t = 1; t < threads; ++t)
    workers_.emplace_back([this] {
      std::uint64_t seen = 0;
      work(seen);
    });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::take_chunks() {
  // An exception (bad_alloc in a body, say) must not escape a worker (std::terminate) nor
  // unwind run() while workers still call *body_: the first one is kept, the remaining
  // chunks are skipped, and run() rethrows it once every thread has stopped.
  try {
    for (std::size_t c = next_.fetch_add(1); c < chunks_; c = next_.fetch_add(1)) (*body_)(c);
  } catch (...) {
    next_.store(chunks_);
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void ThreadPool::work(std::uint64_t& seen) {
  for (;;) {
    // A short spin first: the step runs many short sections back to back. Pausing in place
    // first (a section posted within some microseconds is taken at once, where a yield is a
    // system call), then yielding, then sleeping.
    for (int spin = 0; spin < 20000 && generation_.load(std::memory_order_acquire) == seen; ++spin) cpu_relax();
    for (int spin = 0; spin < 4000 && generation_.load(std::memory_order_acquire) == seen; ++spin)
      std::this_thread::yield();
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [&] { return generation_.load() != seen; });
    seen = generation_.load();
    if (stop_) return;
    lock.unlock();
    take_chunks();
    if (busy_.fetch_sub(1) == 1) {
      std::lock_guard<std::mutex> done_lock(mutex_);
      done_.notify_one();
    }
  }
}

void ThreadPool::run(std::size_t chunks, const std::function<void(std::size_t)>& body) {
  if (workers_.empty() || chunks <= 1) {
    for (std::size_t c = 0; c < chunks; ++c) body(c);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    chunks_ = chunks;
    next_.store(0);
    busy_.store(static_cast<int>(workers_.size()));
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  take_chunks();
  // The workers usually finish within microseconds of this thread: wait for them in place
  // before sleeping on the condition variable (a sleep and a wake-up cost far more).
  for (int spin = 0; spin < 20000 && busy_.load(std::memory_order_acquire) != 0; ++spin) cpu_relax();
  if (busy_.load(std::memory_order_acquire) != 0) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return busy_.load() == 0; });
  }
  if (error_) {
    std::exception_ptr e = std::exchange(error_, nullptr);
    std::rethrow_exception(e);
  }
}

}  // namespace sds
