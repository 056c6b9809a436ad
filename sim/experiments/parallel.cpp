#include "sim/experiments/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "sim/physics/hexapod_world.hpp"

namespace hexapod {

int ResolveWorkers(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

bool ParallelFor(std::size_t count, int workers, const std::function<void(std::size_t)>& body,
                 const ProgressFn& progress, const CancelToken* cancel) {
  const int n = static_cast<int>(
      std::clamp<std::size_t>(count, 1, static_cast<std::size_t>(ResolveWorkers(workers))));
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;  // guards error and running
  std::condition_variable finished;
  int running = n;
  const auto stop = [&] { return failed.load() || (cancel != nullptr && cancel->load()); };

  auto work = [&] {
    EnsureOdeForThisThread();
    for (std::size_t i = next++; i < count && !stop(); i = next++) {
      try {
        body(i);
        ++done;
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
    const std::lock_guard lock(mutex);
    if (--running == 0) finished.notify_all();
  };

  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(n));
  for (int t = 0; t < n; ++t) threads.emplace_back(work);
  {
    // The calling thread only reports progress; it wakes at least every 100 ms.
    std::unique_lock lock(mutex);
    while (running > 0) {
      finished.wait_for(lock, std::chrono::milliseconds(100));
      if (progress && running > 0) {
        lock.unlock();
        progress(done.load(), count);
        lock.lock();
      }
    }
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(done.load(), count);
  return done.load() == count;
}

}  // namespace hexapod
