// Trajectory output: frames written in extended XYZ and LAMMPS dump format read back bit for bit
// (box, periodic axes, time, step, metadata, every field), and the writer's refusals.

#include "granlayer/io/trajectory.hpp"

#include <bit>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"
#include "support/trajectory_read.hpp"

using namespace granlayer;
using granlayer::io::TrajectoryFormat;
using granlayer::io::TrajectoryFrame;
using granlayer::io::TrajectoryWriter;

namespace {

/// A directory of this process's own (test processes run side by side, from several build
/// trees too), removed at exit.
struct ScratchDirectory {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("granlayer_trajectory_test_" +
       std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()) + "_" +
       std::to_string(std::random_device{}()));
  ScratchDirectory() { std::filesystem::create_directories(path); }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

std::filesystem::path scratch(const std::string& name) {
  static const ScratchDirectory dir;
  const auto path = dir.path / name;
  std::filesystem::remove(path);
  return path;
}

/// True when `a` and `b` have the same shape and every entry the same bit pattern (so -0.0 and
/// 0.0 differ): what a lossless round trip promises.
template <class A, class B>
bool same_bits(const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Index j = 0; j < a.cols(); ++j)
    for (Index i = 0; i < a.rows(); ++i) {
      if constexpr (std::is_floating_point_v<typename A::Scalar>) {
        if (std::bit_cast<std::uint64_t>(double(a.derived().coeff(i, j))) !=
            std::bit_cast<std::uint64_t>(double(b.derived().coeff(i, j))))
          return false;
      } else if (a.derived().coeff(i, j) != b.derived().coeff(i, j)) {
        return false;
      }
    }
  return true;
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// A frame of 5 spheres whose numbers test the text round trip: values with no short decimal
/// form (1/3, 0.1 + 0.2), a subnormal, -0.0, the largest double, and `salt` to tell frames apart.
template <class G>
TrajectoryFrame sample_frame(const G& geometry, double salt, std::int64_t step) {
  const Index n = 5;
  Matrix3X<double> r(3, n);
  Matrix3X<double> v(3, n);
  Matrix3X<double> w(3, n);
  ArrayX<double> psi(n);
  Eigen::Array<int, 1, Eigen::Dynamic> cell(n);
  Eigen::Matrix<long, 3, Eigen::Dynamic> image(3, n);
  for (Index i = 0; i < n; ++i) {
    r.col(i) = Vec3<double>(1.0 / 3.0 + double(i) * 7.1 + salt, 0.1 + 0.2 + double(i),
                            0.5 + 0.15 * double(i) + salt / 100);
    v.col(i) = Vec3<double>(std::sqrt(2.0) * double(i - 2), -0.0, 1e-310 * double(i + 1) + salt);
    w.col(i) =
        Vec3<double>(std::numeric_limits<double>::max(), -1e300 * double(i), std::exp(double(i)));
    psi[i] = std::sin(double(i) + salt);
    cell[i] = int(i * 1000 - 2) - int(salt);
    image.col(i) << -long(i), 0, (long(1) << 40) + i;
  }
  TrajectoryFrame frame{.time = 12.5 + salt / 7, .step = step, .positions = r};
  frame.set_box(geometry)
      .add_vector("velocity", v)
      .add_vector("angular_velocity", w)
      .add_scalar("psi8", psi)
      .add_integer("cell", cell)
      .add_integer_vector("image", image)
      .add_metadata("psi8_global", 0.1 * salt)
      .add_metadata("phase", "coexistence (two phases)");
  return frame;
}

std::vector<testing::ReadFrame> read_back(const std::filesystem::path& path,
                                          TrajectoryFormat format) {
  return format == TrajectoryFormat::extended_xyz
             ? testing::read_extended_xyz(path.string())
             : testing::read_lammps_dump(path.string(), {"cell", "image"});
}

void require_same(const testing::ReadFrame& read, const TrajectoryFrame& written,
                  const io::TrajectoryMetadata& run_metadata) {
  CHECK(same_bits(read.time, written.time));
  CHECK(read.step == written.step);
  CHECK(same_bits(read.lengths, written.lengths));
  CHECK(same_bits(read.origin, written.origin));
  CHECK(read.periodic == written.periodic);
  CHECK(same_bits(read.positions, written.positions));
  REQUIRE(read.field_names.size() == written.fields.size());
  for (std::size_t f = 0; f < written.fields.size(); ++f) {
    const io::TrajectoryField& field = written.fields[f];
    INFO("field " << field.name);
    CHECK(read.field_names[f] == field.name);
    if (field.is_integer()) {
      REQUIRE(read.integers.count(field.name) == 1);
      CHECK(same_bits(read.integers.at(field.name), std::get<io::IntegerColumns>(field.values)));
    } else {
      REQUIRE(read.reals.count(field.name) == 1);
      CHECK(same_bits(read.reals.at(field.name), std::get<io::RealColumns>(field.values)));
    }
  }
  io::TrajectoryMetadata expected = run_metadata;
  expected.insert(expected.end(), written.metadata.begin(), written.metadata.end());
  CHECK(read.metadata == expected);
}

template <class G>
void check_round_trip(const G& geometry, const std::string& file) {
  const auto path = scratch(file);
  const TrajectoryFormat format = io::format_from_path(path);
  const io::TrajectoryMetadata run{{"seed", "42"}, {"scene", "L=40 H=1.75"}, {"version", "0.1.0"}};
  const TrajectoryFrame first = sample_frame(geometry, 0.0, 0);
  const TrajectoryFrame second = sample_frame(geometry, 1.0, 123456789012);
  {
    TrajectoryWriter writer(path, {.metadata = run});
    writer.write(first);
    writer.write(second);
    writer.close();
    CHECK(writer.frames_written() == 2);
  }
  const auto frames = read_back(path, format);
  REQUIRE(frames.size() == 2);
  require_same(frames[0], first, run);
  require_same(frames[1], second, run);
}

}  // namespace

