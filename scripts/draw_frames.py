#!/usr/bin/env python3
"""Draws the frames {1}-{4} of the reference setup at one configuration (docs/figures/frames.png),
from `reldyn terms`. Usage: /usr/bin/python3 scripts/draw_frames.py [--out docs/figures/frames.png]"""
import argparse
import json
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

Q = [0.3, 0.6, -0.2, -1.3, 0.3, 0.9, 0.1, -0.3, 0.6, 0.2, -1.2, -0.4, 0.8, 0.2]


def triad(ax, origin, rotation, label, length=0.08):
    for axis, colour in zip(rotation.T, ("tab:red", "tab:green", "tab:blue")):
        ax.quiver(*origin, *(length * axis), color=colour, linewidth=2)
    ax.text(*(origin + 0.02), label, fontsize=12, weight="bold")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default="docs/figures/frames.png")
    parser.add_argument("--cli", default="build/bin/reldyn")
    args = parser.parse_args()
    out = json.loads(subprocess.run([args.cli, "terms", "models/dual_lwr4.yaml", "--q", ",".join(map(str, Q))],
                                    check=True, capture_output=True, text=True).stdout)
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    world = {}
    for name, base_label, tip_label in (("A", "{1}", "{2}"), ("B", "{4}", "{3}")):
        arm = out["arms"][name]
        Rb, pb = np.array(arm["base_in_world"]["R"]), np.array(arm["base_in_world"]["p"])
        Rt, pt = Rb @ np.array(arm["R"]), pb + Rb @ np.array(arm["p"])
        world[name] = (Rt, pt)
        triad(ax, pb, Rb, base_label)
        triad(ax, pt, Rt, tip_label)
        ax.plot(*np.stack([pb, pt]).T, "--", color="grey")
        ax.text(*((pb + pt) / 2), f"arm {name}", color="grey")
    (R2, p2), (_, p3) = world["A"], world["B"]
    ax.quiver(*p2, *(p3 - p2), color="black", arrow_length_ratio=0.1)
    ax.text(*((p2 + p3) / 2 + 0.02), "$^2p_3$", fontsize=12)
    ax.plot([0, 0], [0.11, -0.11], [1.0, 1.0], color="black", linewidth=4)  # torso between the mounts
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_box_aspect((1, 1, 1))
    lo, hi = np.min([p2, p3, [0, 0.11, 1], [0, -0.11, 1]], 0) - 0.1, np.max([p2, p3, [0, 0.11, 1], [0, -0.11, 1]], 0) + 0.1
    span = (hi - lo).max() / 2
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), (lo + hi) / 2):
        setter(c - span, c + span)
    ax.set_title("Frames: {1} base A, {2} tip A (reference), {3} tip B (tool), {4} base B\nx red, y green, z blue")
    ax.view_init(elev=20, azim=-140)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
