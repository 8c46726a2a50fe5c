#!/usr/bin/python3
"""Plots of a `reldyn identify` output directory (Debian's python3 + numpy + matplotlib only).

    /usr/bin/python3 -m reldyn_plots.identification DIR

Reads DIR/identification.json and writes, in DIR/plots/:
  identification_<arm>.png   per joint of the arm, the torque the fit had to explain (the
                             drives' desired torque less the nominal link model: rotor inertia,
                             friction and payload) and the fit's prediction over the fitted
                             samples, with the joint's residual RMS and identified values in the
                             title (the fit leaves out the samples where a joint moved slower
                             than the estimator's min_velocity; they are plotted all the same).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def as_array(rows):
    return np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float)


def arm_plot(arm_name, arm, out):
    s = arm["samples"]
    t = np.array(s["time_s"], dtype=float)
    measured = as_array(s["measured_Nm"])
    predicted = as_array(s["predicted_Nm"])
    n = measured.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(10, 1.6 * n + 0.8), sharex=True)
    axes = np.atleast_1d(axes)
    for i, ax in enumerate(axes):
        ax.plot(t, measured[:, i], color="tab:blue", lw=0.8, label="measured: τ_d − link model")
        ax.plot(t, predicted[:, i], color="tab:orange", lw=0.8, ls="--", label="fit")
        ax.set_ylabel("A%d (N·m)" % (i + 1))
        ax.set_title("A%d: armature %.3f kg·m², viscous %.3f N·m·s/rad, Coulomb %.3f N·m; residual RMS %.3f of %.3f N·m" % (
            # The fit plotted is the command's: its friction is the sum (viscous/coulomb may be the link side).
            i + 1, arm["armature"]["value"][i], arm["commanded_viscous"]["value"][i], arm["commanded_coulomb"]["value"][i],
            arm["residual_rms_Nm"][i], arm["torque_rms_Nm"][i]), fontsize=7, loc="left")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("t (s)")
    p = arm["payload"]
    fig.suptitle("arm %s: measured vs predicted joint torques; payload %.3f ± %.3f kg" % (
        arm_name, p["mass_kg"]["value"], p["mass_kg"]["std_error"]), fontsize=9)
    fig.tight_layout()
    path = os.path.join(out, "identification_%s.png" % arm_name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: python3 -m reldyn_plots.identification DIR")
    folder = sys.argv[1]
    path = os.path.join(folder, "identification.json")
    if not os.path.exists(path):
        raise SystemExit("reldyn_plots.identification: %s does not exist (run reldyn identify first)" % path)
    with open(path) as f:
        result = json.load(f)
    out = os.path.join(folder, "plots")
    os.makedirs(out, exist_ok=True)
    files = [arm_plot(name, arm, out) for name, arm in sorted(result["arms"].items())]
    print("plots: %s (%d files)" % (out, len(files)))


if __name__ == "__main__":
    main()
