#!/usr/bin/env bash
# ab_rounds.sh -- is build B as fast as build A? Alternating rounds on one pinned core.
#
# Each round runs the benchmarks matching FILTER once with binary A and once with binary B
# (the order alternating from round to round, so a slow spell of the machine falls on both
# alike), pinned to one core with taskset, and prints each benchmark's rate in both builds and
# the ratio B/A. At the end it prints, per benchmark, the median of the within-round ratios and
# how many rounds B was faster: the measure of "no regression" (median >= 0.98).
#
# Usage: benchmarks/ab_rounds.sh A B FILTER [ROUNDS] [CORE] [MIN_TIME]
#   A, B      the same benchmark program from the two builds (A the baseline)
#   FILTER    a --benchmark_filter regular expression
#   ROUNDS    rounds (default 8); CORE the core to pin to (default 1); MIN_TIME seconds per
#             benchmark and run (default 0.5)
set -euo pipefail
if (($# < 3)); then
  echo "usage: benchmarks/ab_rounds.sh A B FILTER [ROUNDS] [CORE] [MIN_TIME]" >&2
  exit 2
fi
a="$1" b="$2" filter="$3" rounds="${4:-8}" core="${5:-1}" min_time="${6:-0.5}"
for binary in "$a" "$b"; do
  [[ -x "$binary" ]] || { echo "ab_rounds.sh: error: no benchmark program at '$binary'" >&2; exit 2; }
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "ab_rounds.sh: error: ROUNDS must be a positive integer, got '$rounds'" >&2; exit 2; }
results="$(mktemp)"
trap 'rm -f "$results"' EXIT
rate() {  # binary -> lines "name items_per_second"
  OMP_WAIT_POLICY=PASSIVE taskset -c "$core" "$1" --benchmark_filter="$filter" \
    --benchmark_min_time="$min_time" --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c '
import json, sys
text = sys.stdin.read()
runs = json.loads(text)["benchmarks"] if text.strip() else []
if not runs:
    sys.exit("ab_rounds.sh: error: no benchmark of %s matches the filter" % sys.argv[1])
for b in runs:
    print(b["name"], b["items_per_second"])' "$1"
}
for round in $(seq "$rounds"); do
  if ((round % 2)); then
    first="$(rate "$a")"; second="$(rate "$b")"; rate_a="$first"; rate_b="$second"
  else
    first="$(rate "$b")"; second="$(rate "$a")"; rate_b="$first"; rate_a="$second"
  fi
  paste -d' ' <(echo "$rate_a") <(echo "$rate_b") | while read -r name ra _ rb; do
    echo "$round $name $ra $rb" | tee -a "$results" |
      awk '{printf "round %s %s: A %.4g/s B %.4g/s ratio %.3f\n", $1, $2, $3, $4, $4 / $3}'
  done
done
/usr/bin/python3 - "$results" <<'EOF'
import collections, statistics, sys
ratios = collections.defaultdict(list)
for line in open(sys.argv[1]):
    _, name, a, b = line.split()
    ratios[name].append(float(b) / float(a))
for name, r in ratios.items():
    faster = sum(x > 1 for x in r)
    print("%s: median B/A %.3f over %d rounds (B faster in %d), range %.3f-%.3f"
          % (name, statistics.median(r), len(r), faster, min(r), max(r)))
EOF