TEST_CASE("Trajectory frames read back bit for bit, slab and periodic box, both formats",
          "[trajectory]") {
  const Slab<> slab{.lx = 40, .ly = 40.0 / 3.0, .height = 1.75};
  const PeriodicBox<> box{.lx = 10.1, .ly = 10.2, .lz = 0.1 + 0.2};
  SECTION("extended XYZ, slab") { check_round_trip(slab, "slab.xyz"); }
  SECTION("extended XYZ, periodic box") { check_round_trip(box, "box.extxyz"); }
  SECTION("LAMMPS dump, slab") { check_round_trip(slab, "slab.dump"); }
  SECTION("LAMMPS dump, periodic box") { check_round_trip(box, "box.lammpstrj"); }
}

TEST_CASE("Trajectory headers spell what OVITO and ASE expect", "[trajectory]") {
  const Slab<> slab{.lx = 40, .ly = 30, .height = 1.75};
  const TrajectoryFrame frame = sample_frame(slab, 0.0, 7);
  SECTION("extended XYZ") {
    const auto path = scratch("header.xyz");
    TrajectoryWriter(path, {.metadata = {{"seed", "42"}}}).write(frame);
    std::ifstream in(path);
    std::string count;
    std::string header;
    std::getline(in, count);
    std::getline(in, header);
    CHECK(count == "5");
    CHECK(header ==
          "Lattice=\"40 0 0 0 30 0 0 0 1.75\" "
          "Properties=species:S:1:pos:R:3:velo:R:3:omega:R:3:psi8:R:1:cell:I:1:image:I:3 "
          "Time=12.5 Timestep=7 pbc=\"T T F\" seed=42 psi8_global=0 "
          "phase=\"coexistence (two phases)\"");
    std::string row;
    std::getline(in, row);
    CHECK(row.rfind("X 0.3333333333333333 0.30000000000000004 0.5 -2.8284271247461903 -0 ", 0) ==
          0);
  }
  SECTION("LAMMPS dump") {
    const auto path = scratch("header.dump");
    TrajectoryWriter(path, {.metadata = {{"seed", "42"}}}).write(frame);
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(text.rfind("ITEM: TIME\n12.5\nITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n5\n"
                     "ITEM: BOX BOUNDS pp pp ff\n0 40\n0 30\n0 1.75\n"
                     "ITEM: METADATA\nseed=42\npsi8_global=0\nphase=coexistence (two phases)\n"
                     "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz psi8 cell "
                     "image_x image_y image_z\n1 1 0.3333333333333333 ",
                     0) == 0);
  }
  SECTION("no metadata section without metadata") {
    const auto path = scratch("plain.dump");
    TrajectoryFrame bare{.positions = frame.positions};
    bare.set_box(slab);
    TrajectoryWriter(path).write(bare);
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(text.find("METADATA") == std::string::npos);
    CHECK(text.find("ITEM: ATOMS id type x y z\n") != std::string::npos);
  }
}

