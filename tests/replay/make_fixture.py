#!/usr/bin/python3
"""Writes a synthetic but physically plausible replay (format version 1, docs/replay.md) and the
tip positions the viewer must draw at a given time, so that the browser test of the replay viewer
(tests/replay/replay_browser_test.mjs) runs without the C++ side.

The scene: the reference dual LWR 4+ (models/dual_lwr4.yaml: bases on the 60-degree torso, the
LWR's joint offsets and axes from models/README.md) with its arms as capsules, A's gripper holding a
chain, B's F/T sensor and sponge (role "tool") on the chain; joints move smoothly around a pose
found by inverse kinematics; the F/T reading is 10 N with noise after contact at 1 s, with a short
loss of contact at 12.4 s; an operator pushes A's gripper from 6 to 9 s. Simulated at --rate Hz for
--duration s; frames decimated as docs/replay.md says (at most 60 frames per second, here a stride
that does not land on t = 5 s, so the viewer's interpolation is tested); plots at the full rate.

    /usr/bin/python3 tests/replay/make_fixture.py --out DIR [--status ok|diverged] [--t 5]

writes DIR/replay_data.js and DIR/expected.json ({"t", "A_tip", "B_tip", "status_ok", ...}).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

# --- the LWR 4+ (models/README.md)
D = [0.11, 0.2005, 0.20, 0.20, 0.20, 0.19, 0.078]  # joint origins along z of the previous frame
AXES = [(0, 0, 1), (0, -1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1), (0, -1, 0), (0, 0, 1)]
BASES = {
    "A": ((0.0, 0.11, 1.0), (0.7137243789447654, 0.8480620789814806, 2.4278682746450273)),
    "B": ((0.0, -0.11, 1.0), (-0.7137243789447654, 0.8480620789814806, -2.4278682746450273)),
}
A_TCP = 0.12  # gripper_tcp beyond the flange
B_SENSOR = 0.06  # F/T measuring point and sponge mount beyond the flange
B_TCP = 0.13  # sponge_tcp beyond the flange


def rot_axis(axis, q):
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(q) * K + (1 - math.cos(q)) * K @ K


def rpy(r, p, y):
    return rot_axis((0, 0, 1), y) @ rot_axis((0, 1, 0), p) @ rot_axis((1, 0, 0), r)


def tf(R=None, p=None):
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def trans(x, y, z):
    return tf(p=(x, y, z))


def fk(arm, q):
    """World poses of the base and links 1..7 (link k frame: on joint k, after its rotation)."""
    p, r = BASES[arm]
    T = tf(rpy(*r), p)
    out = [T]
    for k in range(7):
        T = T @ trans(0, 0, D[k]) @ tf(rot_axis(AXES[k], q[k]))
        out.append(T)
    return out


def quat_wxyz(R):
    """Rotation matrix -> unit quaternion [w, x, y, z], w >= 0."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    q = np.array([w, x, y, z])
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def pose7(T):
    return list(T[:3, 3]) + list(quat_wxyz(T[:3, :3]))


def ik_position(arm, target, q0, tcp):
    """Damped least squares on the tip position (numerical Jacobian); returns q."""
    q = np.array(q0, float)
    for _ in range(300):
        p = (fk(arm, q)[-1] @ np.array([0, 0, tcp, 1.0]))[:3]
        e = np.asarray(target) - p
        if np.linalg.norm(e) < 1e-9:
            break
        J = np.zeros((3, 7))
        for k in range(7):
            dq = q.copy()
            dq[k] += 1e-7
            J[:, k] = ((fk(arm, dq)[-1] @ np.array([0, 0, tcp, 1.0]))[:3] - p) / 1e-7
        # pull towards q0 in the null space to stay in a natural posture
        Jp = J.T @ np.linalg.inv(J @ J.T + 1e-4 * np.eye(3))
        q = q + Jp @ e + 0.05 * (np.eye(7) - Jp @ J) @ (np.asarray(q0) - q)
    return q


