#pragma once
/// \file
/// The library's one random-number generator.
///
/// Why `std::mt19937_64`: the C++ standard fixes its output sequence bit for bit, so a seed gives
/// the same run with any compiler and standard library; its state can be written and read back
/// with the standard stream operators (checkpoints need this); and it adds no dependency beyond
/// Eigen. The distributions (`std::normal_distribution`, ...) are *not* fixed by the standard,
/// so the conversions to uniform, bounded-integer and normal variates are written here.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <random>
#include <sstream>
#include <string>

#include "granlayer/core/error.hpp"

namespace granlayer {

/// Seeded random-number generator. Same seed and stream, same sequence, on every platform.
///
/// Models the standard UniformRandomBitGenerator requirements, so it can also drive standard
/// algorithms such as `std::shuffle` (whose results, unlike ours, are implementation-defined).
class Random {
 public:
  using result_type = std::uint64_t;

  /// Generator for `seed`; `stream` selects an independent sequence for the same seed (one per
  /// sweep point or per thread). Both go through `std::seed_seq`, so nearby seeds do not give
  /// correlated sequences.
  explicit Random(std::uint64_t seed = 1, std::uint64_t stream = 0) { reseed(seed, stream); }

  /// Restarts the sequence as if freshly constructed with (`seed`, `stream`).
  void reseed(std::uint64_t seed, std::uint64_t stream = 0) {
    std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                           static_cast<std::uint32_t>(stream),
                           static_cast<std::uint32_t>(stream >> 32)};
    engine_.seed(sequence);
    has_spare_normal_ = false;
    spare_normal_ = 0.0;
  }

  static constexpr result_type min() { return std::mt19937_64::min(); }
  static constexpr result_type max() { return std::mt19937_64::max(); }

  /// 64 uniformly distributed random bits.
  result_type operator()() { return engine_(); }

  /// Uniform double in [0, 1), with 53 random bits (every representable multiple of 2⁻⁵³).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform double in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Uniform integer in [0, n), without modulo bias (Lemire's multiply-and-reject method).
  /// `n` must be positive.
  std::uint64_t below(std::uint64_t n) {
    if (n == 0) throw ParameterError("n", "granlayer: Random::below(n) needs n >= 1");
#if defined(__SIZEOF_INT128__)
    // __extension__ keeps -Wpedantic quiet about the compiler's 128-bit integer.
    __extension__ using u128 = unsigned __int128;
    u128 product = static_cast<u128>(engine_()) * n;
    auto low = static_cast<std::uint64_t>(product);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        product = static_cast<u128>(engine_()) * n;
        low = static_cast<std::uint64_t>(product);
      }
    }
    return static_cast<std::uint64_t>(product >> 64);
#else
    const std::uint64_t limit = max() - (max() % n + 1) % n;
    std::uint64_t x = engine_();
    while (x > limit) x = engine_();
    return x % n;
#endif
  }

  /// Standard normal variate (Marsaglia's polar method; the second variate of each pair is kept
  /// for the next call and is part of the saved state).
  double normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_normal_ = v * factor;
    has_spare_normal_ = true;
    return u * factor;
  }

  /// Normal variate with mean `mean` and standard deviation `sd`.
  double normal(double mean, double sd) { return mean + sd * normal(); }

  /// Writes the complete state as text; `restore` of that text continues the same sequence.
  void save(std::ostream& out) const {
    out << engine_ << ' ' << has_spare_normal_ << ' ';
    // The spare normal is written as its bit pattern so it round-trips exactly.
    std::uint64_t bits = 0;
    static_assert(sizeof bits == sizeof spare_normal_);
    std::memcpy(&bits, &spare_normal_, sizeof bits);
    out << bits;
  }

  /// Reads a state written by `save`. Throws RuntimeError, leaving this generator unchanged, if
  /// the text is not a valid state.
  void restore(std::istream& in) {
    std::mt19937_64 engine;
    bool has_spare = false;
    std::uint64_t bits = 0;
    in >> engine >> has_spare >> bits;
    if (!in) throw RuntimeError("granlayer: Random::restore: the text is not a saved generator state");
    engine_ = engine;
    has_spare_normal_ = has_spare;
    std::memcpy(&spare_normal_, &bits, sizeof bits);
  }

  /// The state as a string (see `save`).
  [[nodiscard]] std::string state() const {
    std::ostringstream out;
    save(out);
    return out.str();
  }

  /// Restores a state produced by `state()` (see `restore`).
  void set_state(const std::string& text) {
    std::istringstream in(text);
    restore(in);
  }

  friend bool operator==(const Random& a, const Random& b) {
    return a.engine_ == b.engine_ && a.has_spare_normal_ == b.has_spare_normal_ &&
           (!a.has_spare_normal_ || a.spare_normal_ == b.spare_normal_);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace granlayer
