#!/usr/bin/python3
"""The replays the CLI writes, in Chromium (tests/replay/replay_browser_test.mjs).

  cli_replay_test.py sim   --reldyn BIN --work DIR   a short `reldyn sim` run (chain cleaning,
      125 Hz, 6 s): its files, its data against its own log, and the browser test with the tips
      at t = 5 s taken from the log (ref_* = A's tip, tool_* = B's tip, the plant's truth), 1 mm.
  cli_replay_test.py robot --reldyn BIN --work DIR   the same run's joint positions as a
      `reldyn robot` log (src/robot_loop/robot_log.cpp's columns), through `reldyn replay`: the
      browser test with the same expected tips; bad logs end with status 2 and one line.

Prints what it checked; exits non-zero at the first failure. `robot` needs `sim`'s folder.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HARNESS = os.path.join(ROOT, "tests", "replay", "replay_browser_test.mjs")
RUN = "default_125hz_none"
T = 5.0


def fail(message):
    print(f"replay cli test: FAIL: {message}")
    sys.exit(1)


def read_log(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    return header, [[float(v) for v in r] for r in rows[1:]]


def row_at(header, rows, t):
    i = header.index("t")
    best = min(rows, key=lambda r: abs(r[i] - t))
    if abs(best[i] - t) > 1e-6:
        fail(f"the log has no row at t = {t} (nearest {best[i]})")
    return dict(zip(header, best))


def replay_data(path):
    text = open(path).read()
    start = text.index("window.RELDYN_REPLAY = ") + len("window.RELDYN_REPLAY = ")
    return json.loads(text[start:].rstrip().rstrip(";"))


def browser_test(folder, row, status=None):
    a = ",".join(repr(row[f"ref_{k}"]) for k in "xyz")
    b = ",".join(repr(row[f"tool_{k}"]) for k in "xyz")
    cmd = ["node", HARNESS, folder, "--a-tip", a, "--b-tip", b, "--t", str(T), "--tol", "0.001"]
    if status:
        cmd += ["--status", status]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    print(r.stdout.strip())
    if r.returncode != 0:
        fail(f"browser test on {folder}: {r.stdout.strip()} {r.stderr.strip()}")


def sim(o):
    out = os.path.join(o.work, "sim")
    cmd = [o.reldyn, "sim", os.path.join(ROOT, "scenarios", "chain_cleaning.yaml"), "--run", RUN, "--duration", "6",
           "--out", out, "--no-render", "--no-plots"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()}")
    if "warning" in r.stderr:
        fail(f"reldyn sim warned: {r.stderr.strip()}")
    for f in ["replay.html", "replay.js", f"replay_{RUN}.html", f"replay_{RUN}_data.js"]:
        if not os.path.isfile(os.path.join(out, f)):
            fail(f"reldyn sim wrote no {f}")
    for page in ["replay.html", f"replay_{RUN}.html"]:
        if f'src="replay_{RUN}_data.js"' not in open(os.path.join(out, page)).read():
            fail(f"{page} does not load replay_{RUN}_data.js")
    header, rows = read_log(os.path.join(out, f"log_{RUN}.csv"))
    d = replay_data(os.path.join(out, f"replay_{RUN}_data.js"))
    # the format's promises: frames every 2nd cycle at 125 Hz plus the last, plots every cycle
    t_log = [r[header.index("t")] for r in rows]
    if len(d["plots"]["t"]) != len(rows):
        fail(f"{len(d['plots']['t'])} plot samples for {len(rows)} log rows")
    want_frames = (len(rows) + 1) // 2 + (1 if len(rows) % 2 == 0 else 0)
    if len(d["frames"]["t"]) != want_frames or abs(d["frames"]["t"][-1] - t_log[-1]) > 1e-6:
        fail(f"{len(d['frames']['t'])} frames (last at {d['frames']['t'][-1]}) for {len(rows)} cycles, expected {want_frames}")
    if d["status"]["ok"] is not True or not d["status"]["text"].startswith("completed"):
        fail(f"status {d['status']}")
    force = d["plots"]["panels"][0]["series"][0]["y"]
    i = header.index("f_contact_axis")
    worst = max(abs(force[k] - rows[k][i]) for k in range(len(rows)))
    if worst > 1e-3 * 20:  # 5 significant digits of ~10 N against the log's 6
        fail(f"the force plot differs from the log's f_contact_axis by {worst} N")
    row = row_at(header, rows, T)
    browser_test(out, row, "ok")
    print(f"replay cli test: sim ok ({os.path.getsize(os.path.join(out, f'replay_{RUN}_data.js')) / 1e6:.2f} MB of data, "
          f"{len(d['frames']['t'])} frames, {len(d['bodies'])} bodies)")


# src/robot_loop/robot_log.cpp's columns, 7 + 7 joints.
JOINTS = [f"{a}{k}" for a in "AB" for k in range(1, 8)]
ROBOT_COLUMNS = (["t", "task_t", "arm", "state", "sequence", "quality_A", "quality_B", "answer_latency_us", "compute_us",
                  "other_age_ms", "ft_age_ms"]
                 + [f"{base}_{j}" for base in ["q", "dq", "tau_controller", "tau_sent"] for j in JOINTS]
                 + [f"{base}_{a}" for base in ["f_rel", "f_rel_d"] for a in ["x", "y", "z", "rx", "ry", "rz"]]
                 + [f"{base}_{a}" for base in ["p_rel", "p_rel_d"] for a in "xyz"]
                 + [f"ft_raw_{a}" for a in ["x", "y", "z", "rx", "ry", "rz"]])


def robot_row(sim_row, k):
    v = {"t": sim_row["t"], "task_t": sim_row["t"], "arm": k % 2, "state": 1, "sequence": k % 65536, "quality_A": 3,
         "quality_B": 3, "answer_latency_us": 120.0, "compute_us": 5.0, "other_age_ms": 0.5, "ft_age_ms": 0.2}
    for j in JOINTS:
        v[f"q_{j}"] = sim_row[f"q_{j}"]
        v[f"dq_{j}"] = sim_row[f"dq_{j}"]
        v[f"tau_controller_{j}"] = v[f"tau_sent_{j}"] = sim_row[f"tau_{j}"]
    for c in ROBOT_COLUMNS:
        if c not in v:
            v[c] = sim_row.get(c, 0.0)
    return [v[c] for c in ROBOT_COLUMNS]


def write_log(path, columns, rows):
    with open(path, "w") as f:
        f.write(",".join(columns) + "\n")
        for r in rows:
            f.write(",".join(f"{x:.9g}" if isinstance(x, float) else str(x) for x in r) + "\n")


def replay(o, log, out):
    return subprocess.run([o.reldyn, "replay", log, "--setup", os.path.join(ROOT, "models", "dual_lwr4.yaml"), "--out", out],
                          capture_output=True, text=True, timeout=300)


def robot(o):
    sim_out = os.path.join(o.work, "sim")
    header, rows = read_log(os.path.join(sim_out, f"log_{RUN}.csv"))
    if not rows:
        fail("no sim log (run the sim case first)")
    sim_rows = [dict(zip(header, r)) for r in rows]
    log = os.path.join(o.work, "robot_log.csv")
    robot_rows = [robot_row(r, k) for k, r in enumerate(sim_rows)]
    write_log(log, ROBOT_COLUMNS, robot_rows)
    out = os.path.join(o.work, "robot")
    r = replay(o, log, out)
    if r.returncode != 0:
        fail(f"reldyn replay exited {r.returncode}: {r.stderr.strip()}")
    for f in ["replay.html", "replay.js", "replay_data.js"]:
        if not os.path.isfile(os.path.join(out, f)):
            fail(f"reldyn replay wrote no {f}")
    d = replay_data(os.path.join(out, "replay_data.js"))
    if d["source"] != "robot" or len(d["plots"]["t"]) != len(rows):
        fail(f"source {d['source']}, {len(d['plots']['t'])} plot samples for {len(rows)} rows")
    browser_test(out, row_at(header, rows, T))

    # bad logs: one line "reldyn: error: ...", status 2
    def bad(name, columns, rows_, expect):
        path = os.path.join(o.work, f"bad_{name}.csv")
        write_log(path, columns, rows_)
        r = replay(o, path, os.path.join(o.work, f"bad_{name}"))
        lines = r.stderr.strip().splitlines()
        if r.returncode != 2 or len(lines) != 1 or not lines[0].startswith("reldyn: error:") or expect not in lines[0]:
            fail(f"{name}: exit {r.returncode}, stderr {r.stderr!r} (expected status 2 and one line with {expect!r})")
        print(f"replay cli test: {name}: {lines[0]}")

    drop = ROBOT_COLUMNS.index("q_B7")
    bad("missing_column", ROBOT_COLUMNS[:drop] + ROBOT_COLUMNS[drop + 1:], [r[:drop] + r[drop + 1:] for r in robot_rows[:5]],
        "6 joint positions of arm B")
    extra = ROBOT_COLUMNS.index("q_A7") + 1
    bad("extra_joint", ROBOT_COLUMNS[:extra] + ["q_A8"] + ROBOT_COLUMNS[extra:],
        [r[:extra] + [0.1] + r[extra:] for r in robot_rows[:5]], "8 joint positions of arm A")
    bad("no_time", ROBOT_COLUMNS[1:], [r[1:] for r in robot_rows[:5]], "no column 't'")
    bad("short_row", ROBOT_COLUMNS, [robot_rows[0], robot_rows[1][:-3]], "bad_short_row.csv:3")
    r = replay(o, os.path.join(o.work, "no_such_log.csv"), os.path.join(o.work, "bad_missing"))
    if r.returncode != 2 or len(r.stderr.strip().splitlines()) != 1:
        fail(f"a missing log: exit {r.returncode}, stderr {r.stderr!r}")
    print("replay cli test: robot ok")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=["sim", "robot"])
    p.add_argument("--reldyn", required=True)
    p.add_argument("--work", required=True)
    o = p.parse_args()
    os.makedirs(o.work, exist_ok=True)
    sim(o) if o.case == "sim" else robot(o)


if __name__ == "__main__":
    main()
