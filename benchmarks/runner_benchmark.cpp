// What the runners' services cost a run: granlayer-hard's whole measurement loop (N = 2048,
// ρ = 0.75, elastic, Ψ8 and the pressures sampled once per collision per sphere) with nothing
// else, with the progress line drawn (to /dev/null, twice a second, as on a terminal), and
// with a checkpoint written every 0.5 s. The runners serve all of them between samples only,
// never inside the event loop; the pair with and without shows what that costs. Items are
// measured sphere–sphere collisions.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "hard/hard_scene.hpp"

using namespace granlayer;
using programs::HardScene;
using programs::ProgressMeter;

namespace {

enum Service { nothing = 0, progress_line = 1, checkpoints = 2 };

void BM_HardRunner(benchmark::State& state) {
  const auto service = static_cast<Service>(state.range(0));
  HardScene scene;
  scene.n = 2048;
  scene.density = 0.75;
  scene.equilibrate = 2048;
  scene.collisions = 400000;
  std::FILE* sink = std::fopen("/dev/null", "w");
  const std::filesystem::path checkpoint =
      std::filesystem::temp_directory_path() / "granlayer_runner_benchmark.ckpt";
  std::int64_t collisions = 0;
  double seconds = 0;
  for (auto _ : state) {
    ProgressMeter meter(sink, service == progress_line ? ProgressMeter::Mode::always
                                                       : ProgressMeter::Mode::never,
                        "collisions");
    programs::RunControl control;
    control.progress = &meter;
    if (service == checkpoints) {
      control.checkpoint = checkpoint.string();
      control.schedule = programs::CheckpointSchedule::parse("0.5s", "collisions");
    }
    const programs::HardResults results = programs::run_scene(scene, control);
    collisions += results.process_collisions;
    seconds += results.wall_seconds;
  }
  std::fclose(sink);
  std::filesystem::remove(checkpoint);
  state.SetItemsProcessed(collisions);
  // The measurement loop alone (setup and equilibration excluded).
  state.counters["loop_collisions_per_second"] = seconds > 0 ? double(collisions) / seconds : 0;
}
BENCHMARK(BM_HardRunner)
    ->ArgName("service")
    ->Arg(nothing)
    ->Arg(progress_line)
    ->Arg(checkpoints)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
