"""`reldyn robot` running the constrained law at 1 kHz against `reldyn emulate`, on 127.0.0.1
(docs/constraints.md#the-robot-loop-at-1-khz).

scenarios/limits.yaml's `constrained_1khz` configuration (every joint family on) on its drive-train
plant without the operator, FRI cycle 1 ms: the robot's statistics carry the constraint counters,
and no answer is late because of the law (the QP is formed and solved every step; without the
operator no limit becomes active in these 5 s, so the solver's iterations are not exercised here:
the bench times those; the second test keeps the arms 0.15 m apart, so distance rows are active
and the solver iterates on the robot loop). A late answer is one
the KRC's next cycle did not get in time; on this shared machine the scheduler alone can hold a
process up for longer than a cycle, so the test compares the constrained run's late answers with
an unconstrained run of the same configuration right before it, and requires the controller step
(compute_us) to fit the cycle with room to spare."""
import csv
import json
import os
import subprocess
from pathlib import Path

import yaml

from robot_support import free_udp_ports, held_up_ms as robot_held_up_ms  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn"))
EXAMPLE = ROOT / "examples" / "robot" / "chain_cleaning_emulated.yaml"
TASK_S = float(os.environ.get("RELDYN_CONSTRAINED_E2E_S", "5"))
CYCLE_MS = 1.0
# Late answers a loaded 2-core machine gives at 1 kHz beyond the unconstrained run's (measured:
# docs/constraints.md); a solver that did not fit the cycle would make every active cycle late.
EXTRA_LATE_FRACTION = 0.01
# The KRC leaves command mode after 10 missed answers in a row (reldyn/robot_io/krc_state_machine.hpp):
# at 1 ms a hold-up of either process for about 10 ms does that, whatever the law (a CI run: the
# robot's answers 12.2 ms apart, the unconstrained run stopped). Such a stop is retried, as
# test_emulated_identify.py does, at most three attempts in all; a stop without a hold-up fails.
HELD_UP_MS = 9.0
ATTEMPTS = 3


# The arms' capsules are 0.13 m apart in this task: kept 0.15 m apart, the distance rows bind from
# the start (the default task weights, which suit the distance rows: docs/constraints.md#the-task-weight).
ACTIVE_DISTANCE = {"min_m": 0.15, "pairs": "auto"}


def scenario_1khz(tmp_path, constrained, arm_distance=None):
    """limits.yaml's constrained_1khz without the operator, whose push takes the joints past the
    watchdog's speed limit (docs/constraints.md#scenario); with arm_distance, its distance rows too."""
    s = yaml.safe_load((ROOT / "scenarios" / "limits.yaml").read_text())
    s["setup"] = str(ROOT / "models" / "dual_lwr4.yaml")
    config = s["configurations"]["constrained_1khz"]
    if not constrained:
        config.pop("constraints")
    elif arm_distance:
        config["constraints"].update({"arm_distance": arm_distance})
    s["configurations"] = {"law": config}
    s["runs"] = [{"configuration": "law", "rate_hz": 1000, "disturbance": "none"}]
    path = tmp_path / f"limits_1khz_{'constrained' if constrained else 'unconstrained'}.yaml"
    path.write_text(yaml.safe_dump(s, sort_keys=False))
    return path


