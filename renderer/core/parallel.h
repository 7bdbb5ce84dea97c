// parallel.h — parallelFor: the renderer's one way to spread a loop over threads (after pbrt-v4's ParallelFor).
//
// The indices [begin, end) are handed out in chunks of consecutive indices from one atomic counter, so a
// fast worker takes more of them and the split never changes what an index computes. Every call starts
// its workers and joins them before it returns (no pool outlives a call: nothing to shut down, and the
// thread count is each caller's own). The first exception thrown by the body (or by stop or progress)
// stops the hand-out; the workers are joined and the exception is rethrown in the caller.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>

namespace diffenv {

// The hardware thread count the standard library reports, at least 1.
int hardwareThreads();

// `requested` if positive, else hardwareThreads().
int resolveThreads(int requested);

struct ParallelOptions {
  int threads = 0;    // workers (resolveThreads), never more than there are chunks
  int64_t chunk = 1;  // consecutive indices per hand-out
  // Asked before each chunk is handed out, by whichever worker asks for it (so it must be thread-safe):
  // true ends the loop early; the chunks already handed out still finish. A deadline or a cancellation.
  std::function<bool()> stop;
  // With a progress callback the calling thread runs no index: it starts `threads` workers and calls
  // progress(fraction of the indices done) from itself every progressSeconds, then 1 once all are done.
  std::function<void(double)> progress;
  double progressSeconds = 0.2;
};

// body(i, worker) for every i in [begin, end), each exactly once; `worker` in [0, threads) names the thread
// running it (an index into per-worker scratch; without progress the caller is worker 0). Returns the
// first index not run: `end`, or less when stop() ended the loop early, in which case exactly
// [begin, returned) ran.
int64_t parallelFor(int64_t begin, int64_t end, const ParallelOptions& options,
                    const std::function<void(int64_t i, int worker)>& body);

// The same with one call per chunk: body(chunkBegin, chunkEnd, worker).
int64_t parallelForChunks(int64_t begin, int64_t end, const ParallelOptions& options,
                          const std::function<void(int64_t chunkBegin, int64_t chunkEnd, int worker)>& body);

// The common case: body(i) on `threads` threads (<= 0: all), one index per hand-out.
void parallelFor(int64_t begin, int64_t end, int threads, const std::function<void(int64_t i)>& body);

// One long-lived thread of its own (the error view's reference job, the file watch's waker), for work that
// is not a loop over indices: started once, joined by join() or at destruction, so no owner writes the
// start/join pair by hand. The body must return by itself (the owner's stop flag or cancellation).
class BackgroundThread {
 public:
  BackgroundThread();
  ~BackgroundThread();  // joins
  BackgroundThread(const BackgroundThread&) = delete;
  BackgroundThread& operator=(const BackgroundThread&) = delete;
  void start(std::function<void()> body);  // throws std::logic_error if one was started and not joined
  bool started() const;
  void join();  // waits for the body; no-op if none is running

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace diffenv
