#!/usr/bin/python3
"""Two builds of `reldyn bench --json` run alternately (docs/performance.md): PAIRS pairs, each run
pinned to one core, so that the machine's load hits both alike. Prints per pair the fast cycle and
its stages of both builds, then the medians over pairs and new/old ratios.
    bench/compare_builds.py OLD_RELDYN NEW_RELDYN [--old-lib DIR] [--pairs 5] [--cpu 1] [--setup models/dual_lwr4.yaml] [--in-place]
--old-lib: a folder with the old build's shared libraries (put first on LD_LIBRARY_PATH for the
old binary; the build tree's binaries find their libraries through RUNPATH, which it overrides).
Before every run, each build's shared libraries (--old-lib, or BUILD/src/*/lib*.so of a build tree's
BUILD/bin/reldyn) are copied to a new folder put first on LD_LIBRARY_PATH: the same files, loaded
from another copy, ran the cycle up to 15 % slower or faster here, so one placement per build is
not a measurement (performance.md). --in-place runs the libraries where they are.
"""
import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import tempfile


def libraries(reldyn, lib):
    """The shared libraries a build's binary runs with."""
    if lib:
        return glob.glob(os.path.join(lib, "*.so*"))
    build = os.path.dirname(os.path.dirname(os.path.abspath(reldyn)))
    return glob.glob(os.path.join(build, "src", "*", "lib*.so*"))


def run(reldyn, setup, cpu, lib, in_place):
    if in_place:
        return run_with(reldyn, setup, cpu, lib)
    with tempfile.TemporaryDirectory(prefix="reldyn-libs-") as copy:
        files = libraries(reldyn, lib)
        if not files:
            raise SystemExit("compare_builds: no shared libraries found for " + reldyn)
        for f in files:
            shutil.copy2(f, copy)
        return run_with(reldyn, setup, cpu, copy)


def run_with(reldyn, setup, cpu, lib):
    env = dict(os.environ)
    if lib:
        env["LD_LIBRARY_PATH"] = lib
    out = subprocess.run(["taskset", "-c", str(cpu), reldyn, "bench", "--json", setup], check=True,
                         capture_output=True, text=True, env=env).stdout
    result = json.loads(out)
    values = {"cycle " + k: v for k, v in result["cycle_ns"].items()}
    values.update({"stage " + k: v for k, v in result["stages_ns"].items()})
    values["allocations per cycle"] = result["allocations_per_cycle"]
    return values


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--old-lib", default="")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--cpu", type=int, default=1)
    ap.add_argument("--setup", default="models/dual_lwr4.yaml")
    ap.add_argument("--in-place", action="store_true")
    args = ap.parse_args()
    old, new = [], []
    for i in range(args.pairs):
        old.append(run(args.old, args.setup, args.cpu, args.old_lib, args.in_place))
        new.append(run(args.new, args.setup, args.cpu, "", args.in_place))
        print("pair %d: cycle reldyn old %.0f ns, new %.0f ns" % (i + 1, old[-1]["cycle reldyn"], new[-1]["cycle reldyn"]))
    print("\nmedian of %d pairs (ns)                  old        new    new/old" % args.pairs)
    for key in new[0]:
        if key not in old[0]:
            print("  %-36s %9s %10.0f" % (key, "-", statistics.median(r[key] for r in new)))
            continue
        o = statistics.median(r[key] for r in old)
        n = statistics.median(r[key] for r in new)
        print("  %-36s %9.0f %10.0f %9s" % (key, o, n, "%.3f" % (n / o) if o else "-"))
    ratios = [n["cycle reldyn"] / o["cycle reldyn"] for o, n in zip(old, new)]
    print("\nper-pair new/old of the fast cycle: " + " ".join("%.3f" % r for r in ratios))
    for backend in ("mujoco", "kdl"):
        speedups = [r["cycle " + backend] / r["cycle reldyn"] for r in new]
        print("new build, %s cycle / fast cycle per run: %s (median %.2fx)" %
              (backend, " ".join("%.2f" % s for s in speedups), statistics.median(speedups)))


if __name__ == "__main__":
    main()
