#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds examples/ against it as an outside
# project, and runs the installed CLI, the example and (if built) the installed Python module,
# all from outside the build tree. Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
cmake -S "$source/examples" -B "$work/examples" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/examples" -j2 > /dev/null

cd "$source"  # the examples' setup paths are relative to the repository root
"$prefix/bin/reldyn" terms models/lwr4_ur5.yaml --q 0.3,0.5,-0.2,-1.2,0.4,0.8,0.1,0.2,-1.2,1.5,-0.8,-1.4,0.3 > /dev/null
"$work/examples/terms_and_torques" models/dual_lwr4.yaml > /dev/null
"$work/examples/terms_and_torques" models/lwr4_ur5.yaml | grep -q "7 + 6 joints"

package=$(find "$prefix" -type d -name reldyn -path '*-packages*' | head -n 1)
if [ -n "$package" ]; then
  export PYTHONPATH=$(dirname "$package")
  /usr/bin/python3 examples/python/terms_and_torques.py models/lwr4_ur5.yaml > /dev/null
  /usr/bin/python3 -c "import reldyn, reldyn.sweep; assert reldyn.Sweep('scenarios/robustness.yaml').cases"
  /usr/bin/python3 -m reldyn.sweep --help | grep -q -- --scheduler
fi
# The install stands alone: the installed CLI runs a scenario from share/reldyn and writes
# metrics, plots, renders and its replay with the source and build trees out of reach (hidden under empty
# folders in a mount namespace of its own, where the system allows one; else from a copy of the
# prefix, relocated).
standalone() {
  local p=$1 out=$2
  cd /
  "$p/bin/reldyn" sim "$p/share/reldyn/scenarios/chain_cleaning.yaml" --out "$out" --run default_125hz_none \
    --duration 4 --snapshots 1 > "$out.log" 2>&1 || { cat "$out.log"; return 1; }
  grep -q '"force_mean_N"' "$out/metrics.json"
  ls "$out"/plots/*.png > /dev/null
  ls "$out"/render/*.png > /dev/null
  if [ "$expect_replay" = 1 ]; then ls "$out"/replay.html "$out"/replay.js "$out"/replay_default_125hz_none_data.js > /dev/null; fi
  if grep -q "warning" "$out.log"; then cat "$out.log"; return 1; fi
}
export -f standalone
# A build with the replay's viewer installs it: the stand-alone run writes its replay.
expect_replay=0
if [ -f "$build/share/reldyn/replay/replay.js" ]; then expect_replay=1; fi
export expect_replay
if unshare -m --propagation private true 2> /dev/null; then
  unshare -m --propagation private bash -c "mount -t tmpfs none '$(cd "$build" && pwd)' && mount -t tmpfs none '$source' &&
    test ! -e '$source/CMakeLists.txt' && standalone '$prefix' '$work/standalone'"
  where="source and build trees hidden"
else
  cp -a "$prefix" "$work/moved"
  standalone "$work/moved" "$work/standalone"
  where="relocated prefix"
fi
echo "install_and_examples: ok ($prefix; stand-alone sim run with the $where)"
