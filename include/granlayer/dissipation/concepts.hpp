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

#include <concepts>

namespace granlayer {

template <class D, class Context>
concept DissipationPolicy = requires(D d, Context& ctx) {
  { D::elastic_collisions } -> std::convertible_to<bool>;
  d.after_energy_input(ctx);
};

}  // namespace granlayer