def run_once(tmp, scenario, constrained):
    """One `reldyn emulate` + `reldyn robot` run in `tmp`: the robot's exit, stdout and stderr."""
    port_A, port_B, port_ft = free_udp_ports(3)
    config = yaml.safe_load(EXAMPLE.read_text())
    config["scenario"] = str(scenario)
    config["configuration"] = "law"
    config["cycle_ms"] = CYCLE_MS
    config["arms"]["A"]["local"] = f"127.0.0.1:{port_A}"
    config["arms"]["B"]["local"] = f"127.0.0.1:{port_B}"
    config["ft"]["sensor"] = f"127.0.0.1:{port_ft}"
    config["log"] = str(tmp / "robot_log.csv")
    # Ages in cycles: at 1 ms a scheduler hold-up of tens of ms must not stop the run.
    config["watchdog"].update({"max_measurement_age_cycles": 100, "max_ft_age_ms": 200})
    robot_yaml = tmp / "robot.yaml"
    robot_yaml.write_text(yaml.safe_dump(config, sort_keys=False))
    emulator = subprocess.Popen(
        [CLI, "emulate", str(scenario), "--fri", f"A=127.0.0.1:{port_A},B=127.0.0.1:{port_B}", "--ft", str(port_ft),
         "--duration", str(TASK_S + 30), "--stats", str(tmp / "emulator.json")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        robot = subprocess.run([CLI, "robot", str(robot_yaml), "--duration", str(TASK_S), "--stats", str(tmp / "robot.json")],
                               capture_output=True, text=True, timeout=TASK_S + 90)
    finally:
        emulator.send_signal(2)
        emulator.communicate(timeout=30)
    return robot


def held_up_ms(tmp):
    """The longest hold-up of either process in the run in `tmp` (robot_support.held_up_ms)."""
    with open(tmp / "robot_log.csv") as f:
        rows = list(csv.DictReader(f))
    return robot_held_up_ms(rows, json.loads((tmp / "emulator.json").read_text()), CYCLE_MS)


def run_pair(tmp_path, constrained, arm_distance=None):
    tmp = tmp_path / ("constrained" if constrained else "unconstrained") / ("distance" if arm_distance else "joints")
    tmp.mkdir(parents=True)
    scenario = scenario_1khz(tmp, constrained, arm_distance)
    robot = run_once(tmp, scenario, constrained)
    for attempt in range(2, ATTEMPTS + 1):
        if robot.returncode != 3 or "KRC not in command mode" not in robot.stderr or held_up_ms(tmp) <= HELD_UP_MS:
            break
        print(f"held up for {held_up_ms(tmp):.1f} ms (safety stop: {robot.stderr.strip().splitlines()[-1]}): attempt {attempt}")
        robot = run_once(tmp, scenario, constrained)
    assert robot.returncode == 0, ("constrained" if constrained else "unconstrained", robot.stdout, robot.stderr)
    return json.loads((tmp / "robot.json").read_text())


def assert_fits_the_cycle(stats, plain):
    """Each arm ran the whole task, the controller step (solver included) fits the cycle — the
    median with a wide margin — and the constrained law adds no more late cycles than allowed."""
    for arm in "AB":
        a, b = stats["arms"][arm], plain["arms"][arm]
        assert a["cycles"] >= 0.8 * TASK_S * 1000.0 / CYCLE_MS
        assert a["compute_us"]["p50"] < 0.25 * 1000.0 * CYCLE_MS, a
        assert a["late"] <= b["late"] + EXTRA_LATE_FRACTION * a["cycles"], (a, b)


def test_constrained_law_at_1khz_in_the_robot_loop(tmp_path):
    plain = run_pair(tmp_path, constrained=False)
    stats = run_pair(tmp_path, constrained=True)
    print("unconstrained", json.dumps({a: plain["arms"][a] for a in "AB"}), json.dumps(plain["constraints"]))
    print("constrained", json.dumps({a: stats["arms"][a] for a in "AB"}), json.dumps(stats["constraints"]))
    assert plain["constraints"] == {"enabled": False, "qp_active_max": 0, "qp_iterations_max": 0,
                                    "qp_infeasible_cycles": 0}
    k = stats["constraints"]
    assert k["enabled"] is True
    assert k["qp_active_max"] >= 0 and k["qp_iterations_max"] >= 0 and k["qp_infeasible_cycles"] == 0, k
    assert stats["stopped_by"] is None
    assert_fits_the_cycle(stats, plain)


def test_constrained_law_with_active_limits_at_1khz_in_the_robot_loop(tmp_path):
    """The same with the arms kept 0.15 m apart: limits active on the robot loop, the solver iterating."""
    plain = run_pair(tmp_path, constrained=False)
    stats = run_pair(tmp_path, constrained=True, arm_distance=ACTIVE_DISTANCE)
    print("unconstrained", json.dumps({a: plain["arms"][a] for a in "AB"}))
    print("active", json.dumps({a: stats["arms"][a] for a in "AB"}), json.dumps(stats["constraints"]))
    k = stats["constraints"]
    assert k["enabled"] is True and k["qp_active_max"] >= 1 and k["qp_iterations_max"] >= 1, k
    assert stats["stopped_by"] is None
    assert_fits_the_cycle(stats, plain)
