// Numbered chunks of work on a few threads, for the long checks: the exhaustive and sampled
// format checks (exhaustive.cpp) and rtl/harness's block checks (block_exhaustive.cpp,
// nvfp4_check.cpp). Each worker builds its own state on its own thread (a Verilated model is
// not thread-safe) and claims chunks in order; the calling thread reports progress about every
// second; the first exception, or `stop()` turning true, stops the other workers after their
// current chunk; the exception is rethrown to the caller once all have stopped.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vapr::verify {

/// make_worker(w) runs once on worker w's thread (w < max(1, threads)) and returns the
/// function it calls with each chunk it claims; `progress()` runs on the calling thread;
/// `stop()` (thread-safe) is asked before each claim.
template <class MakeWorker>
void for_each_chunk(uint64_t chunks, int threads, MakeWorker make_worker, const std::function<void()>& progress,
                    const std::function<bool()>& stop = {}) {
  const int workers = std::max(1, threads);
  std::atomic<uint64_t> next{0};
  std::atomic<int> running{workers};
  std::mutex mutex;
  std::exception_ptr failure;
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      try {
        auto work = make_worker(w);
        for (uint64_t c; !(stop && stop()) && (c = next.fetch_add(1)) < chunks;) work(c);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = chunks;  // the others stop after their current chunk
      }
      running.fetch_sub(1);
    });
  for (auto last = std::chrono::steady_clock::now(); running.load() > 0;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (progress && std::chrono::steady_clock::now() - last >= std::chrono::seconds(1)) {
      progress();
      last = std::chrono::steady_clock::now();
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace vapr::verify
