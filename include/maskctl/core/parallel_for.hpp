#pragma once
// f(i) for i in [0, n) on `threads` threads (0: all cores), each index once. Callers whose
// results must not depend on the thread count write each i's result to its own slot.
// An exception thrown by f stops the others from taking new indices and is rethrown to the
// caller (the first one, by index order of throwing), so a bad input is an error, not a
// std::terminate from a worker thread.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace maskctl {

inline int thread_count(int threads) { return threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency())); }

// `on_thread_start()` runs once on each worker before its first index, and what it returns lives
// until the worker's last index is done: a scope guard for per-thread settings such as
// libtorch's intra-op threads, which OpenMP keeps per thread.
template <class F, class Start>
void parallel_for(int n, int threads, F f, Start on_thread_start) {
  threads = std::max(1, std::min(thread_count(threads), n));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mu;
  auto work = [&] {
    try {
      auto loop = [&] {
        for (int i; !failed && (i = next++) < n;) f(i);
      };
      if constexpr (std::is_void_v<decltype(on_thread_start())>) {
        on_thread_start();
        loop();
      } else {
        const auto guard = on_thread_start();
        loop();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  if (threads == 1) {  // on the caller's thread: nothing to hand off, and its settings hold
    work();
    if (error) std::rethrow_exception(error);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(size_t(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

template <class F>
void parallel_for(int n, int threads, F f) {
  parallel_for(n, threads, f, [] {});
}

}  // namespace maskctl
