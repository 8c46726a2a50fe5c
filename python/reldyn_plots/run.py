#!/usr/bin/python3
"""Plots of a `reldyn sim` output directory (Debian's python3 + numpy + matplotlib only).

    /usr/bin/python3 -m reldyn_plots.run DIR

Reads DIR/metrics.json and DIR/log_<run>.csv and writes, in DIR/plots/:
  <run>.png            the paper's Fig. 4/5 panels for one run: relative x and z (measured and
                       desired), the force along the force axis (F/T sensor, the controller's view,
                       and the contact's ground truth) and the reference end-effector's absolute
                       position (Fig. 7/8 for the cabinet: force and position error).
  compare_force.png    the force of every run, one panel each, same scale.
  jacobian_<config>_<rate>hz.png   J_R beside J'_R (Fig. 7 A/B) when both were run.
  <run>_onset.png      for a task sequence (scenarios/chain_cleaning_vision.yaml): the force from
                       the guarded move to steady contact, with the detection and the 15 N bound.
For a task sequence the time before steady contact (approach_s) is shaded and the phases marked.
Titles say DIVERGED (with the time; the axes end there, at the last logged cycle), UNSTABLE or
which targets a run missed; metrics without a value (null) print as "—".
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def force_axis(log):
    for a in "xyz":
        if np.any(np.abs(log["f_rel_d_" + a]) > 1e-9):
            return a
    return "y"


def jac_label(run):
    return "J_R" if run.get("jacobian") == "relative" else "J'_R"


def title(run):
    return "%s  (%s, %s Λ, %.0f Hz, %s)%s" % (run["name"], jac_label(run), run.get("inertia", "?"),
                                               run.get("control_rate_hz", 0), run.get("disturbance", ""), status(run))


def number(value, format, scale=1.0):
    """A metric as text; "—" for null (a run that diverged has no errors, docs/control.md)."""
    return "—" if value is None else format % (scale * value)


def status(run):
    """ — DIVERGED at t / UNSTABLE / targets missed, for a run that is not a good one."""
    if run.get("diverged"):
        return " — DIVERGED at %s s" % number(run.get("diverged_at_s"), "%.2f")
    if run.get("stable") is False:
        return " — UNSTABLE"
    if run.get("targets_met") is False:
        return " — targets missed" + (" (as expected)" if run.get("expected") == "fail" else "")
    return ""


def limit_time_axis(ax, log, run):
    """The axis spans the logged data (a run that diverged early is not squeezed into the settling
    time) and marks the divergence."""
    t = log["t"]
    end = max(t[-1], t[0] + 1e-3)
    if run.get("diverged") and run.get("diverged_at_s") is not None:
        end = max(end, run["diverged_at_s"])
        ax.axvline(run["diverged_at_s"], color="tab:red", lw=1.2, ls="-")
    ax.set_xlim(t[0], end)


# TaskPhase's order (include/reldyn/control/task_sequencer.hpp): the log's `phase` column.
PHASES = ["perceive", "approach", "grip", "lift", "tool_approach", "contact", "wiping", "failed"]


def task_start(run):
    """When the task's statistics begin: 0, or for a task sequence the steady contact."""
    return run.get("approach_s") or 0.0


def shade_settle(ax, run):
    ax.axvspan(0, task_start(run) + run.get("settle_s", 0), color="0.92", zorder=0)


def phase_changes(log):
    """[(time, phase name)] where a task sequence's phase begins; empty without one."""
    phase = log.get("phase")
    if phase is None or phase[0] < 0:
        return []
    at = [0] + [i for i in range(1, len(phase)) if phase[i] != phase[i - 1]]
    return [(log["t"][i], PHASES[int(phase[i])]) for i in at]


def mark_phases(ax, log, label=False):
    labelled = -1e9
    for t, name in phase_changes(log):
        ax.axvline(t, color="0.5", lw=0.6, ls=":")
        if label and t - labelled > 0.4:  # a phase shorter than that is not labelled (perceive: 0.1 s)
            ax.text(t, 1.0, " " + name, transform=ax.get_xaxis_transform(), fontsize=6, rotation=90, va="top", color="0.3")
            labelled = t


def force_panel(ax, log, run, label=True):
    a = force_axis(log)
    t = log["t"]
    ax.plot(t, log["f_rel_" + a], lw=0.8, color="tab:blue", label="F/T sensor (controller)")
    ax.plot(t, log["f_contact_axis"], lw=0.8, color="tab:orange", alpha=0.8, label="contact (ground truth)")
    ax.plot(t, log["f_rel_d_" + a], "k--", lw=1.0, label="desired")
    lost = log["contact"] < 0.5
    if np.any(lost):
        lo, hi = ax.get_ylim()
        ax.fill_between(t, lo, hi, where=lost, color="tab:red", alpha=0.15, lw=0, label="no contact")
        ax.set_ylim(lo, hi)
    ax.set_ylabel("f_R%s [N]" % a)
    shade_settle(ax, run)
    if label:
        ax.legend(loc="best", fontsize=7)


