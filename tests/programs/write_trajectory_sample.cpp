// Writes a small known trajectory, two frames of four spheres in a slab, for
// read_trajectory_ase.py to read with ASE. Every value is either a literal or exact in binary
// (sums and products of multiples of 1/16), so the script can recompute it to the last bit.
//
// usage: granlayer_trajectory_sample FILE   (FILE.xyz, FILE.extxyz, FILE.dump or FILE.lammpstrj)

#include <cstdio>
#include <exception>
#include <string>

#include "granlayer/core/config.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/io/trajectory.hpp"

int main(int argc, char** argv) {
  using namespace granlayer;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FILE\n", argv[0]);
    return 2;
  }
  try {
    const Slab<> slab{.lx = 40, .ly = 30, .height = 1.75};
    const std::string version = std::to_string(GRANLAYER_VERSION_MAJOR) + "." +
                                std::to_string(GRANLAYER_VERSION_MINOR) + "." +
                                std::to_string(GRANLAYER_VERSION_PATCH);
    io::TrajectoryWriter out(
        argv[1],
        {.metadata = {{"seed", "42"}, {"scene", "slab L=40 H=1.75"}, {"version", version}}});
    const Index n = 4;
    for (int f = 0; f < 2; ++f) {
      Matrix3X<double> r(3, n);
      Matrix3X<double> v(3, n);
      ArrayX<double> psi8(n);
      ArrayX<int> cell(n);
      for (Index i = 0; i < n; ++i) {
        const double x = double(i);
        r.col(i) << 0.5 + 9.25 * x + f, 1.25 + 7.5 * x, 0.5 + 0.25 * x;
        v.col(i) << 0.125 * (x - 1), i == 0 ? -0.0 : 0.5 * x, f == 0 ? 0.1 : 1.0 / 3.0;
        psi8[i] = 0.0625 * x;
        cell[i] = int(3 * i - 1);
      }
      io::TrajectoryFrame frame{.time = 2.5 * f + 0.1, .step = 1000 * f, .positions = r};
      frame.set_box(slab)
          .add_vector("velocity", v)
          .add_scalar("psi8", psi8)
          .add_integer("cell", cell);
      out.write(frame);
    }
    out.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
