#pragma once
// SIGINT and SIGTERM during a run: the handler only records the signal; the run loop looks at
// it between pieces of its run (a fraction of a second apart), writes a checkpoint and the
// results so far, and exits with 128 + the signal's number, as a shell reports a process killed
// by it.
#include <csignal>

namespace granlayer::programs {

namespace interrupt_detail {
inline volatile std::sig_atomic_t received = 0;
extern "C" inline void record_signal(int signal_number) { received = signal_number; }
}  // namespace interrupt_detail

/// Catches SIGINT and SIGTERM while it lives; the previous handlers come back after.
class InterruptCatcher {
 public:
  InterruptCatcher() {
    interrupt_detail::received = 0;
    previous_int_ = std::signal(SIGINT, interrupt_detail::record_signal);
    previous_term_ = std::signal(SIGTERM, interrupt_detail::record_signal);
  }
  ~InterruptCatcher() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  InterruptCatcher(const InterruptCatcher&) = delete;
  InterruptCatcher& operator=(const InterruptCatcher&) = delete;

 private:
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

/// The signal received since the catcher was set up, 0 if none.
inline int interrupt_signal() { return interrupt_detail::received; }

/// "SIGINT", "SIGTERM" or the number.
inline const char* signal_name(int signal_number) {
  if (signal_number == SIGINT) return "SIGINT";
  if (signal_number == SIGTERM) return "SIGTERM";
  return "a signal";
}

}  // namespace granlayer::programs
