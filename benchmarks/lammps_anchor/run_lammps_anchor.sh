#!/usr/bin/env bash
# run_lammps_anchor.sh -- LAMMPS speed anchor for the vibrated soft-sphere scene
#
# What it measures
#   Wall-clock cost of the LAMMPS reference simulation of the thin vibrated
#   granular layer (2000 soft spheres between two oscillating plates), so that
#   granlayer timings of the same scene can be put next to it. The deck first
#   runs a warm-up (not timed here), then a second, timed `run`; the script
#   reads that second run's "Loop time" from the LAMMPS log and reports
#       ns_per_particle_step = loop_seconds / (n * steps) * 1e9
#   together with LAMMPS's own Pair/Neigh/Comm/Modify/Output/Other shares (%
#   of the loop time, averaged over ranks) as one JSON line on stdout.
#   Everything else (progress, paths, errors) goes to stderr.
#
# Where the inputs come from
#   The deck (in.vibrated_layer) and the start-state generator (gen_init.py)
#   are not part of this repository. They are copied from
#   $GRANLAYER_LAMMPS_DECK_DIR, which defaults to <repo root>/../shared/anchors/lammps
#   (repo root = two directories above this script). The start state is made
#   fresh in the work dir with `/usr/bin/python3 gen_init.py --out data.init`
#   (plus --seed if given).
#
# Requirements
#   A LAMMPS binary with the GRANULAR package (Debian: `apt-get install lammps`,
#   binary /usr/bin/lmp). Override with GRANLAYER_LAMMPS_BIN=/path/to/lmp.
#   For --ranks > 1: mpirun (Open MPI); --allow-run-as-root is added when run as root.
#
# Usage
#   benchmarks/lammps_anchor/run_lammps_anchor.sh [options]
#     --steps N     timed steps (second run)        default 24000
#     --warmup N    warm-up steps (first run)        default 1200
#     --model M     hooke | granular                 default hooke
#     --ranks R     MPI ranks; 1 = plain binary,     default 1
#                   R > 1 = mpirun -np R
#     --workdir D   where deck, data and log go      default: new mktemp dir
#                   (a mktemp dir is deleted at exit unless --keep is given)
#     --seed S      seed passed to gen_init.py       default: gen_init.py's own
#     --keep        keep the mktemp work dir
#     -h, --help    show this header
#   Options take their value either as "--opt value" or "--opt=value".
#
# Examples
#   benchmarks/lammps_anchor/run_lammps_anchor.sh
#   benchmarks/lammps_anchor/run_lammps_anchor.sh --model granular
#   benchmarks/lammps_anchor/run_lammps_anchor.sh --ranks 2 --workdir /tmp/la2
#
# Output (one line), e.g.
#   {"code":"lammps","model":"hooke","ranks":1,"n":2000,"steps":24000,
#    "loop_seconds":...,"ns_per_particle_step":...,"pair_percent":...,...}
set -euo pipefail

die() { echo "run_lammps_anchor.sh: error: $*" >&2; exit 2; }
usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }

script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo_root="$(cd "$script_dir/../.." && pwd)"
deck_dir="${GRANLAYER_LAMMPS_DECK_DIR:-$repo_root/../shared/anchors/lammps}"

steps=24000
warmup=1200
model=hooke
ranks=1
workdir=""
seed=""
keep=0

need_value() { # $1 option name, $2 number of remaining args
  [[ $2 -ge 2 ]] || die "option '$1' needs a value"
}
while [[ $# -gt 0 ]]; do
  opt="$1"
  val=""
  has_inline=0
  if [[ "$opt" == --*=* ]]; then
    val="${opt#*=}"; opt="${opt%%=*}"; has_inline=1
  fi
  case "$opt" in
    --steps|--warmup|--model|--ranks|--workdir|--seed)
      if [[ $has_inline -eq 0 ]]; then need_value "$opt" $#; val="$2"; shift; fi
      case "$opt" in
        --steps)   steps="$val" ;;
        --warmup)  warmup="$val" ;;
        --model)   model="$val" ;;
        --ranks)   ranks="$val" ;;
        --workdir) workdir="$val" ;;
        --seed)    seed="$val" ;;
      esac ;;
    --keep)
      [[ $has_inline -eq 0 ]] || die "option '--keep' takes no value"
      keep=1 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
  shift
done

[[ "$steps"  =~ ^[1-9][0-9]*$ ]] || die "--steps must be a positive integer, got '$steps'"
[[ "$warmup" =~ ^[0-9]+$ ]]      || die "--warmup must be a non-negative integer, got '$warmup'"
[[ "$ranks"  =~ ^[1-9][0-9]*$ ]] || die "--ranks must be a positive integer, got '$ranks'"
[[ -z "$seed" || "$seed" =~ ^[0-9]+$ ]] || die "--seed must be a non-negative integer, got '$seed'"
case "$model" in hooke|granular) ;; *) die "--model must be 'hooke' or 'granular', got '$model'" ;; esac

