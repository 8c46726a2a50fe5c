"""`reldyn robot` and `reldyn-robot` with nothing answering (docs/robot.md, Exit status): the wait
ends at the duration, not at the 20 s start timeout; the stop names both arms and the F/T sensor,
exits 4 (not 3, a safety stop), and the summary has no task metrics (null, not 0)."""
import json
import os
import socket
import subprocess
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CLIS = {"reldyn robot": [os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn")), "robot"],
        "reldyn-robot": [os.environ.get("RELDYN_ROBOT_CLI", str(ROOT / "build" / "bin" / "reldyn-robot"))]}
EXAMPLE = ROOT / "examples" / "robot" / "chain_cleaning_emulated.yaml"


def free_udp_ports(n):
    sockets = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in sockets:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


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
