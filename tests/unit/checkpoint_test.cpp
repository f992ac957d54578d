// Checkpoint and restart: a run of 2K collisions and a run of K, checkpoint, restart and K end
// in the same state bit for bit, for every kind of policy state (queues, neighbour schemes,
// forcings with stored kicks, the sink's velocity scale, the observer's sums); damaged and
// mismatched files are refused.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>

#include "granlayer/checkpoint/checkpoint.hpp"
#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/forcing/hot_wall.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"
#include "support/engine_state.hpp"
#include "support/scratch_files.hpp"

using namespace granlayer;
using granlayer::testing::file_bytes;
using granlayer::testing::same_state;
using granlayer::testing::scratch_file;
using granlayer::testing::write_bytes;

namespace {

// The engine's archived state, as a checkpoint file holds it.
template <class Engine>
std::string archived_state(const Engine& engine) {
  StateWriter writer;
  engine.save(writer);
  return writer.bytes();
}

struct CoolingLists : HardSpherePolicies {
  using observer = CollisionalPressure;
};
struct KickedCells : HardSpherePolicies {
  using neighbors = CellCrossing;
  using forcing = GlobalKick;
  using observer = CollisionalPressure;
};
struct LocalKickSink : HardSpherePolicies {
  using forcing = LocalKick;
  using dissipation = GlobalSink;
};
struct HotWallHeap : HardSpherePolicies {
  using forcing = HotWall;
  using queue = IndexedHeap<>;
  using observer = CollisionalPressure;
};

// Policies with parameters away from their defaults, so that a policy restored to its defaults
// instead of its state would show.
template <class Policies, class G>
EventDrivenEngine<G, Policies> start(const G& geometry, Index n, double e,
                                     typename Policies::forcing forcing = {}) {
  Random random(7);
  const Matrix3X<double> r = lattice_placement(geometry, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  return EventDrivenEngine<G, Policies>({.geometry = geometry,
                                         .positions = r,
                                         .velocities = v,
                                         .collision = {.restitution = e, .wall_restitution = e},
                                         .options = {.tc_duration = e < 1 ? 1e-5 : 0.0},
                                         .forcing = forcing,
                                         .seed = 11});
}

// 2K collisions straight, against K, save, restore, K; and the saving run going on itself.
template <class Engine>
void check_restart_is_exact(Engine straight, const std::string& name) {
  constexpr std::int64_t half = 20000;
  Engine interrupted = straight;
  straight.run_collisions(2 * half);
  // Stop at a time, not at an event, as the runners do between samples.
  interrupted.run_collisions(half);
  interrupted.run_until(interrupted.time() + 0.37);
  if constexpr (std::is_same_v<typename Engine::Forcing, HotWall>) {
    // Stop where a kick is owed: the stored kick is part of the state.
    while (interrupted.forcing().owed_kick().isZero()) interrupted.step();
  }
  const std::filesystem::path file = scratch_file(name);
  save_checkpoint(file, interrupted, "scene: " + name);
  Engine resumed = load_checkpoint<Engine>(file);
  REQUIRE(same_state(resumed, interrupted));

  const std::int64_t left = 2 * half - interrupted.counts().collisions;
  interrupted.run_collisions(left);
  resumed.run_collisions(left);
  REQUIRE(resumed.counts().collisions == 2 * half);
  // Bit for bit: positions, velocities, time, counters, queue, generator, policies. Stopping
  // at a time between events changes nothing either: the straight run agrees too.
  CHECK(resumed.time() == straight.time());
  CHECK((resumed.positions() == straight.positions()));
  CHECK((resumed.velocities() == straight.velocities()));
  CHECK(same_state(resumed, straight));
  CHECK(same_state(interrupted, straight));

  // Equal states give identical files.
  const std::filesystem::path again = scratch_file(name + "_again");
  save_checkpoint(file, interrupted, "scene: " + name);
  save_checkpoint(again, resumed, "scene: " + name);
  CHECK((file_bytes(file) == file_bytes(again)));  // (no dump of binary bytes)
  std::filesystem::remove(file);
  std::filesystem::remove(again);
}

}  // namespace

TEST_CASE("a restarted event-driven run continues bit for bit", "[checkpoint]") {
  const Slab<> slab{.lx = 14, .ly = 14, .height = 1.75};
  SECTION("cooling, shell lists, calendar queue, pressure observer") {
    check_restart_is_exact(start<CoolingLists>(slab, 300, 0.9), "cooling");
  }
  SECTION("global kicks, cell crossings") {
    check_restart_is_exact(
        start<KickedCells>(slab, 300, 0.9, GlobalKick({.kick = 0.05, .per_collision = 0.3})),
        "kicked");
  }
  SECTION("local kicks with the global sink's velocity scale") {
    check_restart_is_exact(
        start<LocalKickSink>(slab, 300, 1.0, LocalKick({.kick = 0.2, .per_collision = 2.5})),
        "sink");
  }
  SECTION("hot wall with an owed kick, binary heap") {
    check_restart_is_exact(start<HotWallHeap>(slab, 300, 0.9, HotWall({.kick = 0.3})),
                           "hotwall");
  }
  SECTION("periodic box, elastic") {
    const PeriodicBox<> box{.lx = 8, .ly = 8, .lz = 8};
    check_restart_is_exact(start<HardSpherePolicies>(box, 300, 1.0), "periodic");
  }
}

TEST_CASE("a run in pieces of a few events is the run in one call", "[checkpoint]") {
  // The runners stop every so many events to look at signals and the clock; the pieces must
  // change nothing. A time end and a collision limit both fall inside a piece somewhere.
  const Slab<> slab{.lx = 14, .ly = 14, .height = 1.75};
  auto whole = start<KickedCells>(slab, 300, 0.9, GlobalKick({.kick = 0.05, .per_collision = 0.3}));
  auto pieces = whole;
  const double until = whole.time() + 3.0;
  const std::int64_t limit = 25000;
  CHECK(whole.run_until(until, limit));
  int calls = 0;
  while (!pieces.run_until(until, limit, 97)) ++calls;
  CHECK(calls > 100);
  CHECK(pieces.time() == whole.time());
  CHECK(same_state(pieces, whole));
  CHECK((pieces.positions() == whole.positions()));
  // At its end, one more call does nothing and says it is there.
  const std::int64_t events = pieces.counts().events();
  CHECK(pieces.run_until(until, limit, 97));
  CHECK(pieces.counts().events() == events);
}

TEST_CASE("damaged and mismatched checkpoints are refused", "[checkpoint]") {
  const Slab<> slab{.lx = 14, .ly = 14, .height = 1.75};
  auto engine = start<CoolingLists>(slab, 300, 0.9);
  engine.run_collisions(1000);
  using Engine = decltype(engine);
  const std::filesystem::path file = scratch_file("refusals");
  save_checkpoint(file, engine);
  const std::string good = file_bytes(file);
  const std::filesystem::path bad = scratch_file("refusals_bad");

  SECTION("another engine type") {
    using Other = EventDrivenEngine<Slab<>, KickedCells>;
    CHECK_THROWS_WITH(load_checkpoint<Other>(file), Catch::Contains("holds a state of") &&
                                                        Catch::Contains("KickedCells"));
  }
  SECTION("a truncated file") {
    write_bytes(bad, good.substr(0, good.size() - 100));
    CHECK_THROWS_WITH(load_checkpoint<Engine>(bad), Catch::Contains("checksum"));
  }
  SECTION("a flipped bit") {
    std::string damaged = good;
    damaged[damaged.size() / 2] = char(damaged[damaged.size() / 2] ^ 0x10);
    write_bytes(bad, damaged);
    CHECK_THROWS_WITH(load_checkpoint<Engine>(bad), Catch::Contains("damaged"));
  }
  SECTION("not a checkpoint at all") {
    write_bytes(bad, "n,density\n300,0.7\n");
    CHECK_THROWS_WITH(load_checkpoint<Engine>(bad), Catch::Contains("not a granlayer checkpoint"));
  }
  SECTION("a missing file") {
    CHECK_THROWS_WITH(load_checkpoint<Engine>(scratch_file("nowhere")),
                      Catch::Contains("cannot be opened"));
  }
  SECTION("an edited state with its checksum summed again") {
    // What the checksum cannot see: a position edited in the state (found by its bytes), the
    // file summed again. The engine's own checks refuse it.
    // Before any event the stored positions are the given ones.
    const Engine fresh = start<CoolingLists>(slab, 300, 0.9);
    const double z = fresh.positions()(2, 7);
    const std::string state = archived_state(fresh);
    const std::string pattern(reinterpret_cast<const char*>(&z), sizeof z);
    REQUIRE(state.find(pattern) != std::string::npos);
    auto edited = [&](double value) {  // the spheres of that lattice layer, all of them
      std::string bytes = state;
      for (std::size_t at = bytes.find(pattern); at != std::string::npos;
           at = bytes.find(pattern, at + sizeof value)) {
        std::memcpy(bytes.data() + at, &value, sizeof value);
      }
      write_checkpoint_file(bad, {.version = version_string(), .kind = state_kind<Engine>(),
                                  .description = "", .state = bytes});
    };
    edited(std::numeric_limits<double>::quiet_NaN());
    CHECK_THROWS_WITH(load_checkpoint<Engine>(bad), Catch::Contains("not finite"));
    edited(slab.height + 3.0);
    CHECK_THROWS_WITH(load_checkpoint<Engine>(bad), Catch::Contains("outside the plates"));
    edited(z + 1e-3);  // moved, but still a valid state: restores
    CHECK_NOTHROW(load_checkpoint<Engine>(bad));
  }
  SECTION("another library version") {
    // The layout of checkpoint_file.hpp, written here with an older version number and a
    // correct checksum: only the version check can refuse it.
    StateWriter writer;
    writer(std::string("0.0.1"));
    const std::string rest = good.substr(std::string("granlayer checkpoint 1\n").size() + 8 +
                                         version_string().size());
    std::string bytes = "granlayer checkpoint 1\n" + writer.bytes() +
                        rest.substr(0, rest.size() - 8);
    const std::uint64_t checksum = detail::fnv1a(bytes);
    bytes.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
    write_bytes(bad, bytes);
    CHECK_THROWS_WITH(load_checkpoint<Engine>(bad), Catch::Contains("written by granlayer 0.0.1"));
  }
  SECTION("an unwritable place leaves nothing behind") {
    const std::filesystem::path nowhere = scratch_file("no_such_dir") / "run.ckpt";
    CHECK_THROWS_WITH(save_checkpoint(nowhere, engine), Catch::Contains(nowhere.string()));
    CHECK_FALSE(std::filesystem::exists(nowhere.string() + ".partial"));
  }
  std::filesystem::remove(file);
  std::filesystem::remove(bad);
}

TEST_CASE("a state archive refuses what does not fit", "[checkpoint]") {
  StateWriter writer;
  const std::vector<double> values{1.5, -2.25, 3};
  writer(values, std::string("abc"), std::optional<int>(4));
  std::vector<double> read;
  std::string text;
  std::optional<int> number;
  StateReader reader(writer.bytes());
  reader(read, text, number);
  reader.expect_end();
  CHECK(read == values);
  CHECK(text == "abc");
  CHECK(number == 4);

  // A damaged length cannot make the reader allocate: it is checked against what is left.
  std::string bytes = writer.bytes();
  bytes[7] = char(0x7f);
  StateReader damaged(bytes);
  CHECK_THROWS_WITH(damaged(read), Catch::Contains("exceeds what is left"));
  StateReader short_reader(std::string_view(writer.bytes()).substr(0, 4));
  CHECK_THROWS_WITH(short_reader(read), Catch::Contains("ends early"));
  StateReader long_reader(writer.bytes());
  long_reader(read);
  CHECK_THROWS_WITH(long_reader.expect_end(), Catch::Contains("left over"));
}