[[ -d "$deck_dir" ]] && deck_dir="$(cd "$deck_dir" && pwd)"
[[ -f "$deck_dir/in.vibrated_layer" ]] || die "deck not found: $deck_dir/in.vibrated_layer (set GRANLAYER_LAMMPS_DECK_DIR)"
[[ -f "$deck_dir/gen_init.py" ]]       || die "generator not found: $deck_dir/gen_init.py (set GRANLAYER_LAMMPS_DECK_DIR)"
[[ -x /usr/bin/python3 ]]              || die "/usr/bin/python3 not found"

# LAMMPS binary: explicit override, else the first of the usual names on PATH.
lmp_bin="${GRANLAYER_LAMMPS_BIN:-}"
if [[ -z "$lmp_bin" ]]; then
  for cand in lmp lmp_serial lmp_mpi lmp_stable; do
    if command -v "$cand" >/dev/null 2>&1; then lmp_bin="$(command -v "$cand")"; break; fi
  done
fi
[[ -n "$lmp_bin" && -x "$lmp_bin" ]] || die "no LAMMPS binary found (install Debian package 'lammps' or set GRANLAYER_LAMMPS_BIN)"

launcher=()
if [[ "$ranks" -gt 1 ]]; then
  command -v mpirun >/dev/null 2>&1 || die "--ranks $ranks needs mpirun, which is not on PATH"
  launcher=(mpirun -np "$ranks")
  if [[ "$(id -u)" -eq 0 ]] && mpirun --version 2>/dev/null | grep -q "Open MPI"; then
    launcher+=(--allow-run-as-root)
  fi
fi

if [[ -z "$workdir" ]]; then
  workdir="$(mktemp -d "${TMPDIR:-/tmp}/lammps_anchor.XXXXXX")"
  if [[ $keep -eq 0 ]]; then trap 'rm -rf "$workdir"' EXIT; fi
else
  mkdir -p "$workdir"
fi
workdir="$(cd "$workdir" && pwd)"
echo "run_lammps_anchor.sh: deck dir $deck_dir" >&2
echo "run_lammps_anchor.sh: work dir $workdir" >&2

cp "$deck_dir/in.vibrated_layer" "$deck_dir/gen_init.py" "$workdir/"
cd "$workdir"

gen_args=(--out data.init)
[[ -n "$seed" ]] && gen_args+=(--seed "$seed")
/usr/bin/python3 gen_init.py "${gen_args[@]}" 2> gen_init.err || {
  cat gen_init.err >&2; die "gen_init.py failed"; }

cmd=("${launcher[@]}" "$lmp_bin" -in in.vibrated_layer -log log.lammps -screen none
     -var model "$model" -var data data.init -var nwarm "$warmup" -var nrun "$steps")
echo "run_lammps_anchor.sh: running: ${cmd[*]}" >&2
export OMP_NUM_THREADS=1
"${cmd[@]}" > lammps.stdout 2>&1 || {
  tail -n 20 lammps.stdout log.lammps >&2 2>/dev/null || true
  die "LAMMPS exited with an error (log: $workdir/log.lammps)"; }

# Parse the second "Loop time" block (the timed run) and print the JSON line.
/usr/bin/python3 - "$model" "$ranks" "$steps" "$warmup" log.lammps <<'PY'
import json, re, sys
model, ranks, steps, warmup, logf = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
text = open(logf).read().splitlines()
version = text[0].strip() if text and text[0].startswith("LAMMPS") else None
loops = [i for i, l in enumerate(text) if l.startswith("Loop time of")]
if len(loops) < 2:
    sys.exit(f"run_lammps_anchor.sh: error: expected 2 'Loop time' lines in {logf}, found {len(loops)}")
i0 = loops[1]
m = re.match(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", text[i0])
if not m:
    sys.exit(f"run_lammps_anchor.sh: error: cannot parse: {text[i0]}")
loop, procs, nsteps, n = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
if nsteps != steps or procs != ranks:
    sys.exit(f"run_lammps_anchor.sh: error: log says {procs} procs / {nsteps} steps, expected {ranks} / {steps}")
out = {"code": "lammps", "model": model, "ranks": ranks, "n": n, "steps": steps,
       "loop_seconds": loop, "ns_per_particle_step": round(loop / (n * steps) * 1e9, 3)}
for l in text[i0 + 1:i0 + 20]:
    mm = re.match(r"(Pair|Bond|Kspace|Neigh|Comm|Output|Modify|Other)\s*\|.*\|\s*([0-9.]+)\s*$", l)
    if mm:
        out[mm.group(1).lower() + "_percent"] = float(mm.group(2))
out["warmup_steps"] = warmup
out["lammps_version"] = version
print(json.dumps(out, separators=(",", ":")))
PY