def conditioning_panel(ax, log, run):
    """For runs without a force task: κ₁ of Λ_R⁻¹ (log scale) and the largest requested torque ratio."""
    t = log["t"]
    ax.semilogy(t, np.maximum(log["lambda_condition"], 1.0), lw=1.0, color="tab:purple", label="κ₁(Λ_R⁻¹)")
    ax.set_ylabel("condition number")
    shade_settle(ax, run)
    twin = ax.twinx()
    twin.plot(t, log["max_torque_ratio"], lw=0.8, color="tab:gray", label="max |τ|/limit (requested)")
    twin.set_ylabel("max |τ| / limit")
    twin.set_ylim(0, max(1.05, min(2.0, float(np.max(log["max_torque_ratio"])) * 1.05)))
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(lines, [l.get_label() for l in lines], loc="best", fontsize=7)


def has_force_task(log):
    return any(np.any(np.abs(log["f_rel_d_" + a]) > 1e-9) for a in "xyz")


def run_figure(log, run, out):
    t = log["t"]
    fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, a in zip(axs[:2], "xz"):
        ax.plot(t, 1000 * log["p_rel_" + a], lw=1.0, label="measured")
        ax.plot(t, 1000 * log["p_rel_d_" + a], "k--", lw=1.0, label="desired")
        ax.set_ylabel("x_R%s [mm]" % a)
        shade_settle(ax, run)
        ax.legend(loc="best", fontsize=7)
    for k, ax in enumerate(axs):
        mark_phases(ax, log, label=(k == 0))
    if has_force_task(log):
        force_panel(axs[2], log, run)
    else:
        conditioning_panel(axs[2], log, run)
    for a, c in zip("xyz", ("tab:red", "tab:green", "tab:blue")):
        axs[3].plot(t, log["ref_" + a] - log["ref_" + a][0], color=c, lw=1.0, label="x_A%s" % a)
    axs[3].set_ylabel("reference EE (world) − start [m]")
    axs[3].legend(loc="best", fontsize=7)
    shade_settle(axs[3], run)
    axs[3].set_xlabel("t [s]")
    for ax in axs:
        limit_time_axis(ax, log, run)
    if run.get("diverged") and run.get("diverged_at_s") is not None:
        axs[0].text(run["diverged_at_s"], 1.0, "diverged ", transform=axs[0].get_xaxis_transform(), fontsize=7,
                    va="top", ha="right", color="tab:red")
    m = ("f_mean %s N (desired %.0f), f_rms err %s N, contact %s %%, pos RMS %s mm, travel %.3f m" %
         (number(run["force_mean_N"], "%.2f"), run["force_desired_N"], number(run["force_rms_error_N"], "%.2f"),
          number(run["contact_fraction"], "%.1f", 100), number(run["position_rms_error_m"], "%.2f", 1000),
          run["reference_travel_m"]))
    why = []
    if run.get("diverged"):
        why.append("DIVERGED at %s s: %s" % (number(run.get("diverged_at_s"), "%.2f"), run.get("failure", "")))
    elif run.get("stable") is False:
        why.append("UNSTABLE: " + run.get("unstable_reason", ""))
    elif run.get("targets_missed"):
        why.append("missed: " + "; ".join(run["targets_missed"]))
    failed = run.get("diverged") or run.get("stable") is False
    fig.suptitle("\n".join([title(run), m] + why), fontsize=9, color="tab:red" if failed else "black")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def onset_figure(log, run, out):
    """The contact onset of a task sequence: from the guarded move to steady contact."""
    changes = dict((name, t) for t, name in phase_changes(log))
    if "contact" not in changes:
        return
    t = log["t"]
    touched = t[log["contact"] > 0.5]
    start = (touched[0] if len(touched) else changes["contact"]) - 0.4
    end = changes.get("wiping", changes["contact"] + 1.5) + 0.5
    w = (t >= start) & (t <= end)
    a = force_axis(log)
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(t[w], log["normal_force"][w], color="tab:orange", lw=2.5, alpha=0.6, label="contact (ground truth)")
    ax.plot(t[w], log["f_rel_" + a][w], color="tab:blue", lw=0.9, label="F/T sensor (controller)")
    desired = np.where(t >= changes["contact"], log["f_rel_d_" + a], np.nan)  # the force task from contact on
    ax.plot(t[w], desired[w], "k--", lw=1.0, label="desired f_d")
    ax.axhline(15.0, color="tab:red", lw=0.8, ls="-.", label="15 N bound")
    for name in ("contact", "wiping"):
        if name in changes:
            ax.axvline(changes[name], color="0.4", lw=0.8, ls=":")
            ax.text(changes[name], 1.0, {"contact": " contact detected", "wiping": " steady: wiping"}[name],
                    transform=ax.get_xaxis_transform(), fontsize=7, va="top")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(loc="center right", fontsize=7)
    ax.set_title("%s: contact onset, peak %s N from the first touch to steady contact" %
                 (run["name"], number(run["contact_onset_peak_N"], "%.1f")), fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def compare_force(logs, runs, out):
    n = len(runs)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig, axs = plt.subplots(rows, cols, figsize=(6 * cols, 2.4 * rows), squeeze=False)  # own time axes: runs diverge
    for k, run in enumerate(runs):
        ax = axs[k // cols][k % cols]
        force_panel(ax, logs[run["name"]], run, label=(k == 0))
        failed = run.get("diverged") or run.get("stable") is False
        ax.set_title(title(run), fontsize=8, color="tab:red" if failed else "black")
        limit_time_axis(ax, logs[run["name"]], run)
        fd = run["force_desired_N"]
        ax.set_ylim(min(0, 2.5 * fd) - 5, max(0, 2.5 * fd) + 5)
    for k in range(n, rows * cols):
        axs[k // cols][k % cols].axis("off")
    for ax in axs[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    plt.close(fig)


def jacobian_pair(logs, a, b, out):
    """Fig. 7 (force) and Fig. 8 (position error) for J_R (a) beside J'_R (b)."""
    fig, axs = plt.subplots(3, 2, figsize=(11, 7), sharex="col", sharey="row")
    for col, run in enumerate((a, b)):
        log = logs[run["name"]]
        t = log["t"]
        force_panel(axs[0][col], log, run, label=(col == 0))
        fd = run["force_desired_N"]
        axs[0][col].set_ylim(min(0, 2.5 * fd) - 5, max(0, 2.5 * fd) + 5)
        axs[0][col].set_title("%s: f_mean %s N, contact %s %%%s" % (jac_label(run), number(run["force_mean_N"], "%.1f"),
                                                                  number(run["contact_fraction"], "%.1f", 100),
                                                                  status(run)), fontsize=9)
        limit_time_axis(axs[0][col], log, run)
        for ax, a_ in zip(axs[1:, col], "xz"):
            ax.plot(t, 1000 * (log["p_rel_" + a_] - log["p_rel_d_" + a_]), lw=0.8)
            ax.set_ylabel("e_R%s [mm]" % a_)
            shade_settle(ax, run)
            limit_time_axis(ax, log, run)
        axs[2][col].set_xlabel("t [s]")
    fig.suptitle("%s, %.0f Hz: J_R (left) vs J'_R (right)" % (a["configuration"], a["control_rate_hz"]), fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: python3 -m reldyn_plots.run DIR")
    d = sys.argv[1]
    with open(os.path.join(d, "metrics.json")) as f:
        metrics = json.load(f)
    runs = [r for r in metrics["runs"] if os.path.exists(os.path.join(d, "log_%s.csv" % r["name"]))]
    plots = os.path.join(d, "plots")
    os.makedirs(plots, exist_ok=True)
    logs = {}
    for run in runs:
        log = load(os.path.join(d, "log_%s.csv" % run["name"]))
        if len(log["t"]) < 2:
            continue
        logs[run["name"]] = log
        run_figure(log, run, os.path.join(plots, run["name"] + ".png"))
        if run.get("contact_onset_peak_N") is not None:
            onset_figure(log, run, os.path.join(plots, run["name"] + "_onset.png"))
    runs = [r for r in runs if r["name"] in logs]
    if runs:
        compare_force(logs, runs, os.path.join(plots, "compare_force.png"))
    for a in runs:
        if a["jacobian"] != "relative":
            continue
        for b in runs:
            if (b["jacobian"] == "identity_wrench" and b["configuration"] == a["configuration"] and
                    b["control_rate_hz"] == a["control_rate_hz"] and b["disturbance"] == a["disturbance"]):
                jacobian_pair(logs, a, b, os.path.join(plots, "jacobian_%s_%.0fhz.png" % (a["configuration"],
                                                                                           a["control_rate_hz"])))
    print("plots: %s (%d files)" % (plots, len(os.listdir(plots))))


if __name__ == "__main__":
    main()
