#!/usr/bin/python3
"""Summary plot of a `reldyn sweep` output directory (Debian's python3 + numpy + matplotlib only).

    scripts/plot_sweep.py DIR

Reads DIR/sweep.json and writes DIR/sweep.png: per case (sorted as run), the contact fraction
against the target, the RMS force error and the largest applied torque / limit, coloured by
control rate, diverged cases marked.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(out):
    with open(os.path.join(out, "sweep.json")) as f:
        sweep = json.load(f)
    cases = sweep["cases"]
    x = np.arange(len(cases))
    rate = np.array([c["rate_hz"] for c in cases])
    colours = np.where(rate > 500, "tab:blue", "tab:orange")
    diverged = np.array([c["diverged"] for c in cases])
    panels = [("contact_fraction", "contact fraction", sweep.get("min_contact_fraction")),
              ("force_rms_error_N", "RMS force error (N)", None),
              ("max_torque_ratio", "max |τ| / limit", 1.0)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(8, 0.16 * len(cases)), 8), sharex=True)
    for ax, (key, label, line) in zip(axes, panels):
        y = np.array([c[key] for c in cases], dtype=float)
        ax.bar(x, y, color=colours)
        if diverged.any():
            ax.plot(x[diverged], y[diverged], "kx", label="diverged")
        if line is not None:
            ax.axhline(line, color="r", lw=0.8, ls="--")
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylim(min(0.9, min(c["contact_fraction"] for c in cases) - 0.02), 1.005)
    axes[0].set_title("%s: %d cases (blue 1 kHz, orange 125 Hz), %s" % (
        sweep["sweep"], len(cases), os.path.basename(sweep["scenario_file"])))
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels([c["name"] for c in cases], rotation=90, fontsize=5)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep.png"), dpi=130)
    print("plot:    %s" % os.path.join(out, "sweep.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sweep.py DIR")
    main(sys.argv[1])
