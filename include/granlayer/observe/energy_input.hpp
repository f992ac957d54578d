#pragma once
/// \file
/// Energy-input probes for the time-stepped engine: what the plates put into the layer.
///
/// Each step, for every sphere touching plate p, the engine hands the probe the work that
/// plate's contact force did on the sphere in the step, (F·v + τ·ω) dt, per unit sphere mass
/// (length²/time²). With velocity Verlet this is exactly the kinetic energy the force adds
/// (the two half kicks around a force evaluation sum to F·v(t) dt), so the maps add up to the
/// engine's global budget. A probe that is not `active` makes the engine compute none of it.
///
/// | expression                       | meaning                                            |
/// |----------------------------------|----------------------------------------------------|
/// | `P::active`                      | false: no plate work is computed at all            |
/// | `p.add_plate_work(r, plate, w)`  | sphere at `r` received work `w` from plate 0 or 1   |
/// | `p.end_step(dt)`                 | one step of length `dt` is over                    |
/// | `p.add_work_from(q)` (optional)  | adds the work probe `q` took (not its time)        |
///
/// With `add_work_from` (and `reset`), an engine on several threads feeds a copy of the probe
/// per thread and adds the copies in after each run, in thread order; without, the other
/// threads' records wait for thread 0 after every step.

#include <array>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/observe/xy_bins.hpp"

namespace granlayer {

/// No probe: the plates' work is neither computed nor stored.
struct NoEnergyProbe {
  static constexpr bool active = false;
};

/// The work of each plate summed over the whole layer.
template <class S = double>
class PlateWorkTotals {
 public:
  using scalar_type = S;
  static constexpr bool active = true;

  void add_plate_work(const Vec3<S>&, int plate, S work) { work_[plate] += work; }
  void end_step(S dt) { elapsed_ += dt; }
  /// Adds the work `other` took; the time covered stays this probe's own.
  void add_work_from(const PlateWorkTotals& other) {
    work_[0] += other.work_[0];
    work_[1] += other.work_[1];
  }

  /// Starts a new averaging window.
  void reset() { *this = PlateWorkTotals{}; }

  /// Work per unit sphere mass done by plate 0 (bottom) or 1 (lid) since the last reset.
  [[nodiscard]] S work(int plate) const { return work_[plate]; }
  /// Time covered since the last reset.
  [[nodiscard]] S elapsed() const { return elapsed_; }
  /// Mean power per unit sphere mass of both plates together (0 before any step).
  [[nodiscard]] S power() const { return elapsed_ > 0 ? (work_[0] + work_[1]) / elapsed_ : S(0); }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(work_, elapsed_);
  }

 private:
  std::array<S, 2> work_{};
  S elapsed_ = 0;
};

/// The plates' work binned in x–y (bins smaller than σ/2 resolve the paper's maps), with the
/// totals alongside.
template <class S = double>
class PlateWorkMap {
 public:
  using scalar_type = S;
  static constexpr bool active = true;

  /// One bin over a unit square: a map a checkpoint is read into.
  PlateWorkMap() : PlateWorkMap(XYBins<S>(1, 1, 1)) {}
  explicit PlateWorkMap(const XYBins<S>& bins)
      : bins_(bins), work_{std::vector<S>(std::size_t(bins.count())),
                           std::vector<S>(std::size_t(bins.count()))} {}

  void add_plate_work(const Vec3<S>& r, int plate, S work) {
    work_[plate][std::size_t(bins_.bin_of(r.x(), r.y()))] += work;
    totals_.add_plate_work(r, plate, work);
  }
  void end_step(S dt) { totals_.end_step(dt); }
  /// Adds the work `other` took, bin by bin (the same bins); the time covered stays this
  /// probe's own.
  void add_work_from(const PlateWorkMap& other) {
    for (int plate = 0; plate < 2; ++plate) {
      std::vector<S>& mine = work_[std::size_t(plate)];
      const std::vector<S>& theirs = other.work_[std::size_t(plate)];
      for (std::size_t bin = 0; bin < mine.size(); ++bin) mine[bin] += theirs[bin];
    }
    totals_.add_work_from(other.totals_);
  }

  /// Starts a new averaging window (bins and totals).
  void reset() {
    for (auto& plate : work_) std::fill(plate.begin(), plate.end(), S(0));
    totals_.reset();
  }

  [[nodiscard]] const XYBins<S>& bins() const { return bins_; }
  [[nodiscard]] const PlateWorkTotals<S>& totals() const { return totals_; }

  /// Mean power per unit area and unit sphere mass put in by plate `plate` through bin `bin`
  /// since the last reset.
  [[nodiscard]] S power_per_area(int plate, Index bin) const {
    const S elapsed = totals_.elapsed();
    return elapsed > 0 ? work_[plate][std::size_t(bin)] / (elapsed * bins_.bin_area()) : S(0);
  }
  /// Both plates together.
  [[nodiscard]] S power_per_area(Index bin) const {
    return power_per_area(0, bin) + power_per_area(1, bin);
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(bins_, work_, totals_);
  }

 private:
  XYBins<S> bins_;
  std::array<std::vector<S>, 2> work_;
  PlateWorkTotals<S> totals_;
};

}  // namespace granlayer
