#pragma once
/// \file
/// The pressure tensor of hard spheres from the collisional virial, accumulated by the
/// event-driven engine's observer hooks, and the plates' pressure from their impulse.
///
/// For hard spheres of mass m in volume V over a time span τ (exact: the virial theorem with
/// impulsive forces),
///     P_ab = (1/(V τ)) [ ∫ Σ_i m v_ia v_ib dt + Σ_collisions r_ij,a Δp_i,b ],
/// with Δp_i the impulse on sphere i and r_ij = r_i − r_j at contact. Only the diagonal is kept.
/// In the slab V = L_x L_y H (the volume of the paper's density); the lateral pressure is
/// P_xy = (P_xx + P_yy)/2. The plates measure the normal pressure independently: their impulse
/// per unit area and time, averaged over the two plates. The virial gives the same normal
/// pressure only with the width the centres can use, H − σ (the plates' forces act at σ/2 and
/// H − σ/2): P_N = [∫ Σ m v_z² dt + Σ z_ij Δp_z] / (L_x L_y (H − σ) τ).

#include <cmath>

#include "granlayer/core/types.hpp"

namespace granlayer {

/// What an event-driven observer is told. Every hook has an empty default in NoObserver, whose
/// calls compile away.
struct NoObserver {
  static constexpr bool active = false;
  void start(double, const Vec3<double>&) {}
  void velocity_changed(double, double, const Vec3<double>&, const Vec3<double>&) {}
  void pair_collided(const Vec3<double>&, const Vec3<double>&) {}
  void plate_collided(int, double) {}
  void velocities_scaled(double, double) {}
};

/// Time-averaged pressure tensor (diagonal) and plate pressure, in units of mass (velocity)² /
/// length³, with the scene's mass unit (unit mass for spheres all alike).
struct PressureReading {
  Vec3<double> tensor = Vec3<double>::Zero();  ///< (P_xx, P_yy, P_zz), volume L_x L_y H
  double lateral = 0;                          ///< (P_xx + P_yy) / 2
  double normal_from_plates = 0;               ///< plates' impulse / (area · time), per plate
  double normal_from_virial = 0;               ///< z virial over the width H − σ (slab only)
  Vec3<double> kinetic_mean = Vec3<double>::Zero();  ///< ⟨Σ m v_a²⟩ over the span
  double span = 0;                             ///< time averaged over
};

/// Accumulates the collisional virial, the kinetic integral and the plate impulses of an
/// event-driven run. Read with `reading(...)`; `start` restarts.
class CollisionalPressure {
 public:
  static constexpr bool active = true;

  /// Begins a span at `time` with Σ m v_a² = `squared_speeds` (per axis).
  void start(double time, const Vec3<double>& squared_speeds) {
    start_time_ = last_time_ = time;
    squared_speeds_ = squared_speeds;
    kinetic_integral_.setZero();
    virial_.setZero();
    plate_impulse_ = 0;
  }

  /// The velocity of a sphere of mass `mass` changed from `before` to `after` at `time`.
  void velocity_changed(double time, double mass, const Vec3<double>& before,
                        const Vec3<double>& after) {
    advance_to(time);
    squared_speeds_ += mass * (after.cwiseProduct(after) - before.cwiseProduct(before));
  }

  /// Every velocity was multiplied by `factor` at `time` (a global energy sink).
  void velocities_scaled(double time, double factor) {
    advance_to(time);
    squared_speeds_ *= factor * factor;
  }

  /// Two spheres at contact separation `r_ij` = r_i − r_j (in a mixture |r_ij| = σ_ij, the
  /// pair's own contact distance); sphere i got the impulse `dp_i` = m_i Δv_i.
  void pair_collided(const Vec3<double>& r_ij, const Vec3<double>& dp_i) {
    virial_ += r_ij.cwiseProduct(dp_i);
  }

  /// A plate received the normal impulse |Δp_z| = `impulse` (m Δv_z of the sphere).
  void plate_collided(int, double impulse) { plate_impulse_ += std::abs(impulse); }

  /// The averages from the span's start to `time`, for a box of sides `lengths` (the last being
  /// the gap H in a slab), spheres of `diameter`; `slab` says whether plates are present.
  [[nodiscard]] PressureReading reading(double time, const Vec3<double>& lengths, double diameter,
                                        bool slab) {
    advance_to(time);
    PressureReading out;
    out.span = time - start_time_;
    if (out.span <= 0) return out;
    const double volume = lengths.prod();
    out.kinetic_mean = kinetic_integral_ / out.span;
    out.tensor = (kinetic_integral_ + virial_) / (volume * out.span);
    out.lateral = 0.5 * (out.tensor.x() + out.tensor.y());
    if (slab) {
      const double area = lengths.x() * lengths.y();
      out.normal_from_plates = plate_impulse_ / (2 * area * out.span);
      out.normal_from_virial = (kinetic_integral_.z() + virial_.z()) /
                               (area * (lengths.z() - diameter) * out.span);
    }
    return out;
  }

 private:
  void advance_to(double time) {
    kinetic_integral_ += squared_speeds_ * (time - last_time_);
    last_time_ = time;
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(start_time_, last_time_, squared_speeds_, kinetic_integral_, virial_, plate_impulse_);
  }

 private:
  double start_time_ = 0;
  double last_time_ = 0;
  Vec3<double> squared_speeds_ = Vec3<double>::Zero();
  Vec3<double> kinetic_integral_ = Vec3<double>::Zero();
  Vec3<double> virial_ = Vec3<double>::Zero();
  double plate_impulse_ = 0;
};

}  // namespace granlayer
