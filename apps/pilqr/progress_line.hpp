#pragma once
// A one-line "still working" note on a terminal for a solve that takes long
// (a large horizon can pass the memory guard and still run for minutes):
// after a grace period, stderr shows the elapsed seconds, redrawn each
// second, and the line is cleared when the work ends. Nothing is shown when
// stderr is not a terminal, so logs and pipes stay clean. The grace period
// is 2 s; PILQR_PROGRESS_DELAY (seconds) changes it (the tests use 0).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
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
  static std::chrono::milliseconds grace() {
    const char* text = std::getenv("PILQR_PROGRESS_DELAY");
    const double seconds = text ? std::atof(text) : 2.0;
    return std::chrono::milliseconds(static_cast<long long>(1000.0 * std::max(0.0, seconds)));
  }

  void run() {
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    const auto delay = grace();
    if (delay.count() > 0 && wake_.wait_for(lock, delay, [this] { return done_; })) return;
    do {  // at least once: with no delay, even a quick solve shows the line
      const auto seconds =
          std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\r%s: %lld s (Ctrl-C stops)", what_.c_str(), static_cast<long long>(seconds));
      std::fflush(stderr);
      wake_.wait_for(lock, std::chrono::seconds(1), [this] { return done_; });
    } while (!done_);
    std::fprintf(stderr, "\r%*s\r", static_cast<int>(what_.size()) + 32, "");
  }

  std::string what_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace pilqr::cli
