"""A person's hand on A's gripper on the robot path, end to end on 127.0.0.1 (docs/robot.md, The
hand): `reldyn emulate` applies the scenario run's `external_force` attractor (the simulator's
by_hand operator, without the push) to the emulated plant while `reldyn robot` runs Experiment 1.
The robot estimates the hand's force at A's gripper from FRI's msrJntTrq (the simulator's
HandForceEstimate) and answers it as the configuration says: with yield_damping A's gripper gives
way along the hand's pull while the relative task (the wiping) is held; with yield_damping 0 it
holds its pose against the hand. Every process stops by itself."""
import math

import pytest
import yaml

from test_emulated_robot import CYCLE_S, Session, drive_scenario, kill_emulators, run_once_more_if_held_up

TASK_S = 5.0
HAND = {"mode": "external_force", "stiffness": 300, "damping": 40, "start_s": 1.0,
        "components": [{"axis": [0, 1, 0], "amplitude": 0.12, "period_s": 8}]}
PULL = 0.12  # the attractor's offset along world y at the end (4 s into its 8 s period: its full amplitude)
# The relative task is held: Experiment 1's 125 Hz target on the RMS (from settle_s), and the worst
# row while commanding. Measured (docs/robot.md, The hand): RMS 4.9 mm, worst row 6.9 mm, both runs.
POSITION_RMS_MAX_M = 0.010
RELATIVE_ERROR_MAX_M = 0.015
# Issue #28's bound on the simulator's estimate, here against the emulated hand's true force
# (measured: within 1 %).
ESTIMATE_RMS_REL = 0.15


def hand_scenario(tmp_path, yield_damping):
    path, scenario = drive_scenario(tmp_path)
    scenario["disturbances"]["hand"] = {"attractor": HAND}
    scenario["runs"] = [{"configuration": "default", "rate_hz": 125, "disturbance": "hand"}]  # the emulator's first run
    scenario["configurations"]["default"]["yield_damping"] = yield_damping
    path = tmp_path / f"chain_cleaning_hand_{yield_damping}.yaml"
    path.write_text(yaml.safe_dump(scenario, sort_keys=False))
    return path


@pytest.fixture
def hand(tmp_path):
    sessions = []

    def run(yield_damping):
        scenario = hand_scenario(tmp_path, yield_damping)

        def make():
            sessions.append(Session(tmp_path, scenario))
            return sessions[-1]

        # A held-up emulator's KRCs leave command mode: that run says nothing about the hand.
        return run_once_more_if_held_up(make, (), TASK_S, lambda code, err, _: code != 0 and "KRC not in command mode" in err)

    yield run
    kill_emulators(sessions)


def relative_error_max(rows):
    """The largest relative position error on the position-controlled axes (x, z of {2}) while commanding."""
    return max(math.hypot(r["p_rel_x"] - r["p_rel_d_x"], r["p_rel_z"] - r["p_rel_d_z"])
               for r in rows if r["state"] == 1 and r["task_t"] > 0.5)


def summary(stats, emulator, rows):
    h = stats["hand"]
    return {"robot": h, "emulator": emulator["hand"], "task": stats["task"], "relative_error_max_m": relative_error_max(rows)}


def test_with_a_yield_damping_the_gripper_gives_way_to_the_hand_and_the_wiping_holds(hand):
    s, emulator = hand(50)
    stats, rows = s.robot_stats(), s.robot_log()
    h, truth = stats["hand"], emulator["hand"]
    print(summary(stats, emulator, rows))
    assert h["yield_damping_Ns_per_m"] == 50 and h["disturbance_compensation"] is True
    assert f"hand: estimated force at A's gripper RMS {h['force_rms_N']:.2f} N" in s.out, s.out
    assert truth["steps"] > 0 and h["samples"] >= 0.9 * TASK_S / CYCLE_S
    # A gives way along the pull (world y): the attractor's travel (measured 0.131 m of 0.12), little
    # across it.
    moved = h["gripper_displacement_m"]
    assert moved[1] >= 0.8 * PULL, h
    assert math.hypot(moved[0], moved[2]) <= 0.3 * moved[1], h
    assert h["yield_offset_m"][1] >= 0.5 * PULL, h  # by the yield, not by the pose hold's stiffness
    # The log's columns are the same estimate and offset, row by row.
    last = [r for r in rows if r["state"] == 1][-1]
    assert last["yield_offset_y"] == pytest.approx(h["yield_offset_m"][1], abs=1e-3), (last["yield_offset_y"], h)
    logged_peak = max(math.sqrt(sum(r[f"f_hand_est_{c}"] ** 2 for c in "xyz")) for r in rows if r["state"] == 1)
    assert logged_peak == pytest.approx(h["force_peak_N"], rel=0.05), (logged_peak, h)
    # The robot's estimate of the hand's force against the emulated hand's (measured 6.46 / 6.40 N).
    assert h["force_rms_N"] == pytest.approx(truth["force_rms_N"], rel=ESTIMATE_RMS_REL), (h, truth)
    assert h["force_peak_world_N"][1] >= 0.8 * h["force_peak_N"], h
    # The relative task is held while A moves: the relative position kept, the force on the chain.
    assert stats["collision"]["alarms"] == 0, stats["collision"]
    assert stats["task"]["position_rms_error_m"] <= POSITION_RMS_MAX_M, stats["task"]
    assert relative_error_max(rows) <= RELATIVE_ERROR_MAX_M
    assert abs(stats["task"]["force_mean_N"] - 10.0) <= 0.5, stats["task"]


def test_without_a_yield_damping_the_gripper_holds_against_the_hand(hand):
    s, emulator = hand(0)
    stats, rows = s.robot_stats(), s.robot_log()
    h, truth = stats["hand"], emulator["hand"]
    print(summary(stats, emulator, rows))
    assert h["yield_damping_Ns_per_m"] == 0
    assert h["yield_offset_max_m"] == 0.0 and all(r["yield_offset_y"] == 0.0 for r in rows)
    # The pose hold gives only what its stiffness lets the hand's spring take (measured 0.047 m of
    # 0.12 against 28 N; with the yield 0.131 m against 11 N).
    moved = h["gripper_displacement_m"]
    assert moved[1] <= 0.5 * PULL, h
    # The hand pulls harder on an arm that holds: the estimate sees it, along the pull.
    assert h["force_peak_N"] >= 20.0 and h["force_peak_world_N"][1] >= 0.8 * h["force_peak_N"], h
    assert h["force_rms_N"] == pytest.approx(truth["force_rms_N"], rel=ESTIMATE_RMS_REL), (h, truth)
    assert stats["collision"]["alarms"] == 0, stats["collision"]
    assert stats["task"]["position_rms_error_m"] <= POSITION_RMS_MAX_M, stats["task"]
    assert relative_error_max(rows) <= RELATIVE_ERROR_MAX_M
