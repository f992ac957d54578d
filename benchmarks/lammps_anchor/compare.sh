#!/usr/bin/env bash
# compare.sh -- granlayer-soft and LAMMPS gran/hooke side by side on the paper's vibrated layer
#
# Runs, interleaved and repeated: LAMMPS on one core (run_lammps_anchor.sh), granlayer-soft on
# one thread, and granlayer-soft on two threads (with --two-ranks, LAMMPS on two MPI ranks too). Same scene and the same time step: N = 2000,
# L = 44σ, H = 1.75σ, 60 Hz, Γ = 3, the paper's contacts, dt = T/1200 (the deck's), 1200
# warm-up steps and 24000 timed steps. Prints a Markdown table of ns per particle-step of each
# run, then the best of each code and the ratios. The best run is the one least disturbed by
# whatever else the machine does. What a second thread (or rank) gains is also given round by
# round, each from the runs of one round, minutes apart at most: on a shared virtual machine
# the second core's speed can change between rounds.
#
# Usage: benchmarks/lammps_anchor/compare.sh [--repeats R] [--soft PATH] [--model hooke|granular]
#   --repeats R   rounds of the three runs (default 3)
#   --soft PATH   the granlayer-soft binary (default build/release/examples/granlayer-soft)
#   --model M     LAMMPS pair style variant for run_lammps_anchor.sh (default hooke)
#   --two-ranks   also time LAMMPS on two MPI ranks each round
set -euo pipefail

die() { echo "compare.sh: error: $*" >&2; exit 2; }

script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo_root="$(cd "$script_dir/../.." && pwd)"
repeats=3
soft="$repo_root/build/release/examples/granlayer-soft"
model=hooke
two_ranks=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --repeats) [[ $# -ge 2 ]] || die "--repeats needs a value"; repeats="$2"; shift 2 ;;
    --soft) [[ $# -ge 2 ]] || die "--soft needs a value"; soft="$2"; shift 2 ;;
    --model) [[ $# -ge 2 ]] || die "--model needs a value"; model="$2"; shift 2 ;;
    --two-ranks) two_ranks=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (allowed: --repeats, --soft, --model, --two-ranks)" ;;
  esac
done
[[ "$repeats" =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer, got '$repeats'"
[[ -x "$soft" ]] || die "granlayer-soft not found at '$soft' (build it: cmake --workflow --preset test)"

# The deck's step, T/1200 at 60 Hz, as k = t_c/dt with the paper's t_c = π/√(2Y − γ²).
steps_per_contact=$(/usr/bin/python3 -c 'import math; print(math.pi/math.sqrt(2e7-200**2)*60*1200)')
dt=$(/usr/bin/python3 -c 'print(1/60/1200)')
settle=$(/usr/bin/python3 -c "print(1200*$dt)")
timed=$(/usr/bin/python3 -c "print(24000*$dt)")

results=$(mktemp)
trap 'rm -f "$results"' EXIT
for round in $(seq "$repeats"); do
  echo "compare.sh: round $round of $repeats" >&2
  "$script_dir/run_lammps_anchor.sh" --model "$model" | sed "s/^{/{\"round\": $round, /" >>"$results"
  if [[ "$two_ranks" == 1 ]]; then
    "$script_dir/run_lammps_anchor.sh" --model "$model" --ranks 2 |
      sed "s/^{/{\"round\": $round, /" >>"$results"
  fi
  for threads in 1 2; do
    OMP_WAIT_POLICY=ACTIVE "$soft" --steps-per-contact "$steps_per_contact" --settle "$settle" \
      --time "$timed" --sample-every "$timed" --threads "$threads" --json |
      /usr/bin/python3 -c '
import json, sys
run = json.loads(sys.stdin.read())
ns = run["wall_seconds_stepping"] / (run["n"] * run["steps"]) * 1e9
print(json.dumps({"round": int(sys.argv[1]), "code": "granlayer", "threads": run["threads"],
                  "n": run["n"], "steps": run["steps"], "ns_per_particle_step": ns}))' "$round" \
      >>"$results"
  done
done

/usr/bin/python3 - "$results" <<'PY'
import json, sys
runs = [json.loads(line) for line in open(sys.argv[1])]
def label(r):
    if r["code"] == "lammps":
        ranks = r.get("ranks", 1)
        return "LAMMPS gran/%s, %s" % (r["model"], "1 core" if ranks == 1 else "%d ranks" % ranks)
    return "granlayer, %d thread%s" % (r["threads"], "s" if r["threads"] > 1 else "")
print("| run | ns per particle-step |")
print("|---|---|")
for r in runs:
    print("| %s | %.1f |" % (label(r), r["ns_per_particle_step"]))
best = {}
for r in runs:
    key = label(r)
    best[key] = min(best.get(key, float("inf")), r["ns_per_particle_step"])
lammps = [v for k, v in best.items() if k.startswith("LAMMPS") and k.endswith("1 core")][0]
one = best["granlayer, 1 thread"]
two = best.get("granlayer, 2 threads")
print()
print("best of each: " + ", ".join("%s %.1f ns" % kv for kv in best.items()))
print("LAMMPS / granlayer (1 thread): %.2fx" % (lammps / one))
if two:
    print("granlayer 1 thread / 2 threads: %.2fx (best of each)" % (one / two))
# Round by round: the second thread's (rank's) gain from runs minutes apart.
rounds = sorted({r["round"] for r in runs})
for code, one_key, two_key in (("granlayer", "granlayer, 1 thread", "granlayer, 2 threads"),
                               ("LAMMPS", None, None)):
    gains = []
    for n in rounds:
        in_round = {label(r): r["ns_per_particle_step"] for r in runs if r["round"] == n}
        if code == "LAMMPS":
            ones = [v for k, v in in_round.items() if k.startswith("LAMMPS") and k.endswith("1 core")]
            twos = [v for k, v in in_round.items() if k.startswith("LAMMPS") and k.endswith("2 ranks")]
            if ones and twos:
                gains.append(ones[0] / twos[0])
        elif one_key in in_round and two_key in in_round:
            gains.append(in_round[one_key] / in_round[two_key])
    if gains:
        print("%s, second %s, round by round: %s" % (code, "thread" if code == "granlayer" else "rank",
                                                      " ".join("%.2fx" % g for g in gains)))
PY
