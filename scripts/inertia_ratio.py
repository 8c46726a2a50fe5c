#!/usr/bin/env python3
"""Measures how far the paper's relative inertia (eq. 17) is from the exact operational-space
inertia on a setup: eigenvalues of Λ_R⁻¹ Λ_paper over random configurations, from `reldyn terms`.

Usage: /usr/bin/python3 scripts/inertia_ratio.py [--setup models/dual_lwr4.yaml] [--n 200] [--seed 1]
"""
import argparse
import json
import subprocess

import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setup", default="models/dual_lwr4.yaml")
    parser.add_argument("--n", type=int, default=200, help="random configurations")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--cli", default="build/bin/reldyn")
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    limits = 0.9 * np.radians([170, 120, 170, 120, 170, 120, 170] * 2)
    lowest, highest, conditions = [], [], []
    for _ in range(args.n):
        q = rng.uniform(-limits, limits)
        out = json.loads(subprocess.run(
            [args.cli, "terms", args.setup, "--q", ",".join(repr(x) for x in q)],
            check=True, capture_output=True, text=True).stdout)
        exact, paper = np.array(out["Lambda_R"]), np.array(out["Lambda_R_paper"])
        # Generalised eigenvalues of (Λ_paper, Λ_R): real and positive, both matrices being SPD.
        ratio = np.sort(np.linalg.eigvals(np.linalg.solve(exact, paper)).real)
        lowest.append(ratio[0])
        highest.append(ratio[-1])
        conditions.append(np.linalg.cond(exact))
    lowest, highest = np.array(lowest), np.array(highest)
    print(f"{args.n} random configurations of {args.setup} (seed {args.seed})")
    print("eigenvalues of Lambda_R^-1 Lambda_paper:")
    print(f"  smallest: min {lowest.min():.3f}  median {np.median(lowest):.3f}  max {lowest.max():.3f}")
    print(f"  largest:  min {highest.min():.3f}  median {np.median(highest):.3f}  max {highest.max():.3f}")
    print(f"condition number of Lambda_R: median {np.median(conditions):.3g}, max {np.max(conditions):.3g}")


if __name__ == "__main__":
    main()