TEST_CASE("Trajectory formats follow the file extension", "[trajectory]") {
  CHECK(io::format_from_path("a/run.xyz") == TrajectoryFormat::extended_xyz);
  CHECK(io::format_from_path("run.EXTXYZ") == TrajectoryFormat::extended_xyz);
  CHECK(io::format_from_path("run.dump") == TrajectoryFormat::lammps_dump);
  CHECK(io::format_from_path("run.lammpstrj") == TrajectoryFormat::lammps_dump);
  for (const char* bad : {"run.txt", "run", "run.xyz.gz"}) {
    INFO(bad);
    try {
      (void)io::format_from_path(bad);
      FAIL("accepted");
    } catch (const ParameterError& e) {
      CHECK(e.parameter() == "trajectory");
      CHECK_THAT(e.what(), Catch::Contains(bad) && Catch::Contains(".xyz") &&
                               Catch::Contains(".extxyz") && Catch::Contains(".dump") &&
                               Catch::Contains(".lammpstrj"));
    }
  }
}

TEST_CASE("Trajectory fields and metadata need names every reader accepts", "[trajectory]") {
  TrajectoryFrame frame{.lengths = {1, 1, 1}, .positions = Matrix3X<double>::Zero(3, 2)};
  const ArrayX<double> two = ArrayX<double>::Zero(2);
  for (const char* bad : {"", "psi 8", "psi:8", "8psi", "ψ8", "a=b", "v.x"}) {
    INFO("'" << bad << "'");
    CHECK_THROWS_MATCHES(frame.add_scalar(bad, two), ParameterError,
                         Catch::Predicate<ParameterError>(
                             [](const ParameterError& e) { return e.parameter() == "field"; }));
  }
  CHECK_NOTHROW(frame.add_scalar("psi_8", two).add_scalar("_cell2", two));
  frame.add_metadata("driven", true).add_metadata("kicks", std::int64_t{-3}).add_metadata("e", 0.1);
  CHECK(frame.metadata == io::TrajectoryMetadata{{"driven", "T"}, {"kicks", "-3"}, {"e", "0.1"}});
  CHECK_THROWS_AS(frame.add_vector("velocity", two), ParameterError);  // not 3 × N
  CHECK_THROWS_AS(frame.add_metadata("Time", "1"), ParameterError);    // written by the format
  CHECK_THROWS_AS(frame.add_metadata("pbc", "T"), ParameterError);
  CHECK_THROWS_AS(frame.add_metadata("note", "two\nlines"), ParameterError);
  CHECK_THROWS_AS(frame.add_metadata("note", "say \"hi\""), ParameterError);
  CHECK_THROWS_AS(frame.add_metadata("bad key", "1"), ParameterError);

  SECTION("a field of the wrong length") {
    frame.add_scalar("short", ArrayX<double>::Zero(1));
    CHECK_THROWS_AS(frame.validate(), ParameterError);
  }
  SECTION("two fields whose names differ only in case") {
    frame.add_scalar("PSI_8", two);
    CHECK_THROWS_AS(frame.validate(), ParameterError);
  }
  SECTION("a field named like a column the format writes") {
    frame.add_vector("pos", Matrix3X<double>::Zero(3, 2)).add_scalar("x", two);
    CHECK_THROWS_AS(io::extended_xyz_properties(frame), ParameterError);
    CHECK_THROWS_AS(io::lammps_dump_atoms_line(frame), ParameterError);
  }
  SECTION("a box side that is not positive") {
    frame.lengths.z() = 0;
    CHECK_THROWS_AS(frame.validate(), ParameterError);
  }
  SECTION("a negative step") {
    frame.step = -1;
    CHECK_THROWS_AS(frame.validate(), ParameterError);
  }
}

