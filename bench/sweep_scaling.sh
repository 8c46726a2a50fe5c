#!/usr/bin/env bash
# How `reldyn sweep` scales with --jobs: the same sweep run with --jobs 1 and then --jobs N in one
# run of this script, wall-clock times, the speedup, the machine's load before and after, and a
# check that both runs gave the same result for every case (docs/performance.md).
# Usage: bench/sweep_scaling.sh [SWEEP.yaml] [N]   (default scenarios/robustness.yaml, N = nproc)
# Environment: RELDYN (default build/bin/reldyn). Measure on a quiet machine: the load is printed.
set -euo pipefail
sweep=${1:-scenarios/robustness.yaml}
jobs=${2:-$(nproc)}
reldyn=${RELDYN:-build/bin/reldyn}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

load() { cut -d' ' -f1-3 /proc/loadavg; }
seconds() {  # wall-clock seconds of one sweep with --jobs $1 into $work/jobs$1
  local start
  start=$(date +%s%N)
  "$reldyn" sweep "$sweep" --out "$work/jobs$1" --jobs "$1" --no-plots > "$work/jobs$1.log"
  awk -v ns=$(($(date +%s%N) - start)) 'BEGIN { printf "%.1f", ns / 1e9 }'
}

echo "sweep_scaling: $sweep on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"
echo "load average before: $(load)"
t1=$(seconds 1)
tn=$(seconds "$jobs")
echo "load average after:  $(load)"
printf -- "--jobs 1:  %7.1f s\n--jobs %d:  %7.1f s\n" "$t1" "$jobs" "$tn"
awk -v a="$t1" -v b="$tn" 'BEGIN { printf "speedup:   %7.2fx\n", a / b }'
/usr/bin/python3 - "$work/jobs1/sweep.json" "$work/jobs$jobs/sweep.json" <<'PY'
import json, sys
a, b = ([{k: v for k, v in c.items() if k != "realtime_factor"} for c in json.load(open(p))["cases"]] for p in sys.argv[1:])
print("identical cases:  ", "yes, all %d" % len(a) if a == b else "NO")
sys.exit(a != b)
PY
