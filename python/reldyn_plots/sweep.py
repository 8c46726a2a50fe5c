#!/usr/bin/python3
"""Plots of a sweep's results folder (`reldyn sweep`, `python3 -m reldyn.sweep`; Debian's
python3 + numpy + matplotlib only).

    /usr/bin/python3 -m reldyn_plots.sweep DIR [--metric KEY ...]

Reads DIR/sweep.json and writes
  DIR/sweep.png   per case (in case order): contact fraction against the target, RMS force error
                  and largest applied torque / limit, coloured by control rate; diverged and
                  failed cases marked
  DIR/plots/heatmap_<metric>__<axis>__<axis>.png
                  for every pair of grid axes with more than one value, the metric over that pair,
                  aggregated over the other axes: worst case (left) and mean (right) on one colour
                  scale; for `diverged`, the share of diverged cases. Failed cases (no metrics) and
                  cases without a value (null: a diverged case's errors) are left out and counted
                  in the cell.
--metric: any numeric or boolean key of the cases (default: contact_fraction, force_rms_error_N,
diverged).
"""
import argparse
import itertools
import json
import os
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# key: (label, unit, display scale, which way is worse). Booleans are shown as the share of cases.
METRICS = {
    "contact_fraction": ("contact fraction", "%", 100.0, "min"),
    "force_rms_error_N": ("RMS force error", "N", 1.0, "max"),
    "force_mean_N": ("mean force", "N", 1.0, "min"),
    "position_rms_error_m": ("relative position RMS error", "mm", 1000.0, "max"),
    "orientation_rms_error_rad": ("relative orientation RMS error", "rad", 1.0, "max"),
    "max_torque_ratio": ("largest applied |τ| / limit", "", 1.0, "max"),
    "diverged": ("diverged", "% of cases", 100.0, "max"),
    "meets_target": ("meeting the target", "% of cases", 100.0, "min"),
}
DEFAULT_METRICS = ["contact_fraction", "force_rms_error_N", "diverged"]


def metric_info(key, cases):
    if key in METRICS:
        return METRICS[key]
    values = [c[key] for c in cases if key in c]
    if not values or not all(isinstance(v, (bool, int, float)) or v is None for v in values):
        raise SystemExit("reldyn_plots.sweep: '%s' is not a numeric key of the cases" % key)
    return (key, "", 1.0, "max")


def value(case, key):
    v = case.get(key)
    return np.nan if v is None else float(v)


def summary_plot(sweep, out):
    cases = sweep["cases"]
    x = np.arange(len(cases))
    rate = np.array([c["rate_hz"] for c in cases])
    colours = np.where(rate > 500, "tab:blue", "tab:orange")
    failed = np.array([c["failed"] for c in cases])
    diverged = np.array([bool(c.get("diverged")) for c in cases])
    panels = [("contact_fraction", "contact fraction", sweep.get("min_contact_fraction")),
              ("force_rms_error_N", "RMS force error (N)", None),
              ("max_torque_ratio", "max |τ| / limit", 1.0)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(8, 0.16 * len(cases)), 8), sharex=True)
    for ax, (key, label, line) in zip(axes, panels):
        y = np.array([value(c, key) for c in cases])
        ax.bar(x, np.nan_to_num(y), color=colours)
        if diverged.any():
            ax.plot(x[diverged], y[diverged], "kx", label="diverged")
        if failed.any():
            ax.plot(x[failed], np.zeros(failed.sum()), "rv", label="failed (no result)",
                    transform=ax.get_xaxis_transform())  # at the bottom of the panel
        if line is not None:
            ax.axhline(line, color="r", lw=0.8, ls="--")
        if diverged.any() or failed.any():
            ax.legend(loc="lower right", fontsize=7)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    contact = [value(c, "contact_fraction") for c in cases if not c["failed"]]
    axes[0].set_ylim(min([0.9] + [v - 0.02 for v in contact if np.isfinite(v)]), 1.005)
    axes[0].set_title("%s: %d cases (blue 1 kHz, orange 125 Hz), %s" % (
        sweep["sweep"], len(cases), os.path.basename(sweep["scenario_file"])))
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels([c["name"] for c in cases], rotation=90, fontsize=5)
    fig.tight_layout()
    path = os.path.join(out, "sweep.png")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def cell_stats(cases, key, a, b, va, vb, worse):
    """Worst and mean of `key` over the cases with a = va and b = vb, how many failed, and how
    many have no value for it (null: e.g. the errors of a case that diverged)."""
    cell = [c for c in cases if c[a] == va and c[b] == vb]
    values = np.array([value(c, key) for c in cell if not c["failed"]])
    missing = int(np.count_nonzero(~np.isfinite(values)))
    values = values[np.isfinite(values)]
    failed = sum(c["failed"] for c in cell)
    if values.size == 0:
        return np.nan, np.nan, failed, missing
    worst = values.min() if worse == "min" else values.max()
    return worst, values.mean(), failed, missing


