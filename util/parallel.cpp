#include "util/parallel.h"

#include <algorithm>

#include <unistd.h>

namespace skelgi {

int resolve_thread_count(int requested) {
    if (requested > 0) return requested;
    return std::max(1, int(std::thread::hardware_concurrency()));
}

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void ProgressBar::update(std::size_t done) {
    if (!enabled_ || total_ == 0) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 1.0 || now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const double frac = double(std::min(done, total_)) / double(total_);
    const int filled = int(frac * kWidth);
    std::string bar(std::size_t(filled), '#');
    bar.append(std::size_t(kWidth - filled), ' ');
    std::fprintf(stderr, "\r%s [%s] %3d%% %zu/%zu %.1f s", label_.c_str(), bar.c_str(), int(frac * 100.0), done,
                 total_, elapsed);
    std::fflush(stderr);
    drawn_ = true;
}

void ProgressBar::finish() {
    if (!drawn_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "\r%s done: %zu in %.1f s%*s\n", label_.c_str(), total_, elapsed, 30, "");
    drawn_ = false;
}

}  // namespace skelgi
