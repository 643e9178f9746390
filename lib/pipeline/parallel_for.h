// A small thread pool for work on independent items (files, runs) whose results go to slots of
// their own, so that the output does not depend on the number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ridesense::pipeline {

/// The default number of threads: the machine's cores (at least 1).
inline int default_jobs() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

/// Runs `work(k)` for every k in [0, count) on min(jobs, count) threads (the calling thread is one
/// of them), items taken in increasing order. If items throw, the error of the lowest such k is
/// rethrown after every thread has stopped (items above it are skipped, those below it all run),
/// so that the error, like the results, is the same for every `jobs`. `work` must only write to
/// the k-th slot of its outputs (or lock).
template <class Work>
void parallel_for_each(std::size_t count, int jobs, Work work) {
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::size_t first_failed = count;
  std::exception_ptr first_error;
  auto worker = [&]() {
    for (std::size_t k = next++; k < count; k = next++) {
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (k > first_failed) continue;
      }
      try {
        work(k);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (k < first_failed) {
          first_failed = k;
          first_error = std::current_exception();
        }
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, jobs)), count);
  std::vector<std::thread> pool;
  for (std::size_t j = 1; j < threads; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace ridesense::pipeline
