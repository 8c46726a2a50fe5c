"""`reldyn robot` against `reldyn emulate`, end to end on 127.0.0.1 (docs/robot.md, Tests).

Experiment 1 (chain_cleaning, its default configuration at 125 Hz, the drive train) through the
emulator and the robot loop gives the force and position metrics of the in-process simulation of
the same scenario and plant; packet loss is survived and counted; a dead arm or F/T stream, and
Ctrl-C, stop safely with the torques ramped to zero; malformed datagrams are counted and ignored.

Every port is a free ephemeral one, every process has a timeout. The comparison runs
RELDYN_E2E_S seconds of task (5 by default; the issue's 20 s: RELDYN_E2E_S=20)."""
import csv
import json
import math
import os
import signal
import socket
import struct
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from robot_support import free_udp_ports  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn"))
EXAMPLE = ROOT / "examples" / "robot" / "chain_cleaning_emulated.yaml"
TASK_S = float(os.environ.get("RELDYN_E2E_S", "5"))
CYCLE_S = 0.008
RAMP_DOWN_S = 0.5
# The test machine is shared and loaded: at a load of 8 on 2 cores even SCHED_FIFO processes were
# held up for 24 ms. The tests check the watchdog's logic with limits that such a hold-up does not
# reach (the example's 3 cycles and 20 ms are the lab's).
MAX_AGE_CYCLES = 10
MAX_FT_AGE_S = 0.1


def drive_scenario(tmp_path):
    """chain_cleaning with the drive train (the plant the emulator runs) and only its default run."""
    s = yaml.safe_load((ROOT / "scenarios" / "chain_cleaning.yaml").read_text())
    s["setup"] = str(ROOT / "models" / "dual_lwr4.yaml")
    s["plant"]["drive"] = True
    s["plant"]["timestep"] = 0.0005  # the drives' torque loops run at 2 kHz
    s["runs"] = [{"configuration": "default", "rate_hz": 125, "disturbance": "none"}]
    path = tmp_path / "chain_cleaning_drive.yaml"
    path.write_text(yaml.safe_dump(s, sort_keys=False))
    return path, s


