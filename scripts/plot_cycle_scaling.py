#!/usr/bin/python3
"""How the control cycle's cost grows with the joints per arm (docs/performance.md, "How cost
grows"): `reldyn bench --json` on two synthetic N-joint arms (scripts/synthetic_arm.py) for every N,
ROUNDS rounds with the N interleaved, each run pinned to one core. Plots the medians over rounds of
the control cycle and of both arms' terms, for the fast and the KDL backends.

    /usr/bin/python3 scripts/plot_cycle_scaling.py [--joints 6 7 8 9 10 11 12] [--rounds 3]
        [--reldyn build/bin/reldyn] [--cpu 1] [--out docs/figures/cycle_scaling.png]

Writes the PNG and, next to it, the measured numbers (same name, .json); prints a table.
Debian's python3 + numpy + matplotlib only.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import synthetic_arm  # noqa: E402

# series key: (label, where in the bench's JSON)
SERIES = {
    "cycle_fast": ("control cycle, fast backend", ("cycle_ns", "reldyn")),
    "cycle_kdl": ("control cycle, KDL backend", ("cycle_ns", "kdl")),
    "arm_terms_fast": ("both arms' terms, fast backend", ("stages_ns", "arm_terms_fast_both_arms")),
    "arm_terms_kdl": ("both arms' terms, KDL backend", ("stages_ns", "arm_terms_kdl_both_arms")),
    "relative_model": ("relative kinematics + operational space", None),
}


def bench(reldyn, setup, cpu):
    cmd = ["taskset", "-c", str(cpu), reldyn, "bench", "--json", setup]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def value(result, key):
    where = SERIES[key][1]
    if where is None:  # the relative model's two stages
        stages = result["stages_ns"]
        return stages["relative_kinematics"] + stages["operational_space"]
    return result[where[0]][where[1]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--joints", type=int, nargs="+", default=list(range(6, 13)))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reldyn", default="build/bin/reldyn")
    ap.add_argument("--cpu", type=int, default=1)
    ap.add_argument("--out", default="docs/figures/cycle_scaling.png")
    args = ap.parse_args()
    if args.rounds < 1 or min(args.joints) < 2:
        sys.exit("plot_cycle_scaling.py: error: rounds must be >= 1 and joints >= 2")

    samples = {n: {k: [] for k in SERIES} for n in args.joints}
    with tempfile.TemporaryDirectory() as models:
        synthetic_arm.main(["synthetic_arm.py", models] + [str(n) for n in args.joints])
        for r in range(args.rounds):
            for n in args.joints:
                result = bench(args.reldyn, os.path.join(models, "dual_arm_%d.yaml" % n), args.cpu)
                for k in SERIES:
                    samples[n][k].append(value(result, k))
                print("round %d, %2d joints per arm: cycle %.0f ns (KDL %.0f ns)" %
                      (r + 1, n, samples[n]["cycle_fast"][-1], samples[n]["cycle_kdl"][-1]), file=sys.stderr)
    medians = {n: {k: statistics.median(v) for k, v in samples[n].items()} for n in args.joints}

    print("median of %d round(s), ns; joints per arm:" % args.rounds)
    print("%-42s" % "" + "".join("%9d" % n for n in args.joints))
    for k, (label, _) in SERIES.items():
        print("%-42s" % label + "".join("%9.0f" % medians[n][k] for n in args.joints))

    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(os.path.splitext(args.out)[0] + ".json", "w") as fh:
        json.dump({"command": " ".join(sys.argv), "rounds": args.rounds, "cpu": args.cpu,
                   "median_ns": {str(n): medians[n] for n in args.joints},
                   "samples_ns": {str(n): samples[n] for n in args.joints}}, fh, indent=1)

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    styles = {"cycle_fast": "o-", "arm_terms_fast": "s--", "relative_model": "^:",
              "cycle_kdl": "o-", "arm_terms_kdl": "s--"}
    for axis, keys, title in ((left, ("cycle_fast", "arm_terms_fast", "relative_model"), "fast backend"),
                              (right, ("cycle_kdl", "arm_terms_kdl"), "KDL backend")):
        for k in keys:
            axis.plot(args.joints, [medians[n][k] / 1000.0 for n in args.joints], styles[k], label=SERIES[k][0])
        axis.set_title(title)
        axis.set_xlabel("joints per arm")
        axis.set_ylabel("µs per call (median)")
        axis.set_xticks(args.joints)
        axis.set_ylim(bottom=0)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    fig.suptitle("reldyn bench on two synthetic N-joint arms (scripts/synthetic_arm.py), one core")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
