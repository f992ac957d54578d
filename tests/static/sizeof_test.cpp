// "Only the effects a scene calls for", in bytes: a store without rotation holds no spin
// array, and the empty policies of a scene without forcing take no space in the object that
// holds them.
#include <catch2/catch.hpp>

#include <type_traits>

#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/dissipation/inelastic.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/observe/collisional_pressure.hpp"
#include "granlayer/store/particle_store.hpp"

using namespace granlayer;

namespace {

template <class T>
concept HasSpinAccessor = requires(T t) { t.angular_velocities(); };

// How an engine holds its policies: each role a distinct empty type, so they can all share the
// address of the first real member.
struct ComposedWithEmptyPolicies {
  GRANLAYER_NO_UNIQUE_ADDRESS NoForcing forcing;
  GRANLAYER_NO_UNIQUE_ADDRESS InelasticCollisions dissipation;
  double clock = 0;
};

}  // namespace

TEST_CASE("a store without rotation has no spin array", "[static][sizeof]") {
  using Smooth = ParticleStore<double, field::Position, field::Velocity>;
  using Rough = ParticleStore<double, field::Position, field::Velocity, field::AngularVelocity>;
  STATIC_REQUIRE_FALSE(HasSpinAccessor<Smooth>);
  STATIC_REQUIRE(HasSpinAccessor<Rough>);
  STATIC_REQUIRE_FALSE(Smooth::has<field::AngularVelocity>);
  // One Eigen 3×N matrix more, and nothing else.
  STATIC_REQUIRE(sizeof(Rough) == sizeof(Smooth) + sizeof(Matrix3X<double>));
  STATIC_REQUIRE(Rough::bytes_per_particle - Smooth::bytes_per_particle == 3 * sizeof(double));
}

TEST_CASE("empty policies cost no storage", "[static][sizeof]") {
  STATIC_REQUIRE(std::is_empty_v<NoForcing>);
  STATIC_REQUIRE(std::is_empty_v<InelasticCollisions>);
  STATIC_REQUIRE(sizeof(ComposedWithEmptyPolicies) == sizeof(double));
}

TEST_CASE("float stores take half the memory per particle", "[static][sizeof]") {
  STATIC_REQUIRE(2 * HardSphereStore<float>::bytes_per_particle ==
                 HardSphereStore<double>::bytes_per_particle);
}

namespace {
struct WithPressure : HardSpherePolicies {
  using observer = CollisionalPressure;
};
}  // namespace

TEST_CASE("an engine without an observer stores nothing for one", "[static][sizeof]") {
  // NoObserver is empty and held with [[no_unique_address]]: the engine with the pressure
  // observer is larger by the observer's state (up to alignment padding), the plain one by
  // nothing.
  using Plain = EventDrivenEngine<Slab<>>;
  using Measured = EventDrivenEngine<Slab<>, WithPressure>;
  STATIC_REQUIRE(std::is_empty_v<NoObserver>);
  STATIC_REQUIRE(sizeof(Measured) - sizeof(Plain) >= sizeof(CollisionalPressure) - alignof(CollisionalPressure));
  STATIC_REQUIRE(sizeof(Measured) > sizeof(Plain));
}

namespace {
struct Kicked : HardSpherePolicies {
  using forcing = GlobalKick;
};
struct KickedWithSink : Kicked {
  using dissipation = GlobalSink;
};
}  // namespace

TEST_CASE("only a scene that drives or rescales stores energy accounts or a velocity scale",
          "[static][sizeof]") {
  using Plain = EventDrivenEngine<Slab<>>;
  using Driven = EventDrivenEngine<Slab<>, Kicked>;
  using Sunk = EventDrivenEngine<Slab<>, KickedWithSink>;
  STATIC_REQUIRE(!Plain::keeps_energy_accounts);
  STATIC_REQUIRE(!Plain::has_velocity_scale);
  STATIC_REQUIRE(Driven::keeps_energy_accounts);
  STATIC_REQUIRE(!Driven::has_velocity_scale);
  STATIC_REQUIRE(Sunk::has_velocity_scale);
  // The forcing's state plus the accounts (three doubles); the scale adds four doubles and a
  // count on top.
  STATIC_REQUIRE(sizeof(Driven) >= sizeof(Plain) + sizeof(GlobalKick) + 3 * sizeof(double) - alignof(Driven));
  STATIC_REQUIRE(sizeof(Sunk) >= sizeof(Driven) + 4 * sizeof(double));
}

namespace {
struct StillSmooth : SoftSpherePolicies<> {
  using store = SoftSphereStore<>;
  using collision = SmoothSpringDashpot<>;
  using plates = StillPlates<>;
  using body_force = NoGravity;
};
struct Paper : SoftSpherePolicies<> {};
struct PaperProbed : SoftSpherePolicies<> {
  using probe = PlateWorkTotals<>;
};
}  // namespace

