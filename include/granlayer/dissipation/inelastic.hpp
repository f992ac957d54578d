#pragma once
/// \file
/// Dissipation by inelastic collisions alone: the collision model's restitution does the work.

namespace granlayer {

/// Energy is lost in collisions with restitution e < 1 (sphere–sphere) and e_wall < 1
/// (sphere–plate); nothing is done after a kick. Empty: costs no storage.
struct InelasticCollisions {
  static constexpr bool elastic_collisions = false;
  template <class Context>
  void after_energy_input(Context&) {}
};

}  // namespace granlayer
