#pragma once
/// \file
/// Linear spring-dashpot contacts for soft spheres: a restoring force Y m δ along the normal,
/// normal damping −γ_n m v_n, and (rough spheres) a viscous shear force −γ_s m v_t, where v_t is
/// the tangential relative velocity at the contact point, spin included. Sphere–sphere and
/// sphere–plate contacts each have their own parameters. All forces are per unit sphere mass.
/// No static friction and no tangential spring: the paper's model.

#include <algorithm>
#include <limits>

#include "granlayer/collision/concepts.hpp"
#include "granlayer/collision/restitution.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer {

namespace detail {

template <class S>
void validate_normal(const NormalContact<S>& law, ContactPartner partner, const char* young_name,
                     const char* damping_name) {
  require_positive(young_name, law.young);
  require_in_range(damping_name, law.damping, S(0), std::numeric_limits<S>::max(), "[0, inf)");
  require_underdamped(law, partner, damping_name);
}

template <class S>
Vec3<S> normal_force(const NormalContact<S>& law, S overlap, const Vec3<S>& n, S normal_speed) {
  return (law.young * overlap - law.damping * normal_speed) * n;
}

}  // namespace detail

/// Rough spheres: normal spring-dashpot plus viscous shear. The parameters a scene leaves at
/// zero are refused by `validate()`; `paper()` gives the values of the reference paper.
template <class S = double>
struct SpringDashpot {
  using scalar_type = S;
  /// The contact exerts a tangential force, so spheres need spin to follow it.
  static constexpr bool has_shear = true;

  NormalContact<S> sphere;  ///< Between two spheres: Y (1/time²), γ_n (1/time).
  S shear = S(0);           ///< γ_s between two spheres (1/time), >= 0.
  NormalContact<S> plate;   ///< Between a sphere and a plate: Y_w, γ_nw.
  S plate_shear = S(0);     ///< γ_sw between a sphere and a plate (1/time), >= 0.
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(sphere, shear, plate, plate_shear);
  }

  /// The reference paper's contacts, in SI units: Y = Y_w = 1e7 s⁻², every γ = 200 s⁻¹.
  static constexpr SpringDashpot paper() {
    return {.sphere = {S(1e7), S(200)}, .shear = S(200), .plate = {S(1e7), S(200)},
            .plate_shear = S(200)};
  }

  /// Throws ParameterError naming the first parameter out of range.
  void validate() const {
    detail::validate_normal(sphere, ContactPartner::sphere, "young", "gamma_n");
    detail::validate_normal(plate, ContactPartner::plate, "wall_young", "wall_gamma_n");
    require_in_range("gamma_s", shear, S(0), std::numeric_limits<S>::max(), "[0, inf)");
    require_in_range("wall_gamma_s", plate_shear, S(0), std::numeric_limits<S>::max(),
                     "[0, inf)");
  }

  /// Force per unit mass on sphere i from sphere j: overlap δ > 0, unit normal `n` from j to i,
  /// `v_contact` the velocity of i's contact point relative to j's.
  [[nodiscard]] ContactForce<S> pair_force(S overlap, const Vec3<S>& n,
                                           const Vec3<S>& v_contact) const {
    const S vn = n.dot(v_contact);
    return {detail::normal_force(sphere, overlap, n, vn), -shear * (v_contact - vn * n)};
  }

  /// Force per unit mass on a sphere from a plate whose normal `n` points into the box.
  [[nodiscard]] ContactForce<S> wall_force(S overlap, const Vec3<S>& n,
                                           const Vec3<S>& v_contact) const {
    const S vn = n.dot(v_contact);
    return {detail::normal_force(plate, overlap, n, vn), -plate_shear * (v_contact - vn * n)};
  }

  /// The shorter of the two binary contact times: the one the time step must resolve.
  [[nodiscard]] S contact_time() const {
    return std::min(granlayer::contact_time(sphere, ContactPartner::sphere),
                    granlayer::contact_time(plate, ContactPartner::plate));
  }
};

/// Smooth soft spheres: the normal spring-dashpot alone. Spheres exert no torque on one another,
/// so a scene with these contacts needs no spin.
template <class S = double>
struct SmoothSpringDashpot {
  using scalar_type = S;
  static constexpr bool has_shear = false;

  NormalContact<S> sphere;  ///< Between two spheres: Y (1/time²), γ_n (1/time).
  NormalContact<S> plate;   ///< Between a sphere and a plate: Y_w, γ_nw.

  /// The reference paper's normal contacts (SpringDashpot::paper() without its shear).
  static constexpr SmoothSpringDashpot paper() {
    const SpringDashpot<S> rough = SpringDashpot<S>::paper();
    return {.sphere = rough.sphere, .plate = rough.plate};
  }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(sphere, plate);
  }

  void validate() const {
    detail::validate_normal(sphere, ContactPartner::sphere, "young", "gamma_n");
    detail::validate_normal(plate, ContactPartner::plate, "wall_young", "wall_gamma_n");
  }

  [[nodiscard]] ContactForce<S> pair_force(S overlap, const Vec3<S>& n,
                                           const Vec3<S>& v_contact) const {
    return {detail::normal_force(sphere, overlap, n, n.dot(v_contact)), Vec3<S>::Zero()};
  }

  [[nodiscard]] ContactForce<S> wall_force(S overlap, const Vec3<S>& n,
                                           const Vec3<S>& v_contact) const {
    return {detail::normal_force(plate, overlap, n, n.dot(v_contact)), Vec3<S>::Zero()};
  }

  [[nodiscard]] S contact_time() const {
    return std::min(granlayer::contact_time(sphere, ContactPartner::sphere),
                    granlayer::contact_time(plate, ContactPartner::plate));
  }
};

}  // namespace granlayer