TEST_CASE("a soft scene stores only the effects it calls for", "[static][sizeof]") {
  // No spin, no torque: two 3×N arrays fewer per sphere.
  STATIC_REQUIRE(RoughSphereStore<>::bytes_per_particle - SoftSphereStore<>::bytes_per_particle ==
                 6 * sizeof(double));
  STATIC_REQUIRE_FALSE(HasSpinAccessor<SoftSphereStore<>>);
  using Plain = TimeSteppedEngine<StillSmooth>;
  using Vibrated = TimeSteppedEngine<Paper>;
  using Probed = TimeSteppedEngine<PaperProbed>;
  STATIC_REQUIRE(!Plain::rotates && !Plain::has_gravity && !Plain::plates_move);
  STATIC_REQUIRE(Vibrated::rotates && Vibrated::has_gravity && Vibrated::plates_move);
  STATIC_REQUIRE(std::is_empty_v<StillPlates<>> && std::is_empty_v<NoGravity> &&
                 std::is_empty_v<NoEnergyProbe>);
  // The paper's scene holds the plate motion, g, the shear dampings and two more store
  // arrays; nothing else.
  STATIC_REQUIRE(sizeof(Vibrated) == sizeof(Plain) + sizeof(VibratedPlates<>) +
                                         sizeof(Gravity<>) + 2 * sizeof(double) +
                                         2 * sizeof(Matrix3X<double>));
  // An active probe adds its own state and the energy accounts.
  STATIC_REQUIRE(sizeof(Probed) ==
                 sizeof(Vibrated) + sizeof(PlateWorkTotals<>) + sizeof(SoftEnergyAccounts<double>));
}

namespace {
template <class Rule>
struct StillSmoothKicked : StillSmooth {
  using forcing = TimedKicks<Rule>;
};
struct StillSmoothKickedProbed : StillSmoothKicked<GlobalKick> {
  using probe = PlateWorkTotals<>;
};
struct StillSmoothProbed : StillSmooth {
  using probe = PlateWorkTotals<>;
};
}  // namespace

TEST_CASE("a soft scene without a forcing holds no forcing state and no generator",
          "[static][sizeof]") {
  using Plain = TimeSteppedEngine<StillSmooth>;
  using Global = TimeSteppedEngine<StillSmoothKicked<GlobalKick>>;
  using Local = TimeSteppedEngine<StillSmoothKicked<LocalKick>>;
  STATIC_REQUIRE(std::is_empty_v<NoForcing>);
  STATIC_REQUIRE(!Plain::driven && !Plain::lists_partners);
  STATIC_REQUIRE(Global::driven && !Global::lists_partners);
  STATIC_REQUIRE(Local::driven && Local::lists_partners);
  // A forcing adds its own state and the generator it draws from; local kicks also the table
  // of each sphere's list partners. Were NoForcing or the absent generator to take a byte in
  // the plain engine, these would be off by its padding.
  STATIC_REQUIRE(sizeof(Global) == sizeof(Plain) + sizeof(TimedKicks<GlobalKick>) + sizeof(Random));
  STATIC_REQUIRE(sizeof(Local) == sizeof(Plain) + sizeof(TimedKicks<LocalKick>) + sizeof(Random) +
                                      sizeof(detail::ListPartners));
  // The accounts of a kicked scene hold one sum more: what the kicks put in.
  using Probed = TimeSteppedEngine<StillSmoothProbed>;
  using KickedProbed = TimeSteppedEngine<StillSmoothKickedProbed>;
  STATIC_REQUIRE(std::is_same_v<Probed::EnergyAccounts, SoftEnergyAccounts<double>>);
  STATIC_REQUIRE(sizeof(KickedSoftEnergyAccounts<double>) ==
                 sizeof(SoftEnergyAccounts<double>) + sizeof(double));
  STATIC_REQUIRE(sizeof(KickedProbed) == sizeof(Probed) + sizeof(TimedKicks<GlobalKick>) +
                                             sizeof(Random) + sizeof(double));
}

namespace {
struct PaperWithFriction : SoftSpherePolicies<> {
  using collision = FrictionalSpringDashpot<>;
};
}  // namespace

TEST_CASE("a soft scene whose contact law has no history stores none", "[static][sizeof]") {
  using Viscous = TimeSteppedEngine<Paper>;
  using Frictional = TimeSteppedEngine<PaperWithFriction>;
  STATIC_REQUIRE(std::is_empty_v<detail::NoContactHistory>);
  STATIC_REQUIRE(!Viscous::remembers && Frictional::remembers);
  // The frictional engine holds the history and the law's larger parameter set, and nothing
  // else: were the absent history to take a byte in the paper's engine, this would be off by
  // its padding.
  STATIC_REQUIRE(sizeof(Frictional) == sizeof(Viscous) + sizeof(detail::ContactHistory<double>) +
                                           sizeof(FrictionalSpringDashpot<>) -
                                           sizeof(SpringDashpot<>));
}