def heatmap(sweep, key, a, b, out):
    cases, grid = sweep["cases"], {g["key"]: g for g in sweep["grid"]}
    label, unit, scale, worse = metric_info(key, cases)
    va, vb = grid[a]["values"], grid[b]["values"]
    worst, mean = np.full((len(vb), len(va)), np.nan), np.full((len(vb), len(va)), np.nan)
    failed = np.zeros((len(vb), len(va)), dtype=int)
    missing = np.zeros((len(vb), len(va)), dtype=int)
    for (i, y), (j, x) in itertools.product(enumerate(vb), enumerate(va)):
        worst[i, j], mean[i, j], failed[i, j], missing[i, j] = cell_stats(cases, key, a, b, x, y, worse)
    others = [g["key"] for g in sweep["grid"] if len(g["values"]) > 1 and g["key"] not in (a, b)]
    if others:
        title = "%s: %s, aggregated over %s" % (sweep["sweep"], label, ", ".join(grid[k]["label"].split(" (")[0] for k in others))
    else:
        title = "%s: %s, one case per cell" % (sweep["sweep"], label)
    share = all(isinstance(c.get(key), bool) for c in cases if not c["failed"])
    if share:
        panels = [(mean * scale, "share of cases")]
    else:
        panels = [(worst * scale, "worst case (%s)" % worse), (mean * scale, "mean")]
    finite = np.concatenate([p[np.isfinite(p)] for p, _ in panels])
    vmin, vmax = (0.0, scale) if share or not finite.size else (finite.min(), finite.max())
    if vmin == vmax:
        vmin, vmax = vmin - 0.5, vmax + 0.5
    cmap = plt.get_cmap("viridis" if worse == "min" else "viridis_r").copy()  # worse is dark
    cmap.set_bad("0.85")
    fig, axes = plt.subplots(1, len(panels), figsize=(0.9 + 3.6 * len(panels) + 0.5 * max(0, len(va) - 3), 3.4),
                             squeeze=False, constrained_layout=True)
    for ax, (data, what) in zip(axes[0], panels):
        image = ax.imshow(data, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
        for (i, j), v in np.ndenumerate(data):
            text = ("%.3g" % v) if np.isfinite(v) else "—"
            if failed[i, j]:
                text += "\n%d failed" % failed[i, j]
            if missing[i, j]:
                text += "\n%d no value" % missing[i, j]
            shade = (v - vmin) / (vmax - vmin) if np.isfinite(v) else (1.0 if worse == "min" else 0.0)
            light = shade > 0.5 if worse == "min" else shade < 0.5  # viridis is light at its top
            ax.text(j, i, text, ha="center", va="center", fontsize=8, color="black" if light else "white")
        ax.set_xticks(range(len(va)), ["%g" % v for v in va])
        ax.set_yticks(range(len(vb)), ["%g" % v for v in vb])
        ax.set_xlabel(grid[a]["label"])
        ax.set_ylabel(grid[b]["label"])
        ax.set_title(what, fontsize=10)
    bar = fig.colorbar(image, ax=axes[0].tolist(), shrink=0.9)
    bar.set_label("%s (%s)" % (label, unit) if unit else label)
    width_chars = int(fig.get_figwidth() * 72 / 6.5)  # about 6.5 pt per character at 10 pt
    fig.suptitle(textwrap.fill(title, width_chars), fontsize=10)
    path = os.path.join(out, "plots", "heatmap_%s__%s__%s.png" % (key, a, b))
    fig.savefig(path, dpi=200)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dir", help="a sweep's results folder (with sweep.json)")
    parser.add_argument("--metric", action="append", help="a key of the cases (repeatable)")
    args = parser.parse_args()
    with open(os.path.join(args.dir, "sweep.json")) as f:
        sweep = json.load(f)
    print("plot:    %s" % summary_plot(sweep, args.dir))
    axes = [g["key"] for g in sweep["grid"] if len(g["values"]) > 1]
    os.makedirs(os.path.join(args.dir, "plots"), exist_ok=True)
    maps = [heatmap(sweep, key, a, b, args.dir)
            for key in (args.metric or DEFAULT_METRICS) for a, b in itertools.combinations(axes, 2)]
    if maps:
        print("plots:   %d heat maps in %s" % (len(maps), os.path.join(args.dir, "plots")))


if __name__ == "__main__":
    main()
