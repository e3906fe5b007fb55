#pragma once
// A one-line "still working" note on a terminal for a solve that takes long
// (a large horizon can pass the memory guard and still run for minutes):
// after a grace period, stderr shows the elapsed seconds, redrawn each
// second, and the line is cleared when the work ends. Nothing is shown when
// stderr is not a terminal, so logs and pipes stay clean.
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

namespace pilqr::cli {

class ProgressLine {
 public:
  ProgressLine(std::string what, bool enabled) : what_(std::move(what)) {
    if (enabled && isatty(STDERR_FILENO)) thread_ = std::thread([this] { run(); });
  }
  ~ProgressLine() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

 private:
  static constexpr auto kGrace = std::chrono::seconds(2);

  void run() {
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    if (wake_.wait_for(lock, kGrace, [this] { return done_; })) return;
    bool shown = false;
    while (!done_) {
      const auto seconds =
          std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\r%s: %lld s (Ctrl-C stops)", what_.c_str(), static_cast<long long>(seconds));
      std::fflush(stderr);
      shown = true;
      wake_.wait_for(lock, std::chrono::seconds(1), [this] { return done_; });
    }
    if (shown) std::fprintf(stderr, "\r%*s\r", static_cast<int>(what_.size()) + 32, "");
  }

  std::string what_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace pilqr::cli
