#pragma once
// A progress line for long runs on a terminal: the phase, how far it has got, the rate and the
// time left, rewritten in place at most twice a second. Quiet when stderr is not a terminal
// (logs and pipes get no carriage returns) or with --quiet. The run loop calls update() between
// samples or pieces of events only, so the hot loop never sees it; benchmarks/runner_progress.cpp
// measures the cost.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <unistd.h>

namespace granlayer::programs {

class ProgressMeter {
 public:
  enum class Mode { automatic, always, never };

  /// `unit`: what is counted ("collisions", "steps"). automatic: shown when `out` is a terminal.
  ProgressMeter(std::FILE* out, Mode mode, std::string unit)
      : out_(out), unit_(std::move(unit)),
        enabled_(mode == Mode::always || (mode == Mode::automatic && ::isatty(::fileno(out)) == 1)) {}

  [[nodiscard]] bool enabled() const { return enabled_; }

  /// `done` of `total` in `phase`, counted in the meter's unit or in `unit` (a phase set in
  /// simulated seconds); rates and the time left are measured from the phase's first update, so
  /// a resumed run estimates from its own pace.
  void update(const char* phase, double done, double total, const char* unit = nullptr) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (phase != phase_) {
      phase_ = phase;
      phase_start_ = now;
      done_at_start_ = done;
      last_ = now - interval;  // a new phase shows at once
    }
    if (now - last_ < interval) return;
    last_ = now;
    const double seconds = std::chrono::duration<double>(now - phase_start_).count();
    const double rate = seconds > 0 ? (done - done_at_start_) / seconds : 0;
    const double fraction = total > 0 ? std::min(1.0, done / total) : 1.0;
    std::string eta = "--:--";
    if (rate > 0) eta = clock_text((total - done) / rate);
    std::fprintf(out_, "\r%s %5.1f%%  %.4g / %.4g %s  %.3g /s  left %s   ", phase, 100 * fraction,
                 done, total, unit != nullptr ? unit : unit_.c_str(), rate, eta.c_str());
    std::fflush(out_);
    shown_ = true;
  }

  /// Ends the line, if one was shown, so that what follows starts on a fresh one.
  void finish() {
    if (shown_) std::fputc('\n', out_);
    shown_ = false;
  }

 private:
  static constexpr std::chrono::milliseconds interval{500};

  static std::string clock_text(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0) return "--:--";
    const long s = std::lround(seconds);
    char text[32];
    if (s >= 3600) {
      std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
    } else {
      std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
    }
    return text;
  }

  std::FILE* out_;
  std::string unit_;
  bool enabled_;
  bool shown_ = false;
  const char* phase_ = nullptr;
  std::chrono::steady_clock::time_point phase_start_{}, last_{};
  double done_at_start_ = 0;
};

}  // namespace granlayer::programs
