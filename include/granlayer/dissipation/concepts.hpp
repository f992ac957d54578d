#pragma once
/// \file
/// What a dissipation policy must provide: how energy leaves the system.
///
/// | expression                       | result | meaning                                     |
/// |----------------------------------|--------|---------------------------------------------|
/// | `D::elastic_collisions`          | bool   | compile-time: collisions ignore restitution |
/// | `d.after_energy_input(ctx)`      | —      | called after each kick; a global sink       |
/// |                                  |        | rescales all velocities here                |
///
/// Inelastic collisions dissipate inside the collision rule (elastic_collisions = false, nothing
/// to do after a kick); a global sink keeps collisions elastic and removes the energy a kick put
/// in (elastic_collisions = true).
///
/// Optional: `D::rescales_velocities` (true) asks the engine for a global velocity scale, so
/// that `ctx.scale_velocities(f)` and `ctx.kinetic_energy()` cost O(1); `d.begin(ctx)` is called
/// once the engine is set up.

#include <concepts>

namespace granlayer {

/// True when `D` declares `static constexpr bool rescales_velocities = true`.
template <class D>
inline constexpr bool dissipation_rescales_velocities = requires { requires D::rescales_velocities; };

template <class D, class Context>
concept DissipationPolicy = requires(D d, Context& ctx) {
  { D::elastic_collisions } -> std::convertible_to<bool>;
  d.after_energy_input(ctx);
};

}  // namespace granlayer