class Session:
    """One emulator and one robot configuration on free ports (the example's, otherwise)."""

    def __init__(self, tmp_path, scenario, watchdog=None):
        self.tmp, self.scenario = tmp_path, scenario
        port_A, port_B, port_ft = free_udp_ports(3)
        self.ports = {"A": port_A, "B": port_B, "ft": port_ft}
        config = yaml.safe_load(EXAMPLE.read_text())
        config["scenario"] = str(scenario)
        config["arms"]["A"]["local"] = f"127.0.0.1:{port_A}"
        config["arms"]["B"]["local"] = f"127.0.0.1:{port_B}"
        config["ft"]["sensor"] = f"127.0.0.1:{port_ft}"
        config["log"] = str(tmp_path / "robot_log.csv")
        config["watchdog"].update({"max_measurement_age_cycles": MAX_AGE_CYCLES, "max_ft_age_ms": 1000 * MAX_FT_AGE_S})
        config["watchdog"].update(watchdog or {})
        self.config = tmp_path / "robot.yaml"
        self.config.write_text(yaml.safe_dump(config, sort_keys=False))
        self.emulator = None

    def start_emulator(self, *options, duration):
        self.emulator = subprocess.Popen(
            [CLI, "emulate", str(self.scenario), "--fri", f"A=127.0.0.1:{self.ports['A']},B=127.0.0.1:{self.ports['B']}",
             "--ft", str(self.ports["ft"]), "--duration", str(duration), "--stats", str(self.tmp / "emulator.json"),
             "--log", str(self.tmp / "emulator_log.csv"), *map(str, options)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def robot(self, *options, timeout):
        return subprocess.Popen([CLI, "robot", str(self.config), "--stats", str(self.tmp / "robot.json"), *map(str, options)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def run_robot(self, *options, timeout):
        p = self.robot(*options, timeout=timeout)
        out, err = p.communicate(timeout=timeout)
        return p.returncode, out, err

    def stop_emulator(self):
        self.emulator.send_signal(signal.SIGINT)
        out, err = self.emulator.communicate(timeout=30)
        assert self.emulator.returncode == 0, (out, err)
        return json.loads((self.tmp / "emulator.json").read_text())

    def robot_stats(self):
        return json.loads((self.tmp / "robot.json").read_text())

    def robot_log(self):
        with open(self.tmp / "robot_log.csv") as f:
            return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]

    def emulator_log(self):
        with open(self.tmp / "emulator_log.csv") as f:
            return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


@pytest.fixture
def session(tmp_path):
    scenario, _ = drive_scenario(tmp_path)
    sessions = []

    def make(**kw):
        sessions.append(Session(tmp_path, scenario, **kw))
        return sessions[-1]

    yield make
    kill_emulators(sessions)


def kill_emulators(sessions):
    for s in sessions:
        if s.emulator and s.emulator.poll() is None:
            s.emulator.kill()
            s.emulator.communicate()


def run_once_more_if_held_up(make_session, emulator_options, task_s, held_up):
    """A robot run of task_s against the emulator, run once more if held_up(code, err, emulator) says
    the loaded machine held the emulator up (its KRCs rate the answers late and leave command mode):
    such a run says nothing about what the test checks; any other failure is not retried."""
    for attempt in range(2):
        s = make_session()
        s.start_emulator(*emulator_options, duration=task_s + 30)
        code, out, err = s.run_robot("--duration", task_s, timeout=task_s + 60)
        s.out = out
        emulator = s.stop_emulator()
        if not held_up(code, err, emulator):
            break
        print("the emulator was held up (late steps", emulator["late_steps"], "): once more")
    assert code == 0, (out, err, emulator["late_steps"], emulator["max_lag_ms"])
    return s, emulator


def sim_metrics(tmp_path, scenario_path, scenario, duration):
    """The in-process simulation of the same scenario and plant (KRC latency: one cycle), with the
    robot's task metrics computed from its log the way the robot loop computes them."""
    out = tmp_path / "sim"
    r = subprocess.run([CLI, "sim", str(scenario_path), "--out", str(out), "--no-render", "--no-plots", "--duration", str(duration)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    axes = scenario["task"]["position_axes"]
    force_axis = max(i for i in range(3) if axes[i] == 0)
    name = "xyz"[force_axis]
    desired = scenario["task"]["wrench"][force_axis]
    with open(out / "log.csv") as f:
        rows = [row for row in csv.DictReader(f) if float(row["t"]) >= scenario["settle_s"]]
    force = [float(row[f"f_rel_{name}"]) for row in rows]
    position = [sum(axes[i] * (float(row[f"p_rel_{c}"]) - float(row[f"p_rel_d_{c}"])) ** 2 for i, c in enumerate("xyz"))
                for row in rows]
    return {"force_mean_N": sum(force) / len(force),
            "force_rms_error_N": math.sqrt(sum((x - desired) ** 2 for x in force) / len(force)),
            "position_rms_error_m": math.sqrt(sum(position) / len(position))}


def close(robot, sim, relative, absolute):
    return abs(robot - sim) <= max(relative * abs(sim), absolute)


def test_experiment1_matches_the_in_process_simulation(tmp_path, session):
    scenario_path, scenario = drive_scenario(tmp_path)
    s = session()
    s.start_emulator(duration=TASK_S + 30)
    code, out, err = s.run_robot("--duration", TASK_S, timeout=TASK_S + 60)
    emulator = s.stop_emulator()
    assert code == 0, (out, err, {arm: {k: v for k, v in e.items() if k != "endpoint"} for arm, e in emulator["arms"].items()},
                       emulator["late_steps"], emulator["max_lag_ms"])
    stats = s.robot_stats()
    assert stats["stopped_by"] is None
    assert emulator["max_lag_ms"] < 1000 * MAX_AGE_CYCLES * CYCLE_S, emulator  # it kept up with the wall clock
    sim = sim_metrics(tmp_path, scenario_path, scenario, TASK_S)
    task = stats["task"]
    print("robot", json.dumps(task), "sim", json.dumps(sim))
    assert close(task["force_mean_N"], sim["force_mean_N"], 0.10, 0.2)
    assert close(task["force_rms_error_N"], sim["force_rms_error_N"], 0.10, 0.2)
    assert close(task["position_rms_error_m"], sim["position_rms_error_m"], 0.10, 0.001)
    # No collision, no alarm: the observers' noise floor stays below the thresholds (docs/robot.md, Collisions).
    assert stats["collision"]["alarms"] == 0 and stats["collision"]["detected_s"] is None, stats["collision"]
    for arm in "AB":
        a = stats["arms"][arm]
        assert a["cycles"] >= 0.9 * TASK_S / CYCLE_S
        assert a["lost"] == 0 and a["late"] == 0
        assert a["answer_latency_ms"]["p99"] < 1000 * CYCLE_S
    # The robot's log replays in the browser (docs/replay.md; the browser test: tests/replay), if
    # reldyn was built with the replay's viewer.
    if not (Path(CLI).resolve().parents[1] / "share" / "reldyn" / "replay" / "replay.js").exists():
        return
    r = subprocess.run([CLI, "replay", str(tmp_path / "robot_log.csv"), "--setup", str(ROOT / "models" / "dual_lwr4.yaml"),
                        "--out", str(tmp_path / "replay")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "replay" / "replay_data.js").read_text()
    data = json.loads(text[text.index("{"):].rstrip().rstrip(";"))
    assert data["source"] == "robot"
    assert data["frames"]["t"][-1] - data["frames"]["t"][0] >= 0.9 * TASK_S
    assert len(data["plots"]["t"]) >= 2 * 0.9 * TASK_S / CYCLE_S  # every row: both arms' answers


def test_five_percent_loss_keeps_running_and_is_counted(session):
    # k losses in a row happen with probability 0.05^k per cycle: a 3-cycle limit trips within
    # a minute or so, the tests' 10-cycle one practically never.
    s = session()
    s.start_emulator("--loss", 5, "--seed", 7, duration=40)
    code, out, err = s.run_robot("--duration", 4, timeout=60)
    emulator = s.stop_emulator()
    assert code == 0, (out, err)
    stats = s.robot_stats()
    assert stats["stopped_by"] is None
    for arm in "AB":
        cycles, lost = stats["arms"][arm]["cycles"], stats["arms"][arm]["lost"]
        assert 0.02 * cycles < lost < 0.09 * cycles, (arm, cycles, lost)
        assert stats["arms"][arm]["late"] > 0  # answers lost on the way: the KRC never reflected them
        e = emulator["arms"][arm]
        assert 0.02 < e["commands_lost"] / e["commands"] < 0.09
        assert 0.02 < e["measurements_lost"] / e["measurements"] < 0.09


def fault_stops_safely(s, code, err, cause):
    assert code == 3, err
    assert err.strip().splitlines()[-1].startswith("reldyn: stopped: " + cause), err
    stats = s.robot_stats()
    assert stats["stopped_by"].startswith(cause)
    rows = s.robot_log()
    fault = next(r for r in rows if r["state"] == 2)  # ramping_down
    for arm in (0, 1):
        ramp = [r for r in rows if r["arm"] == arm and r["t"] >= fault["t"]]
        torque = [max(abs(r[f"tau_sent_{'AB'[arm]}{j}"]) for j in range(1, 8)) for r in ramp]
        if not torque:
            continue  # the dead arm is not answered any more
        assert all(b <= a + 1e-9 for a, b in zip(torque, torque[1:])), torque
        assert torque[-1] == 0.0
        zero_at = next(r["t"] for r, t in zip(ramp, torque) if t == 0.0)
        assert zero_at - fault["t"] <= RAMP_DOWN_S + 2 * CYCLE_S
    return fault, rows


def test_a_dead_arm_stops_safely_within_the_watchdog_cycles(session):
    s = session()
    s.start_emulator("--dead-arm", "B=2", duration=40)
    code, out, err = s.run_robot(timeout=60)
    s.stop_emulator()
    fault, rows = fault_stops_safely(s, code, err, "arm B: no measurement for")
    last_B = max(r["t"] for r in rows if r["arm"] == 1)
    assert fault["t"] - last_B <= (MAX_AGE_CYCLES + 2) * CYCLE_S
    # The emulated KRC of the live arm applies the ramp, then holds the arm after friStop.
    applied_A = [r for r in s.emulator_log() if r["arm"] == 0]
    assert max(abs(applied_A[-1][f"tau_added{j}"]) for j in range(1, 8)) < 50  # a hold, not a runaway
    assert any(r["fri_state"] == 1 for r in applied_A[len(applied_A) // 2:])  # back in monitor mode


def test_a_dead_sensor_stops_safely(session):
    s = session()
    s.start_emulator("--dead-ft", 2, duration=40)
    code, out, err = s.run_robot(timeout=60)
    s.stop_emulator()
    fault, rows = fault_stops_safely(s, code, err, "F/T: newest sample")
    last_ft = max(r["t"] - r["ft_age_ms"] / 1000 for r in rows)
    assert fault["t"] - last_ft <= MAX_FT_AGE_S + 2 * CYCLE_S


def test_ctrl_c_stops_like_a_fault_but_cleanly(session):
    s = session()
    s.start_emulator(duration=40)
    p = s.robot(timeout=60)
    time.sleep(4)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    s.stop_emulator()
    assert p.returncode == 128 + signal.SIGINT, err
    assert err.strip().splitlines()[-1] == "reldyn: stopped: interrupted (SIGINT)"
    stats = s.robot_stats()
    assert stats["stopped_by"] == "interrupted (SIGINT)" and stats["details"]["fault"] is False
    rows = s.robot_log()
    assert rows[-1]["state"] == 3 and all(rows[-1][f"tau_sent_A{j}"] == 0 for j in range(1, 8))


def send_garbage(port, payloads):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sender:
        for p in payloads:
            sender.sendto(p, ("127.0.0.1", port))


def test_malformed_datagrams_are_counted_and_ignored(session):
    s = session()
    s.start_emulator(duration=40)
    p = s.robot(timeout=60)
    time.sleep(2)
    header = lambda size, ident: (0).to_bytes(2, "little") * 2 + size.to_bytes(2, "little") + ident.to_bytes(2, "little")
    fri = [header(916, 0x2006) + bytes(100),          # truncated
           header(916, 0x1005) + bytes(908),          # a command's id
           header(900, 0x2006) + bytes(908),          # wrong packetSize
           header(916, 0x2006) + bytes(912),          # oversized
           bytes(range(256)) * 3]                     # garbage
    rdt = [bytes(5), bytes(37), (0x1234).to_bytes(2, "big") + (0x7777).to_bytes(2, "big") + bytes(4)]
    for _ in range(20):
        send_garbage(s.ports["A"], fri)
        send_garbage(s.ports["B"], fri)
        send_garbage(s.ports["ft"], rdt)  # the emulated sensor's requests port
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    emulator = s.stop_emulator()
    assert p.returncode == 128 + signal.SIGINT, err  # it ran on until told to stop
    stats = s.robot_stats()
    for arm in "AB":
        m = stats["details"]["endpoints"][arm]["malformed"]
        assert m["truncated"] == 20 and m["wrong_size_field"] == 20 and m["oversized"] == 20, m
        assert m["wrong_id"] == 40, m  # the command's id, and the garbage's
    m = emulator["ft"]["endpoint"]["malformed"]
    assert m["truncated"] == 20 and m["oversized"] == 20 and m["invalid_value"] == 20, m


def test_bad_input_is_one_line(tmp_path):
    r = subprocess.run([CLI, "robot", str(tmp_path / "missing.yaml")], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and r.stderr.startswith("reldyn: error: cannot open robot configuration file"), r.stderr
    config = yaml.safe_load(EXAMPLE.read_text())
    config["scenario"] = str(ROOT / "scenarios" / "chain_cleaning.yaml")
    config["configuration"] = "fastest"
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(config))
    r = subprocess.run([CLI, "robot", str(tmp_path / "bad.yaml")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "'configuration' names no configuration" in r.stderr and "('fastest')" in r.stderr
    r = subprocess.run([CLI, "emulate", str(ROOT / "scenarios" / "chain_cleaning.yaml"), "--fri", "A=127.0.0.1:1", "--ft", "1"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.strip() == "reldyn: error: --fri needs both arms: A=HOST:PORT,B=HOST:PORT", r.stderr


def test_no_robot_there_is_a_timely_stop(session):
    s = session(watchdog={"start_timeout_s": 1})
    code, out, err = s.run_robot(timeout=30)
    assert code == 4, err  # nothing answered: not a safety stop
    assert err.strip().splitlines()[-1] == (
        f"reldyn: stopped: no answer within 1 s from arm A (KRC 127.0.0.1 to 127.0.0.1:{s.ports['A']}), "
        f"arm B (KRC 127.0.0.1 to 127.0.0.1:{s.ports['B']}) and the F/T sensor (127.0.0.1:{s.ports['ft']})"), err
    assert s.robot_stats()["never_answered"] == ["A", "B", "ft"]


def test_the_krc_leaves_command_mode_on_the_stop_flag(session):
    s = session()
    s.start_emulator(duration=40)
    code, out, err = s.run_robot("--duration", 1, timeout=60)
    time.sleep(0.5)  # a few cycles for friStop after the PC's last answer
    emulator = s.stop_emulator()
    assert code == 0, (out, err)
    for arm in "AB":
        e = emulator["arms"][arm]
        assert e["command_mode_s"] >= 0, e
        # in command mode for 1 s of task and the ramp down (1.5 s; plant time, which a lag may
        # hold back a little), then friStop on $FRI_FRM_BOOL[1]
        assert e["left_command_s"] - e["command_mode_s"] >= 1.0, e
        # friStop, not the KRC's own reaction to missed answers (drives off, which also leaves command mode)
        assert e["drives_off_s"] < 0 or e["left_command_s"] < e["drives_off_s"], e


def test_measurements_carry_the_krcs_clock(tmp_path):
    """The interface block's timestamp is the KRC's system time at its cycle (friComm.h: "current
    system time in seconds"): one cycle apart from packet to packet, also in the burst the emulator
    sends after it was held up (here: SIGSTOP for 0.3 s), and on B's own clock (4 ms later)."""
    scenario, _ = drive_scenario(tmp_path)
    receivers = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
    for r in receivers:
        r.bind(("127.0.0.1", 0))
        r.setblocking(False)
    ports = [r.getsockname()[1] for r in receivers]
    emulator = subprocess.Popen(
        [CLI, "emulate", str(scenario), "--fri", f"A=127.0.0.1:{ports[0]},B=127.0.0.1:{ports[1]}", "--ft", str(free_udp_ports(1)[0]),
         "--skew-ms", "4", "--drift-ppm", "1000", "--duration", "30", "--realtime-priority", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    packets = [[], []]  # (arrival, sequence, timestamp)

    def read_for(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for arm, r in enumerate(receivers):
                try:
                    while True:
                        data = r.recv(2048)
                        assert len(data) == 916 and int.from_bytes(data[6:8], "little") == 0x2006
                        packets[arm].append((time.monotonic(), int.from_bytes(data[0:2], "little"),
                                             struct.unpack_from("<f", data, 140)[0]))
                except BlockingIOError:
                    pass
            time.sleep(0.0005)

    try:
        read_for(1.5)
        emulator.send_signal(signal.SIGSTOP)
        time.sleep(0.3)
        emulator.send_signal(signal.SIGCONT)
        read_for(1.0)
    finally:
        emulator.send_signal(signal.SIGCONT)
        emulator.send_signal(signal.SIGINT)
        emulator.communicate(timeout=30)
        for r in receivers:
            r.close()
    for arm, offset in ((0, 0.0), (1, 0.004)):
        p = packets[arm]
        assert len(p) > 100, len(p)
        steps = [(b[1] - a[1]) % 65536 for a, b in zip(p, p[1:])]
        assert all(step == 1 for step in steps), steps  # loopback loses nothing
        for (_, sequence, stamp) in p:
            assert abs(stamp - (offset + sequence * CYCLE_S)) < 1e-5, (arm, sequence, stamp)
        burst = sum(1 for a, b in zip(p, p[1:]) if b[0] - a[0] < CYCLE_S / 4)
        assert burst >= 10, burst  # the catch-up after the hold-up did happen (each still one cycle apart)
