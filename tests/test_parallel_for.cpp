#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "maskctl/core/parallel_for.hpp"

using namespace maskctl;

// Every index once, whatever the thread count; the start hook once per worker and its guard
// alive until that worker's last index.
TEST(ParallelFor, EachIndexOnceAndTheStartHookOncePerWorker) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> hits(100);
    std::atomic<int> starts{0}, alive{0}, seen_dead{0};
    struct Guard {
      std::atomic<int>* alive;
      explicit Guard(std::atomic<int>* a) : alive(a) { ++*alive; }
      ~Guard() { --*alive; }
      Guard(const Guard&) = delete;
    };
    parallel_for(100, threads, [&](int i) {
      ++hits[size_t(i)];
      if (alive.load() < 1) ++seen_dead;
    }, [&] { ++starts; return Guard(&alive); });
    for (const auto& h : hits) EXPECT_EQ(h.load(), 1) << threads << " threads";
    EXPECT_EQ(starts.load(), std::min(threads, 100)) << threads << " threads";
    EXPECT_EQ(seen_dead.load(), 0);
    EXPECT_EQ(alive.load(), 0);
  }
}

// One thread runs on the caller's thread, so its thread-local settings hold.
TEST(ParallelFor, OneThreadRunsOnTheCaller) {
  const auto caller = std::this_thread::get_id();
  std::set<std::thread::id> ids;
  parallel_for(5, 1, [&](int) { ids.insert(std::this_thread::get_id()); });
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(*ids.begin(), caller);
}

// A throwing index is an error for the caller, not std::terminate on a worker, and the workers
// stop taking new indices.
TEST(ParallelFor, AnExceptionReachesTheCallerAndStopsTheRest) {
  for (int threads : {1, 2}) {
    std::atomic<int> done{0};
    EXPECT_THROW(parallel_for(1000, threads, [&](int i) {
                   if (i == 3) throw std::runtime_error("bad sample");
                   ++done;
                 }),
                 std::runtime_error);
    EXPECT_LT(done.load(), 1000) << threads << " threads";
  }
  EXPECT_THROW(parallel_for(4, 2, [](int) {}, []() -> int { throw std::runtime_error("no start"); }), std::runtime_error);
}
