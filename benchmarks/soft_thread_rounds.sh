#!/usr/bin/env bash
# soft_thread_rounds.sh -- what a second thread gains the soft-sphere engine, round by round
#
# Runs BM_TimeStepped_Step<Paper> (the paper's vibrated layer, N = 2000, no probe) on one and
# two threads, and BM_TimeStepped_StepBySpeed<Paper> on two threads with bands sized by their
# speeds (ThreadShares::by_speed), interleaved, three repetitions each, and prints per round
# the medians in M particle-steps/s, the two-thread ratios to one thread and thread 0's share
# of the spheres by speed. On a shared virtual machine the second core's speed comes and goes
# within minutes, so only runs of one round are compared with each other.
#
# Usage: benchmarks/soft_thread_rounds.sh [ROUNDS] [BENCHMARK]
#   ROUNDS     rounds to run (default 12)
#   BENCHMARK  the soft_sphere_benchmark binary (default build/release/benchmarks/...)
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds="${1:-12}"
bench="${2:-$repo_root/build/release/benchmarks/soft_sphere_benchmark}"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "soft_thread_rounds.sh: error: ROUNDS must be a positive integer, got '$rounds'" >&2; exit 2; }
[[ -x "$bench" ]] || { echo "soft_thread_rounds.sh: error: no benchmark binary at '$bench'" >&2; exit 2; }
for round in $(seq "$rounds"); do
  OMP_WAIT_POLICY=ACTIVE "$bench" --benchmark_filter='BM_TimeStepped_Step(BySpeed)?<Paper>' \
    --benchmark_repetitions=3 --benchmark_enable_random_interleaving=true \
    --benchmark_min_time=0.5 --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c '
import json, sys
medians, share = {}, 0.0
for b in json.load(sys.stdin)["benchmarks"]:
    if b.get("aggregate_name") == "median":
        name, threads = b["run_name"].split("/")[:2]
        key = threads + ("s" if "BySpeed" in name else "")
        medians[key] = b["items_per_second"] / 1e6
        if "BySpeed" in name:
            share = b["first_share"]
print("round %s (%s): one thread %.1f, two %.1f, two by speed %.1f M particle-steps/s; "
      "ratios %.2f, by speed %.2f (thread 0 has %.2f of the spheres)"
      % (sys.argv[1], sys.argv[2], medians["1"], medians["2"], medians["2s"],
         medians["2"] / medians["1"], medians["2s"] / medians["1"], share))
' "$round" "$(date +%T)"
done
