// A fixed pool of std::threads over numbered work items, with an optional progress bar on stderr.
// Items are claimed through an atomic counter; each item's result must depend only on its index (its own
// RNG stream), which makes every run deterministic whatever the thread count or scheduling.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace skelgi {

int resolve_thread_count(int requested);  // 0 = all hardware threads

// Draws "label [#####     ] 42% 84/200 12.3 s" on stderr, only when stderr is a terminal and the run has
// lasted over a second (short runs and logs stay clean).
class ProgressBar {
public:
    ProgressBar(std::string label, std::size_t total, bool enabled);
    void update(std::size_t done);
    void finish();

private:
    std::string label_;
    std::size_t total_;
    bool enabled_;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_;
};

// Calls body(item) for every item in [0, count) on `threads` workers (0: all hardware threads). The calling
// thread draws progress; with one worker and no progress bar the calling thread runs the items itself.
template <class Body>
void parallel_for(std::size_t count, int threads, ProgressBar* progress, const Body& body) {
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::mutex mutex;
    std::condition_variable finished;
    auto worker = [&] {
        for (;;) {
            const std::size_t item = next.fetch_add(1, std::memory_order_relaxed);
            if (item >= count) return;
            body(item);
            if (done.fetch_add(1, std::memory_order_acq_rel) + 1 == count) {
                const std::lock_guard lock(mutex);
                finished.notify_all();
            }
        }
    };
    const int n = resolve_thread_count(threads);
    if (n == 1 && progress == nullptr) {  // no thread to start: the items run here, in order
        for (std::size_t item = 0; item < count; ++item) body(item);
        return;
    }
    std::vector<std::thread> pool;
    pool.reserve(std::size_t(n));
    for (int i = 0; i < n; ++i) pool.emplace_back(worker);
    if (progress) {
        std::unique_lock lock(mutex);
        while (!finished.wait_for(lock, std::chrono::milliseconds(100),
                                  [&] { return done.load(std::memory_order_acquire) >= count; }))
            progress->update(done.load(std::memory_order_relaxed));
    }
    for (std::thread& t : pool) t.join();
    if (progress) progress->finish();
}

}  // namespace skelgi
