// The simulation's persistent thread pool: threads are created once (with the Simulation) and
// wait between parallel sections; the calling thread takes part in every section.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "sim/parallel.h"

namespace sds {

class ThreadPool final : public ChunkRunner {
 public:
  explicit ThreadPool(int threads);  // threads >= 1 (1: everything runs on the caller)
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  void run(std::size_t chunks, const std::function<void(std::size_t)>& body) override;

 private:
  void work(std::uint64_t& seen);
  void take_chunks();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<std::uint64_t> generation_{0};
  bool stop_ = false;
  const std::function<void(std::size_t)>* body_ = nullptr;
  std::size_t chunks_ = 0;
  std::atomic<std::size_t> next_{0};
  std::atomic<int> busy_{0};
  std::mutex error_mutex_;
  std::exception_ptr error_;  // the first exception a chunk threw in this section
};

}  // namespace sds
