"""`reldyn robot` and `reldyn-robot` with nothing answering (docs/robot.md, Exit status): the wait
ends at the duration, not at the 20 s start timeout; the stop names both arms and the F/T sensor,
exits 4 (not 3, a safety stop), and the summary has no task metrics (null, not 0). And a KRC whose
sequence counter jumps ahead: a warning after the run, counted in the statistics."""
import json
import os
import socket
import struct
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from robot_support import free_udp_ports  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CLIS = {"reldyn robot": [os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn")), "robot"],
        "reldyn-robot": [os.environ.get("RELDYN_ROBOT_CLI", str(ROOT / "build" / "bin" / "reldyn-robot"))]}
EXAMPLE = ROOT / "examples" / "robot" / "chain_cleaning_emulated.yaml"


def silent_config(tmp_path):
    port_A, port_B, port_ft = free_udp_ports(3)
    config = yaml.safe_load(EXAMPLE.read_text())
    config["scenario"] = str(ROOT / "scenarios" / "chain_cleaning.yaml")
    config["arms"]["A"]["local"] = f"127.0.0.1:{port_A}"
    config["arms"]["B"]["local"] = f"127.0.0.1:{port_B}"
    config["ft"]["sensor"] = f"127.0.0.1:{port_ft}"  # nobody listens there
    config["log"] = str(tmp_path / "robot_log.csv")
    assert config["watchdog"]["start_timeout_s"] == 20
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path, (port_A, port_B, port_ft)


@pytest.mark.parametrize("cli", CLIS)
def test_no_robot_waits_at_most_the_duration_and_names_the_silent_links(tmp_path, cli):
    config, (port_A, port_B, port_ft) = silent_config(tmp_path)
    stats = tmp_path / "stats.json"
    begin = time.monotonic()
    r = subprocess.run([*CLIS[cli], str(config), "--duration", "3", "--stats", str(stats)],
                       capture_output=True, text=True, timeout=60)
    elapsed = time.monotonic() - begin
    assert r.returncode == 4, (r.stdout, r.stderr)
    assert 3 <= elapsed < 12, elapsed  # the duration, plus start-up on a loaded machine; not the 20 s timeout
    prefix = "reldyn-robot" if cli == "reldyn-robot" else "reldyn"
    lines = r.stderr.strip().splitlines()
    assert f"reldyn robot: waiting up to 3 s for arm A (KRC 127.0.0.1 to 127.0.0.1:{port_A})" in r.stderr, r.stderr
    assert lines[-1] == (f"{prefix}: stopped: no answer within 3 s from arm A (KRC 127.0.0.1 to 127.0.0.1:{port_A}), "
                         f"arm B (KRC 127.0.0.1 to 127.0.0.1:{port_B}) and the F/T sensor (127.0.0.1:{port_ft})"), r.stderr
    summary = r.stdout.strip().splitlines()[-1]
    assert summary == ("A: 0 cycles, B: 0 cycles, commanded 0.00 s; force null, force RMS error null, position RMS error null"
                       " (no task samples: stopped before settle_s of commanding)"), summary
    s = json.loads(stats.read_text())
    assert s["task"] == {"force_mean_N": None, "force_rms_error_N": None, "position_rms_error_m": None}
    assert s["never_answered"] == ["A", "B", "ft"]
    assert s["stopped_by"].startswith("no answer within 3 s from arm A")
    assert s["details"]["no_answer"] is True and s["details"]["fault"] is False and s["details"]["task_samples"] == 0


def measurement(sequence):
    """An FRI measurement as a KRC in monitor mode sends it: header, the 8 ms cycle, the rest zero."""
    packet = bytearray(916)
    struct.pack_into("<HHHH", packet, 0, sequence % 65536, 0, 916, 0x2006)
    struct.pack_into("<HH", packet, 144, 1, 2)        # FRI state monitor, quality ok
    struct.pack_into("<f", packet, 148, 0.008)        # desired measurement sample time
    return bytes(packet)


def test_a_counter_jumping_ahead_is_a_warning_after_the_run(tmp_path):
    config, (port_A, port_B, _) = silent_config(tmp_path)
    stats = tmp_path / "stats.json"
    p = subprocess.Popen([*CLIS["reldyn robot"], str(config), "--dry-run", "--duration", "1.5", "--stats", str(stats)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        err = []
        for line in p.stderr:  # the sockets are bound once it says what it waits for
            err.append(line)
            if "waiting up to" in line:
                break
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as krc:
            sequence = 100
            for k in range(60):
                sequence += 10 if k == 30 else 1  # nine measurements skipped at once, on A only
                krc.sendto(measurement(sequence), ("127.0.0.1", port_A))
                krc.sendto(measurement(k), ("127.0.0.1", port_B))
                time.sleep(0.008)
        out, rest = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    err = "".join(err) + rest
    assert p.returncode == 4, err  # the F/T sensor never answered
    assert "reldyn robot: warning: arm A: the KRC's sequence counter jumped ahead 1 time by more than 3 " \
           "(largest step 10; 9 measurements lost in all)" in err, err
    assert "arm B: the KRC's sequence counter" not in err, err
    s = json.loads(stats.read_text())
    assert s["never_answered"] == ["ft"]
    assert s["details"]["sequence"]["A"]["jumps"] == 1 and s["details"]["sequence"]["A"]["largest_step"] == 10
    assert s["details"]["sequence"]["B"]["jumps"] == 0
    assert err.strip().splitlines()[-1].startswith("reldyn: stopped: no answer within 1.5 s from the F/T sensor")


@pytest.mark.parametrize("cli", CLIS)
@pytest.mark.parametrize("args, message", [
    (["--identify"], "--identify needs --out DIR"),
    (["--out", "OUT"], "--out is for --identify"),
    (["--identify", "--out", "OUT", "--dry-run"], "--identify commands the arms: it cannot be a dry run"),
    (["--identify", "--out", "OUT", "--amplitude", "-1"], "amplitude"),
    (["--identify", "--out", "OUT", "--duration", "1000"], "--duration must be at most 300 s with --identify"),
    (["--identify", "--out", "OUT", "--seed", "-2"], "--seed"),
    (["--identify", "--out", "OUT", "--first-pass", "-1"], "--first-pass must be 0 (none) to 300 s"),
    (["--identify", "--out", "OUT", "--tracker-bandwidth", "0"], "--tracker-bandwidth must be in (0, 2]"),
])
def test_identify_names_the_bad_option_before_waiting(tmp_path, cli, args, message):
    config, _ = silent_config(tmp_path)
    args = [str(tmp_path / "o") if a == "OUT" else a for a in args]
    begin = time.monotonic()
    r = subprocess.run([*CLIS[cli], str(config), *args], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert time.monotonic() - begin < 10  # at once, not after the start timeout


def refused_configuration(tmp_path, cli, old, new, name, message):
    """chain_cleaning.yaml with `old` replaced by `new` (once) is refused in one line, exit 2, at once."""
    config, _ = silent_config(tmp_path)
    text = (ROOT / "scenarios" / "chain_cleaning.yaml").read_text()
    text = text.replace("setup: ../models/", f"setup: {ROOT / 'models'}/")
    assert old in text
    scenario = tmp_path / name
    scenario.write_text(text.replace(old, new, 1))
    robot = yaml.safe_load(config.read_text())
    robot["scenario"] = str(scenario)
    config.write_text(yaml.safe_dump(robot, sort_keys=False))
    begin = time.monotonic()
    r = subprocess.run([*CLIS[cli], str(config), "--duration", "3"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr and "'default'" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert time.monotonic() - begin < 10  # at once, not after the start timeout


@pytest.mark.parametrize("cli", CLIS)
def test_delay_compensation_is_refused_in_one_line(tmp_path, cli):
    # The robot's controller steps once per arm's measurement, the predictor counts whole cycles
    # of both arms: a configuration that asks for it is refused before anything waits.
    refused_configuration(tmp_path, cli, "  default:\n", "  default:\n    delay_compensation_cycles: 2\n",
                          "chain_cleaning_delayed.yaml", "delay_compensation_cycles")


@pytest.mark.parametrize("cli", CLIS)
def test_a_yield_without_the_absolute_task_is_refused_in_one_line(tmp_path, cli):
    # yield_damping moves A's absolute target: without the absolute task nothing would give way,
    # and the robot says so instead of ignoring the key.
    refused_configuration(tmp_path, cli, "    absolute_task: true   # the reference arm holds its pose (null space)\n",
                          "    absolute_task: false\n", "chain_cleaning_no_pose.yaml", "yield_damping without absolute_task")
