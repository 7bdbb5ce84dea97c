// parallel_test.cpp — parallelFor: every index once, chunks, workers, early stop, progress, exceptions reach the
// caller; BackgroundThread: runs its body off the caller, joins, refuses a second start.
#include "renderer/core/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace diffenv {
namespace {

// Runs parallelFor over [begin, end) and returns how often each index ran.
std::vector<int> counts(int64_t begin, int64_t end, ParallelOptions o) {
  std::vector<std::atomic<int>> n(size_t(std::max<int64_t>(end, 0)));
  const int64_t last = parallelFor(begin, end, o, [&](int64_t i, int) { n[size_t(i)].fetch_add(1); });
  EXPECT_EQ(last, std::max(begin, end));
  std::vector<int> out;
  for (auto& a : n) out.push_back(a.load());
  return out;
}

TEST(Parallel, EveryIndexExactlyOnce) {
  for (int threads : {1, 2, 3, 8})
    for (int64_t chunk : {1, 3, 64})
      for (int64_t end : {1, 2, 7, 1000}) {
        ParallelOptions o;
        o.threads = threads;
        o.chunk = chunk;
        const std::vector<int> n = counts(0, end, o);
        for (int64_t i = 0; i < end; ++i)
          ASSERT_EQ(n[size_t(i)], 1) << threads << " threads, chunk " << chunk << ", i " << i;
      }
}

TEST(Parallel, OffsetRangeAndEmptyRange) {
  ParallelOptions o;
  o.threads = 4;
  const std::vector<int> n = counts(5, 20, o);
  for (int64_t i = 0; i < 20; ++i) EXPECT_EQ(n[size_t(i)], i >= 5 ? 1 : 0);
  int calls = 0;
  EXPECT_EQ(parallelFor(7, 7, o, [&](int64_t, int) { ++calls; }), 7);
  EXPECT_EQ(parallelFor(9, 3, o, [&](int64_t, int) { ++calls; }), 9);
  EXPECT_EQ(calls, 0);
}

TEST(Parallel, OneThreadRunsInOrderOnTheCaller) {
  std::vector<int64_t> order;
  const std::thread::id caller = std::this_thread::get_id();
  bool elsewhere = false;
  ParallelOptions o;
  o.threads = 1;
  parallelFor(0, 50, o, [&](int64_t i, int worker) {
    order.push_back(i);  // no lock: a second thread here would be a race (the tsan stage would say so)
    elsewhere |= std::this_thread::get_id() != caller || worker != 0;
  });
  ASSERT_EQ(order.size(), 50u);
  for (int64_t i = 0; i < 50; ++i) EXPECT_EQ(order[size_t(i)], i);
  EXPECT_FALSE(elsewhere);
}

TEST(Parallel, MoreThreadsThanWork) {
  std::mutex m;
  std::set<std::thread::id> ids;
  std::set<int> workers;
  ParallelOptions o;
  o.threads = 16;
  const std::vector<int> n = counts(0, 3, o);
  for (int v : n) EXPECT_EQ(v, 1);
  parallelFor(0, 3, o, [&](int64_t, int worker) {
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
    workers.insert(worker);
  });
  EXPECT_LE(ids.size(), 3u);  // never more threads than chunks
  for (int w : workers) EXPECT_LT(w, 3);
}

TEST(Parallel, WorkerIndicesNameOneThreadEach) {
  // Per-worker scratch is safe: two indices with the same worker never run at once.
  std::vector<std::atomic<int>> busy(4);
  std::atomic<bool> overlap{false};
  ParallelOptions o;
  o.threads = 4;
  parallelFor(0, 400, o, [&](int64_t, int worker) {
    ASSERT_GE(worker, 0);
    ASSERT_LT(worker, 4);
    if (busy[size_t(worker)].fetch_add(1) != 0) overlap = true;
    std::this_thread::yield();
    busy[size_t(worker)].fetch_sub(1);
  });
  EXPECT_FALSE(overlap.load());
}

TEST(Parallel, ChunksAreConsecutiveAndCoverTheRange) {
  std::mutex m;
  std::vector<std::pair<int64_t, int64_t>> got;
  ParallelOptions o;
  o.threads = 3;
  o.chunk = 10;
  parallelForChunks(3, 58, o, [&](int64_t b, int64_t e, int) {
    std::lock_guard<std::mutex> lock(m);
    got.emplace_back(b, e);
  });
  std::sort(got.begin(), got.end());
  ASSERT_EQ(got.size(), 6u);
  int64_t at = 3;
  for (auto [b, e] : got) {
    EXPECT_EQ(b, at);
    EXPECT_EQ(e, std::min<int64_t>(58, b + 10));
    at = e;
  }
  EXPECT_EQ(at, 58);
}

TEST(Parallel, ExceptionsReachTheCallerAndStopTheRest) {
  for (int threads : {1, 2, 8}) {
    std::atomic<int> ran{0};
    ParallelOptions o;
    o.threads = threads;
    try {
      parallelFor(0, 100000, o, [&](int64_t i, int) {
        ran.fetch_add(1);
        if (i == 10) throw std::runtime_error("index 10");
      });
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) { EXPECT_STREQ(e.what(), "index 10"); }
    EXPECT_LT(ran.load(), 100000) << threads << " threads: the hand-out did not stop";
  }
}

TEST(Parallel, OneExceptionWhenEveryWorkerThrows) {
  ParallelOptions o;
  o.threads = 4;
  EXPECT_THROW(parallelFor(0, 64, o, [&](int64_t, int) { throw std::logic_error("every index"); }), std::logic_error);
}

TEST(Parallel, StopEndsEarlyAndLeavesAPrefix) {
  for (int threads : {1, 3}) {
    std::vector<std::atomic<int>> n(1000);
    std::atomic<int> ran{0};
    ParallelOptions o;
    o.threads = threads;
    o.chunk = 7;
    o.stop = [&] { return ran.load() >= 100; };
    const int64_t last = parallelFor(0, 1000, o, [&](int64_t i, int) {
      n[size_t(i)].fetch_add(1);
      ran.fetch_add(1);
    });
    EXPECT_GE(last, 100);
    EXPECT_LT(last, 1000);
    EXPECT_EQ(last % 7, 0);
    for (int64_t i = 0; i < 1000; ++i) ASSERT_EQ(n[size_t(i)], i < last ? 1 : 0) << "i " << i << ", last " << last;
    // Resuming from `last` runs the rest.
    o.stop = nullptr;
    EXPECT_EQ(parallelFor(last, 1000, o, [&](int64_t i, int) { n[size_t(i)].fetch_add(1); }), 1000);
    for (auto& v : n) ASSERT_EQ(v.load(), 1);
  }
  ParallelOptions never;
  never.stop = [] { return true; };
  EXPECT_EQ(parallelFor(4, 10, never, [](int64_t, int) { FAIL(); }), 4);
}

TEST(Parallel, ProgressFromTheCallerWhileWorkersRun) {
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<double> seen;
  std::atomic<bool> bodyOnCaller{false};
  ParallelOptions o;
  o.threads = 2;
  o.progressSeconds = 0.001;
  o.progress = [&](double f) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    seen.push_back(f);
  };
  parallelFor(0, 40, o, [&](int64_t, int worker) {
    if (std::this_thread::get_id() == caller) bodyOnCaller = true;
    EXPECT_LT(worker, 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  EXPECT_FALSE(bodyOnCaller.load());
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i - 1], seen[i]);
}

TEST(Parallel, AThrowingProgressCallbackStopsTheLoop) {
  std::atomic<int> ran{0};
  ParallelOptions o;
  o.threads = 2;
  o.progressSeconds = 0.001;
  o.progress = [&](double f) {
    if (f > 0.0 || ran.load() > 0) throw std::runtime_error("cancelled");
  };
  EXPECT_THROW(parallelFor(0, 1000000, o,
                           [&](int64_t, int) {
                             ran.fetch_add(1);
                             std::this_thread::sleep_for(std::chrono::microseconds(50));
                           }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 1000000);
}

TEST(Parallel, SimpleForm) {
  std::vector<std::atomic<int>> n(257);
  parallelFor(0, 257, 0, [&](int64_t i) { n[size_t(i)].fetch_add(1); });
  for (auto& v : n) EXPECT_EQ(v.load(), 1);
  EXPECT_GE(hardwareThreads(), 1);
  EXPECT_EQ(resolveThreads(3), 3);
  EXPECT_EQ(resolveThreads(0), hardwareThreads());
}

TEST(BackgroundThread, RunsOffTheCallerAndJoins) {
  std::atomic<bool> ran{false};
  std::thread::id id;
  BackgroundThread t;
  EXPECT_FALSE(t.started());
  t.start([&] {
    id = std::this_thread::get_id();
    ran = true;
  });
  EXPECT_TRUE(t.started());
  EXPECT_THROW(t.start([] {}), std::logic_error);  // one at a time
  t.join();
  EXPECT_TRUE(ran);
  EXPECT_NE(id, std::this_thread::get_id());
  EXPECT_FALSE(t.started());
  t.start([&] { ran = false; });  // joined: may start again
  t.join();
  EXPECT_FALSE(ran);
}

TEST(BackgroundThread, DestructionWaitsForTheBody) {
  std::atomic<int> stage{0};
  {
    BackgroundThread t;
    t.start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      stage = 1;
    });
  }
  EXPECT_EQ(stage, 1);
}

}  // namespace
}  // namespace diffenv