# --- the scene's bodies: (name, arm, static pose or None, geoms)
def g(type_, size, pos=(0, 0, 0), quat=(1, 0, 0, 0), rgba=(0.8, 0.45, 0.15, 1), role=None):
    out = {"type": type_, "size": list(size), "pos": list(pos), "quat": list(quat), "rgba": list(rgba)}
    if role:
        out["role"] = role
    return out


ORANGE = (0.9, 0.5, 0.15, 1)  # MuJoCo's colour of every arm geom: the viewer recolours by arm


def arm_bodies(arm):
    bodies = [(f"{arm}/lwr_base", arm, [g("cylinder", (0.07, 0.055, 0), (0, 0, 0.055), rgba=ORANGE)])]
    for k in range(7):
        nxt = D[k + 1] if k + 1 < 7 else 0.0
        geoms = [g("capsule", (0.06, max(nxt, 0.04) / 2, 0), (0, 0, max(nxt, 0.04) / 2), rgba=ORANGE)]
        if k == 5:
            geoms.append(g("sphere", (0.07, 0, 0), (0, 0, 0), rgba=ORANGE))
        bodies.append((f"{arm}/lwr_link_{k + 1}", arm, geoms))
    bodies.append((f"{arm}/lwr_flange", arm, []))
    if arm == "A":
        grey = (0.35, 0.35, 0.38, 1)
        bodies.append(("A/gripper_base", "A", [
            g("cylinder", (0.045, 0.05, 0), (0, 0, 0.05), rgba=grey),
            g("box", (0.012, 0.01, 0.035), (0.025, 0, 0.125), rgba=grey),
            g("box", (0.012, 0.01, 0.035), (-0.025, 0, 0.125), rgba=grey),
        ]))
        bodies.append(("A/gripper_tcp", "A", []))
    else:
        bodies.append(("B/ft_sensor", "B", [g("cylinder", (0.04, 0.03, 0), (0, 0, 0.03), rgba=(0.55, 0.55, 0.58, 1), role="own_color")]))
        bodies.append(("B/ft_sensor_frame", "B", []))
        bodies.append(("B/sponge", "B", [g("box", (0.05, 0.035, 0.035), (0, 0, 0.035), rgba=(0.96, 0.83, 0.25, 1), role="tool")]))
        bodies.append(("B/sponge_tcp", "B", []))
    return bodies


def arm_poses(arm, q):
    links = fk(arm, q)
    T7 = links[-1]
    poses = [pose7(T) for T in links] + [pose7(T7)]  # base, links 1..7, flange
    if arm == "A":
        poses += [pose7(T7), pose7(T7 @ trans(0, 0, A_TCP))]
    else:
        poses += [pose7(T7), pose7(T7 @ trans(0, 0, B_SENSOR)), pose7(T7 @ trans(0, 0, B_SENSOR)), pose7(T7 @ trans(0, 0, B_TCP))]
    return poses


class Num:
    """Compact number formatting: fixed decimals, trailing zeros dropped."""

    @staticmethod
    def fixed(x, d):
        s = f"{x:.{d}f}"
        if "." in s:
            s = s.rstrip("0").rstrip(".")
        return "0" if s in ("-0", "") else s

    @staticmethod
    def sig(x, n=5):
        if x == 0 or not math.isfinite(x):
            return "0" if math.isfinite(x) else "null"
        s = f"{x:.{n}g}"
        if "e" not in s and "." in s:
            s = s.rstrip("0").rstrip(".")
        return "0" if s == "-0" else s