TEST_CASE("Trajectory writer refuses frames that would break a reader", "[trajectory]") {
  const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75};
  for (const char* file : {"mismatch.xyz", "mismatch.dump"}) {
    INFO(file);
    const auto path = scratch(file);
    const TrajectoryFrame first = sample_frame(slab, 0.0, 0);
    TrajectoryWriter writer(path);
    writer.write(first);

    TrajectoryFrame fewer = first;
    fewer.positions.conservativeResize(3, 4);
    fewer.fields.clear();
    CHECK_THROWS_AS(writer.write(fewer), ParameterError);

    TrajectoryFrame other_fields = first;
    other_fields.fields.pop_back();
    CHECK_THROWS_AS(writer.write(other_fields), ParameterError);

    TrajectoryFrame reordered = first;
    std::swap(reordered.fields[0], reordered.fields[1]);
    CHECK_THROWS_AS(writer.write(reordered), ParameterError);

    TrajectoryFrame twice = first;
    twice.metadata.emplace_back("PHASE", "gas");
    CHECK_THROWS_AS(writer.write(twice), ParameterError);  // its own metadata checks still hold
    TrajectoryWriter run_and_frame(scratch(std::string("clash_") + file),
                                   {.metadata = {{"phase", "gas"}}});
    CHECK_THROWS_AS(run_and_frame.write(first), ParameterError);  // "phase" in both

    TrajectoryFrame later = sample_frame(slab, 2.0, 10);
    later.lengths.x() = 41;  // the box may change between frames
    writer.write(later);
    writer.close();
    const auto frames = read_back(path, io::format_from_path(path));
    REQUIRE(frames.size() == 2);  // nothing of a refused frame reached the file
    CHECK(frames[1].step == 10);
    CHECK(same_bits(frames[1].lengths.x(), 41.0));
  }
}

TEST_CASE("Trajectory writer names the path it cannot open or write", "[trajectory]") {
  const std::string missing_dir = (scratch("no_such_dir") / "run.xyz").string();
  try {
    TrajectoryWriter writer(missing_dir);
    FAIL("opened " << missing_dir);
  } catch (const ParameterError& e) {
    CHECK(e.parameter() == "trajectory");
    CHECK_THAT(e.what(), Catch::Contains(missing_dir));
  }
  CHECK_THROWS_AS(TrajectoryWriter("run.txt"), ParameterError);
  CHECK_THROWS_AS(TrajectoryWriter(scratch("meta.xyz"), {.metadata = {{"Lattice", "1"}}}),
                  ParameterError);
  CHECK_THROWS_AS(TrajectoryWriter(scratch("meta.xyz"), {.metadata = {{"a", "1"}, {"A", "2"}}}),
                  ParameterError);

  if (std::filesystem::exists("/dev/full")) {  // every write to it fails: a full disk
    const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75};
    TrajectoryWriter full("/dev/full", {.format = TrajectoryFormat::extended_xyz});
    try {
      for (int i = 0; i < 10000; ++i) full.write(sample_frame(slab, 0.0, i));  // fills the buffer
      full.flush();
      FAIL("a write to /dev/full succeeded");
    } catch (const RuntimeError& e) {
      CHECK_THAT(e.what(), Catch::Contains("/dev/full"));
    }
  }
}

TEST_CASE("Trajectory writer appends after the frames of a resumed run", "[trajectory]") {
  const Slab<> slab{.lx = 40, .ly = 40, .height = 1.75};
  for (const char* file : {"resume.xyz", "resume.lammpstrj"}) {
    INFO(file);
    const auto path = scratch(file);
    const auto format = io::format_from_path(path);
    {
      TrajectoryWriter writer(path);
      writer.write(sample_frame(slab, 0.0, 0));
      writer.write(sample_frame(slab, 1.0, 100));
    }
    {
      TrajectoryWriter writer(path, {.append = true});
      writer.write(sample_frame(slab, 2.0, 200));
      writer.close();
    }
    auto frames = read_back(path, format);
    REQUIRE(frames.size() == 3);
    CHECK(frames[0].step == 0);
    CHECK(frames[1].step == 100);
    CHECK(frames[2].step == 200);
    require_same(frames[2], sample_frame(slab, 2.0, 200), {});

    // The appended frames must match those already there.
    TrajectoryFrame other = sample_frame(slab, 3.0, 300);
    other.fields.pop_back();
    CHECK_THROWS_AS(TrajectoryWriter(path, {.append = true}).write(other), ParameterError);

    // Without `append` the file starts again.
    TrajectoryWriter(path).write(sample_frame(slab, 4.0, 400));
    frames = read_back(path, format);
    REQUIRE(frames.size() == 1);
    CHECK(frames[0].step == 400);

    // A file cut inside a line (a run killed mid-write) is not silently continued.
    std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);
    CHECK_THROWS_AS(TrajectoryWriter(path, {.append = true}), RuntimeError);

    // Appending to a file that does not exist yet just creates it.
    const auto fresh = scratch(std::string("fresh_") + file);
    TrajectoryWriter(fresh, {.append = true}).write(sample_frame(slab, 0.0, 0));
    CHECK(read_back(fresh, format).size() == 1);
  }
}
