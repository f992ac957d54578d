// "Only the effects a scene calls for", for the event-driven engine's streaming: without
// gravity, moving plates or a probe, the engine holds nothing for them; with each, exactly its
// parameters and the one running value it needs.
#include <catch2/catch.hpp>

#include "granlayer/collision/rough_hard_sphere.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/slab.hpp"

using namespace granlayer;

namespace {

struct Falling : HardSpherePolicies {
  using body_force = Gravity<double>;
};
struct Shaken : HardSpherePolicies {
  using plates = VibratedPlates<double>;
};
struct ShakenFalling : Shaken {
  using body_force = Gravity<double>;
};
using Plain = EventDrivenEngine<Slab<>>;
using WithGravity = EventDrivenEngine<Slab<>, Falling>;
using WithPlates = EventDrivenEngine<Slab<>, Shaken>;
using WithBoth = EventDrivenEngine<Slab<>, ShakenFalling>;
using Accounts = Plain::EnergyAccounts;

}  // namespace

TEST_CASE("an event-driven scene without gravity or moving plates stores nothing for them",
          "[static][sizeof]") {
  STATIC_REQUIRE(std::is_empty_v<NoGravity>);
  STATIC_REQUIRE(std::is_empty_v<StillPlates<double>>);
  STATIC_REQUIRE(std::is_empty_v<NoEnergyProbe>);
  STATIC_REQUIRE_FALSE(Plain::curved_plate_times);
  STATIC_REQUIRE_FALSE(Plain::keeps_energy_accounts);
  // Gravity: g, and the energy accounts (the resting rule's lift is counted); padding aside,
  // nothing more. Moving plates add their amplitude and frequency and the phase at the last
  // rebase.
  STATIC_REQUIRE(sizeof(WithGravity) <= sizeof(Plain) + sizeof(Gravity<double>) + sizeof(Accounts) + 8);
  STATIC_REQUIRE(sizeof(WithPlates) <=
                 sizeof(Plain) + sizeof(VibratedPlates<double>) + sizeof(double) + sizeof(Accounts) + 8);
  STATIC_REQUIRE(sizeof(WithBoth) > sizeof(WithPlates));
}

namespace {
// A rule with a per-sphere state: the engine keeps one vector of it, and only then.
struct Tagging : HardSphereCollision<double> {
  struct sphere_state {
    int tag = 0;
    template <class Archive>
    void visit_state(Archive& archive) {
      archive(tag);
    }
  };
  template <class State>
  PairChange<double> pair(const PairImpact<double, State>& impact) const {
    return HardSphereCollision<double>::pair(impact);
  }
  template <class State>
  PlateChange<double> plate(const PlateImpact<double, State>& impact) const {
    return HardSphereCollision<double>::plate(impact);
  }
};
struct Tagged : HardSpherePolicies {
  using collision = Tagging;
};
}  // namespace

TEST_CASE("a collision rule without per-sphere state costs the engine no storage",
          "[static][sizeof]") {
  STATIC_REQUIRE_FALSE(Plain::keeps_sphere_states);
  STATIC_REQUIRE(EventDrivenEngine<Slab<>, Tagged>::keeps_sphere_states);
  STATIC_REQUIRE(sizeof(EventDrivenEngine<Slab<>, Tagged>) ==
                 sizeof(Plain) + sizeof(std::vector<Tagging::sphere_state>));
}

namespace {
struct Rough : HardSpherePolicies {
  using collision = RoughHardSphereCollision<double>;
};
using RoughEngine = EventDrivenEngine<Slab<>, Rough>;
}  // namespace

TEST_CASE("spins are stored only for a rough rule, apart from what predictions read",
          "[static][sizeof]") {
  STATIC_REQUIRE_FALSE(Plain::spins);
  STATIC_REQUIRE_FALSE(EventDrivenEngine<Slab<>, Tagged>::spins);
  STATIC_REQUIRE(RoughEngine::spins);
  // One rim velocity per sphere, in its own vector: the flight records the predictions and the
  // queue read keep their size, and the smooth engine holds no spin at all.
  STATIC_REQUIRE(sizeof(RoughSphereState) == 3 * sizeof(double));
  STATIC_REQUIRE(sizeof(RoughEngine) == sizeof(Plain) + sizeof(std::vector<RoughSphereState>) +
                                            sizeof(RoughHardSphereCollision<double>) -
                                            sizeof(HardSphereCollision<double>));
}

namespace {
struct Mixture : HardSpherePolicies {
  using sizes = MixedSpheres;
};
}  // namespace

TEST_CASE("spheres all alike store no diameter or mass, a mixture stores two arrays",
          "[static][sizeof][mixture]") {
  STATIC_REQUIRE(std::is_empty_v<detail::NoSphereSizes>);
  STATIC_REQUIRE_FALSE(Plain::mixed);
  // The flight record a prediction reads per candidate stays one cache line in both.
  STATIC_REQUIRE(sizeof(detail::FlightRecord) == 64);
  using Mixed = EventDrivenEngine<Slab<>, Mixture>;
  STATIC_REQUIRE(sizeof(Mixed) <= sizeof(Plain) + sizeof(detail::PerSphereSizes) + 8);
  STATIC_REQUIRE(sizeof(Mixed) >= sizeof(Plain) + sizeof(detail::PerSphereSizes));
}