def arr(values, fmt):
    return "[" + ",".join(fmt(float(v)) for v in values) + "]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="folder to write replay_data.js and expected.json into")
    ap.add_argument("--status", choices=["ok", "diverged"], default="ok")
    ap.add_argument("--rate", type=float, default=1000.0, help="simulated control rate (Hz)")
    ap.add_argument("--duration", type=float, default=20.0, help="run length (s)")
    ap.add_argument("--t", type=float, default=5.0, help="time of the expected tip positions (s)")
    ap.add_argument("--stride", type=int, default=0, help="frame stride (default: the one docs/replay.md gives, +1 so frames miss --t)")
    args = ap.parse_args()

    rate = args.rate
    duration = args.duration
    t_fail = 12.3 if args.status == "diverged" else None
    t_end = t_fail if t_fail is not None else duration
    n = int(round(t_end * rate)) + 1
    ts = np.arange(n) / rate

    # a natural working pose: both tips in front of the torso, 20 cm apart, elbows out
    q_seed = {"A": [0.8, 1.2, 0.0, -1.6, 0.0, 0.6, 0.0], "B": [-0.8, 1.2, 0.0, -1.6, 0.0, 0.6, 0.0]}
    target = {"A": (0.5, 0.10, 1.0), "B": (0.5, -0.10, 1.02)}
    q_star = {a: ik_position(a, target[a], q_seed[a], A_TCP if a == "A" else B_TCP) for a in "AB"}

    rng = np.random.default_rng(30)
    amp = {"A": np.array([0.08, 0.06, 0.08, 0.08, 0.12, 0.10, 0.20]), "B": np.array([0.07, 0.07, 0.09, 0.06, 0.10, 0.12, 0.25])}
    freq = {"A": np.array([0.11, 0.17, 0.13, 0.19, 0.23, 0.29, 0.31]), "B": np.array([0.13, 0.15, 0.21, 0.17, 0.27, 0.25, 0.33])}
    phase = {a: rng.uniform(0, 2 * math.pi, 7) for a in "AB"}

    def q_at(a, t):
        q = q_star[a] + amp[a] * np.sin(2 * math.pi * freq[a] * t + phase[a])
        if t_fail is not None and t > t_fail - 1.0:  # growing oscillation before the divergence
            q = q + 0.3 * (t - (t_fail - 1.0)) ** 2 * np.sin(2 * math.pi * 7.0 * t)
        return q

    body_defs = []
    # world bodies
    floor = ("floor", None, [0, 0, 0, 1, 0, 0, 0], [g("plane", (0, 0, 0.1), rgba=(0.86, 0.87, 0.89, 1))])
    torso = ("torso", None, [0, 0, 1.0, 1, 0, 0, 0], [
        g("box", (0.09, 0.17, 0.08), (-0.04, 0, -0.02), rgba=(0.42, 0.44, 0.48, 1)),
        g("cylinder", (0.07, 0.46, 0), (-0.06, 0, -0.54), rgba=(0.42, 0.44, 0.48, 1)),
        g("cylinder", (0.3, 0.02, 0), (-0.06, 0, -0.98), rgba=(0.36, 0.37, 0.4, 1)),
    ])
    body_defs += [floor, torso]
    for a in "AB":
        body_defs += [(name, arm, None, geoms) for (name, arm, geoms) in arm_bodies(a)]
    # the chain held by A's gripper (moving, no arm): a capsule across the fingers
    chain_geom = g("capsule", (0.012, 0.16, 0), (0, 0, 0.0), quat=(math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0), rgba=(0.25, 0.25, 0.27, 1))
    body_defs.append(("chain", None, None, [chain_geom]))
    names = [b[0] for b in body_defs]

    stride = args.stride or (max(1, int(math.floor(rate / 50))) - 3)  # 1 kHz: 17 -> 58.8 fps, frames miss t = 5
    frame_idx = list(range(0, n, stride))
    if frame_idx[-1] != n - 1:
        frame_idx.append(n - 1)

    # per-sample quantities (full rate)
    tip = {a: np.zeros((n, 3)) for a in "AB"}
    rel_err = np.zeros((n, 3))
    f_meas = np.zeros(n)
    f_des = np.zeros(n)
    contact = np.zeros(n)
    op = np.zeros(n)
    ft6 = np.zeros((n, 6))
    op6 = np.zeros((n, 6))
    desired_rel = np.zeros((n, 7))
    poses_rows = {}
    noise = rng.normal(0, 0.25, n)
    fidx = set(frame_idx)
    for s, t in enumerate(ts):
        qa, qb = q_at("A", t), q_at("B", t)
        la, lb = fk("A", qa), fk("B", qb)
        T2 = la[-1] @ trans(0, 0, A_TCP)
        T3 = lb[-1] @ trans(0, 0, B_TCP)
        tip["A"][s] = T2[:3, 3]
        tip["B"][s] = T3[:3, 3]
        # the relative pose and a desired one a few mm away (tracking error)
        T23 = np.linalg.inv(T2) @ T3
        e = 0.004 * np.array([math.sin(1.3 * t), math.cos(0.9 * t), 0.5 * math.sin(2.1 * t)])
        if t_fail is not None and t > t_fail - 1.0:
            e = e * (1 + 30 * (t - (t_fail - 1.0)) ** 2)
        Td = T23.copy()
        Td[:3, 3] += e
        Td[:3, :3] = T23[:3, :3] @ rot_axis((0, 0, 1), 0.02 * math.sin(0.7 * t))
        desired_rel[s] = pose7(Td)
        rel_err[s] = 1000 * e
        # contact and force
        in_contact = t >= 1.0 and not (12.40 <= t < 12.55)
        contact[s] = 1.0 if in_contact else 0.0
        f_des[s] = 10.0 * min(1.0, max(0.0, (t - 1.0) / 0.5)) if t >= 1.0 else 0.0
        f = (f_des[s] + noise[s] + 0.3 * math.sin(2 * math.pi * 0.8 * t)) if in_contact else 0.0
        if t_fail is not None and t > t_fail - 1.0 and in_contact:
            f += 25 * (t - (t_fail - 1.0)) ** 2 * math.sin(2 * math.pi * 7.0 * t)
        f_meas[s] = f
        z3 = T3[:3, 2]
        p_sensor = (lb[-1] @ np.array([0, 0, B_SENSOR, 1.0]))[:3]
        ft6[s] = np.concatenate([p_sensor, -f * z3])  # the environment pushes the tool back
        if 6.0 <= t < 9.0:
            op[s] = 15.0 * math.sin(math.pi * (t - 6.0) / 3.0)
            op6[s] = np.concatenate([T2[:3, 3], [0.0, op[s], 0.0]])
        else:
            op6[s] = np.concatenate([T2[:3, 3], [0.0, 0.0, 0.0]])
        if s in fidx:
            row = arm_poses("A", qa) + arm_poses("B", qb)
            Tc = la[-1] @ trans(0, 0, 0.125)
            row.append(pose7(Tc))
            poses_rows[s] = row

    # --- write replay_data.js
    P = lambda v: Num.fixed(v, 5)  # positions (10 um) and quaternions
    F = lambda v: Num.fixed(v, 3)  # forces (mN)
    S = lambda v: Num.sig(v, 5)  # plot values
    Tm = lambda v: Num.fixed(v, 6)  # times
    bodies_json = []
    for name, arm, pose, geoms in body_defs:
        b = {"name": name, "arm": arm, "geoms": geoms}
        if pose is not None:
            b["pose"] = pose
        bodies_json.append(b)
    poses_flat = []
    for s in frame_idx:
        for v in poses_rows[s]:
            poses_flat.extend(v)
    status = {"ok": True, "text": f"completed: mean force {f_meas[ts >= 3].mean():.2f} N (want 10), contact {100 * contact[ts >= 3].mean():.1f} %"}
    if t_fail is not None:
        status = {"ok": False, "text": f"DIVERGED at {t_fail:.1f} s", "t_fail": t_fail}
    head = {
        "version": 1,
        "title": "fixture: synthetic chain cleaning" + (" (diverging)" if t_fail else ""),
        "source": "sim",
        "status": status,
        "info": [["scenario", "synthetic (tests/replay/make_fixture.py)"], ["rate", f"{rate:g} Hz"], ["frames", f"every {stride} samples"]],
        "arms": {
            "A": {"label": "A · reference (LWR 4+)", "color": "#6f86a6", "base_body": "A/lwr_base", "tip": {"body": names.index("A/gripper_base"), "pos": [0, 0, A_TCP], "quat": [1, 0, 0, 0]}},
            "B": {"label": "B · tool (LWR 4+)", "color": "#e8833a", "base_body": "B/lwr_base", "tip": {"body": "B/sponge", "pos": [0, 0, B_TCP - B_SENSOR], "quat": [1, 0, 0, 0]}},
        },
        "bodies": bodies_json,
        "camera": None,
        "events": [{"t": 12.40, "text": "contact lost", "level": "warn"}, {"t": 6.0, "text": "operator pushes A", "level": "info"}],
    }
    if t_fail is not None:
        head["events"] = [e for e in head["events"] if e["t"] < t_fail]
    del head["camera"]
    fi = np.array(frame_idx)
    parts = []
    parts.append("// reldyn replay data, format version 1 (docs/replay.md); synthetic fixture\n")
    parts.append("window.RELDYN_REPLAY = ")
    hj = json.dumps(head, separators=(",", ":"))
    parts.append(hj[:-1])
    parts.append(',"frames":{"t":' + arr(ts[fi], Tm) + ',"poses":' + arr(poses_flat, P) + "}")
    parts.append(',"overlays":{"force_scale":0.01')
    parts.append(',"frame3_desired_rel":' + arr(desired_rel[fi].ravel(), P))
    parts.append(',"ft":' + "[" + ",".join(",".join([P(x) for x in r[:3]] + [F(x) for x in r[3:]]) for r in ft6[fi]) + "]")
    parts.append(',"operator":' + "[" + ",".join(",".join([P(x) for x in r[:3]] + [F(x) for x in r[3:]]) for r in op6[fi]) + "]")
    # contact: 1 only if held over the whole interval since the previous frame
    cf = [int(contact[(frame_idx[k - 1] + 1 if k else 0): frame_idx[k] + 1].min()) for k in range(len(frame_idx))]
    parts.append(',"contact":[' + ",".join(str(c) for c in cf) + "]}")
    panels = [
        {"title": "contact force along {3} z", "unit": "N", "series": [("measured", f_meas), ("desired", f_des)]},
        {"title": "relative position error", "unit": "mm", "series": [("x", rel_err[:, 0]), ("y", rel_err[:, 1]), ("z", rel_err[:, 2])]},
        {"title": "operator force on A", "unit": "N", "series": [("|f|", np.abs(op))]},
    ]
    pj = []
    for p in panels:
        series = ",".join('{"label":%s,"y":%s}' % (json.dumps(lbl), arr(y, S)) for lbl, y in p["series"])
        pj.append('{"title":%s,"unit":%s,"series":[%s]}' % (json.dumps(p["title"]), json.dumps(p["unit"]), series))
    parts.append(',"plots":{"t":' + arr(ts, Tm) + ',"panels":[' + ",".join(pj) + "]}")
    parts.append("};\n")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "replay_data.js")
    with open(path, "w") as fh:
        fh.write("".join(parts))

    # expected tip positions at t, from the exact kinematics (not from the rounded, decimated file)
    te = args.t
    T2 = fk("A", q_at("A", te))[-1] @ trans(0, 0, A_TCP)
    T3 = fk("B", q_at("B", te))[-1] @ trans(0, 0, B_TCP)
    expected = {
        "t": te,
        "A_tip": [float(x) for x in T2[:3, 3]],
        "B_tip": [float(x) for x in T3[:3, 3]],
        "status_ok": t_fail is None,
        "tolerance": 0.001,
    }
    with open(os.path.join(args.out, "expected.json"), "w") as fh:
        json.dump(expected, fh, indent=1)
        fh.write("\n")
    size = os.path.getsize(path)
    print(f"make_fixture: {path}: {size / 1e6:.2f} MB, {len(frame_idx)} frames of {len(body_defs)} bodies, {n} plot samples; "
          f"A_tip({te:g}) = {np.round(T2[:3, 3], 4).tolist()}, B_tip = {np.round(T3[:3, 3], 4).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
