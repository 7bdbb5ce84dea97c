// parallel.cpp — parallelFor: chunks from an atomic counter, workers started and joined per call, errors rethrown.
#include "renderer/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace diffenv {

int hardwareThreads() { return int(std::max(1u, std::thread::hardware_concurrency())); }

int resolveThreads(int requested) { return requested > 0 ? requested : hardwareThreads(); }

namespace {

// One call's shared state: the hand-out, the count done, the first error, the workers still in their loop.
struct Loop {
  int64_t begin, end, chunk, chunks;
  const ParallelOptions& options;
  const std::function<void(int64_t, int64_t, int)>& body;
  std::atomic<int64_t> next{0};       // the next chunk to hand out
  std::atomic<int64_t> done{0};       // indices finished
  std::atomic<bool> finished{false};  // no chunk will be handed out any more
  std::atomic<int> running{0};        // workers in their loop
  std::mutex mutex;
  std::condition_variable cv;  // a worker left its loop (the watching caller waits for all of them)
  std::exception_ptr error;

  void fail(std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::move(e);
    }
    finished = true;
  }
  void work(int worker) {
    try {
      while (!finished.load()) {
        if (options.stop && options.stop()) break;
        const int64_t c = next.fetch_add(1);
        if (c >= chunks) break;
        const int64_t b = begin + c * chunk, e = std::min(end, b + chunk);
        body(b, e, worker);
        done.fetch_add(e - b);
      }
    } catch (...) { fail(std::current_exception()); }
    finished = true;  // whatever ended this loop ends the others' at their next chunk
    std::lock_guard<std::mutex> lock(mutex);
    running.fetch_sub(1);
    cv.notify_all();
  }
  // The calling thread with a progress callback: reports until every worker has left its loop.
  void watch() {
    try {
      options.progress(0.0);
      std::unique_lock<std::mutex> lock(mutex);
      const auto interval = std::chrono::duration<double>(std::max(1e-3, options.progressSeconds));
      while (!cv.wait_for(lock, interval, [&] { return running.load() == 0; })) {
        lock.unlock();
        options.progress(double(done.load()) / double(end - begin));
        lock.lock();
      }
    } catch (...) { fail(std::current_exception()); }
  }
};

// The started threads, joined on every way out (also when starting one or the progress callback throws).
struct Workers {
  std::vector<std::thread> pool;
  Loop& loop;
  ~Workers() {
    loop.finished = true;
    for (std::thread& t : pool) t.join();
  }
  void start(int first, int threads) {
    try {
      for (int w = first; w < threads; ++w) {
        loop.running.fetch_add(1);
        try {
          pool.emplace_back([this, w] { loop.work(w); });
        } catch (...) {
          loop.running.fetch_sub(1);
          throw;
        }
      }
    } catch (...) { loop.fail(std::current_exception()); }
  }
};

}  // namespace

int64_t parallelForChunks(int64_t begin, int64_t end, const ParallelOptions& options,
                          const std::function<void(int64_t, int64_t, int)>& body) {
  const bool watch = bool(options.progress);
  if (end <= begin) {
    if (watch) options.progress(1.0);
    return begin;
  }
  const int64_t chunk = std::max<int64_t>(1, options.chunk);
  const int64_t chunks = (end - begin - 1) / chunk + 1;
  const int threads = int(std::min<int64_t>(resolveThreads(options.threads), chunks));
  Loop loop{begin, end, chunk, chunks, options, body};
  {
    Workers workers{{}, loop};
    if (watch) {
      workers.start(0, threads);
      loop.watch();
    } else {  // the caller is worker 0
      loop.running = 1;
      workers.start(1, threads);
      loop.work(0);
    }
  }
  if (loop.error) std::rethrow_exception(loop.error);
  const int64_t ran = std::min(loop.next.load(), chunks);  // every chunk handed out ran to its end
  const int64_t last = std::min(end, begin + ran * chunk);
  if (watch && last == end) options.progress(1.0);
  return last;
}

int64_t parallelFor(int64_t begin, int64_t end, const ParallelOptions& options,
                    const std::function<void(int64_t, int)>& body) {
  return parallelForChunks(begin, end, options, [&](int64_t b, int64_t e, int worker) {
    for (int64_t i = b; i < e; ++i) body(i, worker);
  });
}

void parallelFor(int64_t begin, int64_t end, int threads, const std::function<void(int64_t)>& body) {
  ParallelOptions o;
  o.threads = threads;
  parallelForChunks(begin, end, o, [&](int64_t b, int64_t e, int) {
    for (int64_t i = b; i < e; ++i) body(i);
  });
}

struct BackgroundThread::Impl {
  std::thread thread;
};

BackgroundThread::BackgroundThread() : impl_(std::make_unique<Impl>()) {}

BackgroundThread::~BackgroundThread() { join(); }

void BackgroundThread::start(std::function<void()> body) {
  if (impl_->thread.joinable()) throw std::logic_error("BackgroundThread::start: a thread is still running");
  impl_->thread = std::thread(std::move(body));
}

bool BackgroundThread::started() const { return impl_->thread.joinable(); }

void BackgroundThread::join() {
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace diffenv
