#pragma once
// Wall-clock time of a stage, on the monotonic clock (never set back, unlike the system clock).

#include <chrono>

namespace frustum3d {

/// Starts on construction (and on Restart); Seconds() and Milliseconds() give the time elapsed
/// since then.
class Stopwatch {
  public:
    Stopwatch() : start_(Clock::now()) {}
    void Restart() { start_ = Clock::now(); }
    double Seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
    double Milliseconds() const { return 1000.0 * Seconds(); }

  private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point start_;
};

}  // namespace frustum3d
