#pragma once
// f(i) for i in [0, n) on `threads` threads (0: all cores), each index once. Callers whose
// results must not depend on the thread count write each i's result to its own slot.
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace maskctl {

inline int thread_count(int threads) { return threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency())); }

template <class F>
void parallel_for(int n, int threads, F f) {
  threads = std::max(1, std::min(thread_count(threads), n));
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  pool.reserve(size_t(threads));
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (int i; (i = next++) < n;) f(i);
    });
  for (auto& th : pool) th.join();
}

}  // namespace maskctl
