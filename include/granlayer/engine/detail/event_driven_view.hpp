#pragma once
/// \file
/// The event-driven engine's view for its forcing and dissipation policies (a KickContext,
/// forcing/concepts.hpp): what a policy may read and do between events.

#include <cstdint>

#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer::detail {

/// Sphere indices are the engine's storage slots; velocities and kicks are in real units.
/// `Engine` befriends it.
template <class Engine>
class EventDrivenView {
 public:
  using scalar_type = double;
  explicit EventDrivenView(Engine& engine) : engine_(engine) {}
  [[nodiscard]] Index size() const { return engine_.size(); }
  [[nodiscard]] Vec3<double> velocity(Index i) const {
    return engine_.velocity_now(i) * engine_.scale();
  }
  /// m_i, in the scene's mass unit (1 for spheres all alike).
  [[nodiscard]] double mass(Index i) const { return engine_.mass_of(i); }
  /// v_i += dv; only i's events are re-predicted.
  void kick(Index i, const Vec3<double>& dv) { engine_.kick(i, dv); }
  Random& random() { return engine_.random_; }
  /// Calls f(j) for each of sphere i's neighbour candidates (the neighbour scheme's: the
  /// spheres of the adjacent cells, or of i's shell list).
  template <class F>
  void for_each_neighbour(Index i, F&& f) const {
    engine_.neighbors_.for_each_candidate(
        i, [&](std::int32_t j, const Vec3<double>&) { f(Index{j}); });
  }
  /// Σ m |v|²/2: O(1) with a velocity scale (a running sum), O(N) otherwise.
  [[nodiscard]] double kinetic_energy() const {
    if constexpr (Engine::has_velocity_scale) {
      const auto& scale = engine_.scale_;
      return 0.5 * scale.factor * scale.factor * scale.squares;
    } else {
      return engine_.kinetic_energy();
    }
  }
  /// Every velocity times `factor` (> 0), in O(1): the scale changes, every predicted event
  /// stays valid in the engine's internal time. Needs a rescaling dissipation policy.
  void scale_velocities(double factor)
    requires Engine::has_velocity_scale
  {
    engine_.scale_all(factor);
  }

 private:
  Engine& engine_;
};

}  // namespace granlayer::detail
