#!/bin/bash
# Browser test of the replay viewer on synthetic runs, without the C++ side:
#   1. installs web/'s npm packages if missing (npm ci) and builds the viewer if dist is missing
#      or older than its sources (npm run build);
#   2. makes two fixtures with tests/replay/make_fixture.py (a completed run and a diverged one),
#      copies web/replay/dist/replay.html and replay.js beside each, and runs
#      tests/replay/replay_browser_test.mjs on each;
#   3. checks that the test itself catches faults: a tip 2 mm away from where it is drawn, and a
#      replay_data.js that sets no data, must both fail.
# Prints one line per case and "replay: N passed, M failed"; exits non-zero on any failure.
# Environment: PYTHON (default /usr/bin/python3, needs numpy), NODE (node), CHROMIUM
# (/usr/bin/chromium), KEEP=1 keeps the work folder (screenshots in it).
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
web=$root/web
py=${PYTHON:-/usr/bin/python3}
node=${NODE:-node}
work=$(mktemp -d "${TMPDIR:-/tmp}/reldyn-replay-test.XXXXXX")
if [ "${KEEP:-0}" = 1 ]; then
  echo "replay: work folder $work (kept)"
else
  trap 'rm -rf "$work"' EXIT
fi

die() { echo "replay: FAIL: $*"; echo "replay: 0 passed, 1 failed"; exit 1; }

# --- 1. the viewer
if [ ! -d "$web/node_modules/puppeteer-core" ] || [ ! -d "$web/node_modules/three" ] || [ ! -d "$web/node_modules/esbuild" ]; then
  (cd "$web" && npm ci --no-audit --no-fund >"$work/npm-ci.log" 2>&1) || { tail -5 "$work/npm-ci.log"; die "npm ci in web/ failed"; }
fi
dist=$web/replay/dist
if [ ! -f "$dist/replay.js" ] || [ ! -f "$dist/replay.html" ] \
   || [ -n "$(find "$web/replay/src" "$web/replay/replay.html" "$web/replay/build.mjs" "$web/package-lock.json" -newer "$dist/replay.js" 2>/dev/null | head -1)" ]; then
  (cd "$web" && npm run build >"$work/build.log" 2>&1) || { cat "$work/build.log"; die "npm run build in web/ failed"; }
fi

pass=0
fail=0
run_case() { # name, expect (pass|fail), pattern the failure must match, harness args...
  local name=$1 expect=$2 pattern=$3
  shift 3
  local out rc
  out=$(timeout 300 "$node" "$here/replay_browser_test.mjs" "$@" 2>&1)
  rc=$?
  if [ "$expect" = pass ] && [ $rc -eq 0 ]; then
    pass=$((pass + 1)); echo "replay: ok   $name: $out"
  elif [ "$expect" = fail ] && [ $rc -eq 1 ] && printf '%s' "$out" | grep -q -- "$pattern"; then
    pass=$((pass + 1)); echo "replay: ok   $name (fails as it must): $out"
  else
    fail=$((fail + 1)); echo "replay: FAIL $name (exit $rc, expected to $expect): $out"
  fi
}

# --- 2. fixtures
for status in ok diverged; do
  dir=$work/$status
  "$py" "$here/make_fixture.py" --out "$dir" --status "$status" >"$work/fixture-$status.log" 2>&1 \
    || { cat "$work/fixture-$status.log"; die "make_fixture.py --status $status failed"; }
  cp "$dist/replay.html" "$dist/replay.js" "$dir/"
  run_case "fixture ($status run, $(du -h "$dir/replay_data.js" | cut -f1) of data)" pass "" "$dir" --expected "$dir/expected.json" --screenshot "$dir/screenshot.png"
done

# --- 3. the test catches faults
ok=$work/ok
a_off=$("$py" -c "import json; e = json.load(open('$ok/expected.json')); p = e['A_tip']; print(f'{p[0] + 0.002},{p[1]},{p[2]}')")
b_tip=$("$py" -c "import json; e = json.load(open('$ok/expected.json')); print(','.join(map(str, e['B_tip'])))")
run_case "a tip 2 mm off" fail "A_tip drawn at" "$ok" --a-tip "$a_off" --b-tip "$b_tip" --t 5
# (the harness refuses a folder without replay_data.js: give it one that sets nothing)
mkdir -p "$work/nodata" && cp "$dist/replay.html" "$dist/replay.js" "$ok/expected.json" "$work/nodata/"
echo "// sets nothing" >"$work/nodata/replay_data.js"
run_case "no replay data" fail "no replay data" "$work/nodata" --expected "$work/nodata/expected.json"

echo "replay: $pass passed, $fail failed"
[ $fail -eq 0 ]
