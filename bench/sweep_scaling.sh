#!/usr/bin/env bash
# How `reldyn sweep` scales with --jobs: the same sweep with --jobs 1 and then --jobs N, ROUNDS
# times interleaved in one run of this script; wall-clock times, the speedup of each round and
# their median, the machine's load average before and after each run, and a check that every
# run gave the same result for every case (docs/performance.md).
# Usage: bench/sweep_scaling.sh [SWEEP.yaml] [N] [ROUNDS]
#        (default scenarios/robustness.yaml, N = nproc, ROUNDS = 1)
# Environment: RELDYN (default build/bin/reldyn). The machine is shared: measure when it is quiet.
set -euo pipefail
sweep=${1:-scenarios/robustness.yaml}
jobs=${2:-$(nproc)}
rounds=${3:-1}
reldyn=${RELDYN:-build/bin/reldyn}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

load() { cut -d' ' -f1-3 /proc/loadavg; }
run() {  # run NAME JOBS: one sweep into $work/NAME; prints its wall-clock seconds
  local start
  start=$(date +%s%N)
  "$reldyn" sweep "$sweep" --out "$work/$1" --jobs "$2" --no-plots > "$work/$1.log"
  awk -v ns=$(($(date +%s%N) - start)) 'BEGIN { printf "%.1f", ns / 1e9 }'
}

echo "sweep_scaling: $sweep, --jobs 1 vs --jobs $jobs, $rounds round(s), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"
ratios=()
for round in $(seq "$rounds"); do
  before=$(load)
  t1=$(run "r${round}_jobs1" 1)
  middle=$(load)
  tn=$(run "r${round}_jobs$jobs" "$jobs")
  ratio=$(awk -v a="$t1" -v b="$tn" 'BEGIN { printf "%.2f", a / b }')
  ratios+=("$ratio")
  printf "round %d: --jobs 1 %6.1f s (load before %s), --jobs %d %6.1f s (load before %s, after %s): %sx\n" \
    "$round" "$t1" "$before" "$jobs" "$tn" "$middle" "$(load)" "$ratio"
done
echo "speedup (median of rounds): $(printf '%s\n' "${ratios[@]}" | sort -n | awk '{ r[NR] = $1 } END { print (NR % 2) ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2 }')x"
/usr/bin/python3 - "$work"/*/sweep.json <<'PY'
import json, sys
runs = [[{k: v for k, v in c.items() if k != "realtime_factor"} for c in json.load(open(p))["cases"]] for p in sys.argv[1:]]
same = all(r == runs[0] for r in runs)
print("identical cases in all %d runs: %s" % (len(runs), "yes, %d cases" % len(runs[0]) if same else "NO"))
sys.exit(not same)
PY
