#pragma once
/// \file
/// Mean and error bar of a correlated time series, by block averaging (Flyvbjerg & Petersen,
/// J. Chem. Phys. 91, 461 (1989)).
///
/// Consecutive samples of a simulation are correlated, so the naive standard error
/// sd/√n is too small. Averaging pairs of neighbours over and over makes blocks that are
/// longer than the correlation time; the standard error estimated from the block means then
/// stops growing. The reported error is the largest estimate over the blocking levels that still
/// have at least `min_blocks` blocks: conservative, and it reduces to sd/√n for independent
/// samples.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace granlayer {

/// A series of samples and its block-averaged mean and standard error.
class BlockAverage {
 public:
  /// `min_blocks`: the fewest blocks a level may have to count (>= 2; 8 by default, so that
  /// each error estimate has some precision of its own).
  explicit BlockAverage(std::size_t min_blocks = 8) : min_blocks_(std::max<std::size_t>(2, min_blocks)) {}

  void add(double sample) { samples_.push_back(sample); }
  [[nodiscard]] std::size_t count() const { return samples_.size(); }
  [[nodiscard]] const std::vector<double>& samples() const { return samples_; }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(min_blocks_, samples_);
  }

  /// Mean of all samples (0 when empty).
  [[nodiscard]] double mean() const {
    if (samples_.empty()) return 0;
    double sum = 0;
    for (const double x : samples_) sum += x;
    return sum / double(samples_.size());
  }

  /// Standard error of the mean from block averaging; 0 with fewer than two samples.
  [[nodiscard]] double standard_error() const {
    std::vector<double> level = samples_;
    double worst = 0;
    while (level.size() >= min_blocks_ || (worst == 0 && level.size() >= 2)) {
      worst = std::max(worst, naive_error(level));
      if (level.size() < 2 * min_blocks_) break;
      std::vector<double> next(level.size() / 2);
      for (std::size_t k = 0; k < next.size(); ++k) next[k] = 0.5 * (level[2 * k] + level[2 * k + 1]);
      level = std::move(next);
    }
    return worst;
  }

 private:
  static double naive_error(const std::vector<double>& x) {
    const auto n = double(x.size());
    double mean = 0;
    for (const double v : x) mean += v;
    mean /= n;
    double squares = 0;
    for (const double v : x) squares += (v - mean) * (v - mean);
    return std::sqrt(squares / (n - 1) / n);
  }

  std::size_t min_blocks_;
  std::vector<double> samples_;
};

}  // namespace granlayer
