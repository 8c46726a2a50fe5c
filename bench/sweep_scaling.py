#!/usr/bin/python3
"""How `reldyn sweep` scales with --jobs (docs/performance.md): the same sweep with --jobs 1 and then
--jobs N, ROUNDS times interleaved in one run. Prints, per run, the wall-clock time, the load
average before it, and how much of the machine other processes used meanwhile. Then the speedup
of each round, their median, and whether every run gave the same result for every case.

    bench/sweep_scaling.py [--sweep scenarios/robustness.yaml] [--jobs N] [--rounds R] [--reldyn build/bin/reldyn]

The machine is shared: measure when it is quiet, and read the "others" column.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time


def cpu_ticks():
    """(busy, total) clock ticks of all cores since boot, from /proc/stat."""
    fields = [int(v) for v in open("/proc/stat").readline().split()[1:9]]
    idle = fields[3] + fields[4]  # idle + iowait
    return sum(fields) - idle, sum(fields)


def run(reldyn, sweep, out, jobs):
    """One sweep; returns (wall s, load average before, share of all cores other processes used)."""
    load = os.getloadavg()[0]
    busy0, total0 = cpu_ticks()
    own0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    subprocess.run([reldyn, "sweep", sweep, "--out", out, "--jobs", str(jobs), "--no-plots"], check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.monotonic() - start
    busy1, total1 = cpu_ticks()
    own1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    own = (own1.ru_utime + own1.ru_stime) - (own0.ru_utime + own0.ru_stime)
    ticks = os.sysconf("SC_CLK_TCK")
    others = max(0.0, (busy1 - busy0) / ticks - own) / ((total1 - total0) / ticks)
    return wall, load, others


def cases(out):
    with open(os.path.join(out, "sweep.json")) as f:
        return [{k: v for k, v in c.items() if k != "realtime_factor"} for c in json.load(f)["cases"]]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sweep", default="scenarios/robustness.yaml")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--reldyn", default="build/bin/reldyn")
    args = parser.parse_args()
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print("sweep_scaling: %s, --jobs 1 vs --jobs %d, %d round(s), %d cores (%s)"
          % (args.sweep, args.jobs, args.rounds, os.cpu_count(), model))
    print("%-8s %-9s %8s %8s %8s" % ("round", "run", "wall s", "load", "others"))
    speedups, results = [], []
    with tempfile.TemporaryDirectory() as work:
        for r in range(1, args.rounds + 1):
            walls = []
            for jobs in (1, args.jobs):
                out = os.path.join(work, "r%d_jobs%d" % (r, jobs))
                wall, load, others = run(args.reldyn, args.sweep, out, jobs)
                walls.append(wall)
                results.append(cases(out))
                print("%-8d --jobs %-2d %8.1f %8.2f %7.0f%%" % (r, jobs, wall, load, 100 * others), flush=True)
            speedups.append(walls[0] / walls[1])
            print("%-8d speedup  %7.2fx" % (r, speedups[-1]), flush=True)
    same = all(c == results[0] for c in results)
    print("speedup, median of %d round(s): %.2fx" % (len(speedups), statistics.median(speedups)))
    print("identical cases in all %d runs: %s" % (len(results), "yes, %d cases" % len(results[0]) if same else "NO"))
    sys.exit(0 if same else 1)


if __name__ == "__main__":
    main()
