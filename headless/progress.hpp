// A one-line progress display on stderr, redrawn in place ("\r"), as `autorvo run` draws its
// steps: only when stderr is a terminal and the command is not --quiet, so logs and pipes get
// nothing from it.
#pragma once
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace arvo::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : on_(!quiet && ::isatty(STDERR_FILENO)) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  bool on() const { return on_; }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  /// "<what> done/total  wall W s  ETA E s" (no ETA before the first item is done).
  void draw(const std::string& what, long done, long total) {
    if (!on_) return;
    const double el = elapsed();
    std::string eta;
    if (done > 0 && total > done) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "  ETA %.0f s", el / static_cast<double>(done) *
                                                         static_cast<double>(total - done));
      eta = buf;
    }
    std::fprintf(stderr, "\r\033[K%s %ld/%ld  wall %.0f s%s", what.c_str(), done, total, el,
                 eta.c_str());
    std::fflush(stderr);
    drawn_ = true;
  }
  /// Erases the line, so a message printed next starts at column 0 (draw() again after it).
  void clear() {
    if (on_ && drawn_) std::fprintf(stderr, "\r\033[K");
    drawn_ = false;
  }
  /// Ends the line where it is (the last state stays visible).
  void finish() {
    if (on_ && drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  bool on_ = false;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace arvo::cli
