"""`reldyn robot --identify` against `reldyn emulate`, end to end on 127.0.0.1 (docs/identification.md,
On the robot).

The emulator runs Experiment 1's plant with a drive train off the setup's nominal values
(plant.drive_values: rotor inertia ×0.7..×1.6, viscous and Coulomb friction changed per joint, a
0.5 kg chain in A's gripper), its sensors as the plant's (encoder noise, joint torque sensor
noise and offset). The robot side knows only the nominal setup; it plays the passes of `reldyn
identify` through FRI at 125 Hz (a 10 s first pass with the nominal tracker, its fit, a 20 s full
pass tracked with it), fits, and the estimates must meet issue #27's targets against the emulated
plant's truth: rotor inertia A1–A4 10 %, A5–A7 20 %, viscous 15 %, Coulomb 20 % or 0.1 N·m, payload
mass 5 % (B, no payload: 0.02 kg). The friction the command sees is the link side's plus the
rotor's through the torque loop, 1/(1 + K_T) of it (docs/identification.md). With rotors at the
heavy end of the issue's range the two passes identify them too; without the first pass the
tracker runs away, is retried at lower bandwidths through FRI and the run stops safely."""
import json
import os

import yaml

from test_emulated_robot import CYCLE_S, ROOT, Session, drive_scenario  # noqa: E402
from robot_support import held_up_ms as robot_held_up_ms  # noqa: E402

EXCITATION_S = 20.0
FIRST_PASS_S = 10.0  # `reldyn identify`'s default
ARMATURE = [1.6, 0.7, 0.9, 0.45, 0.45, 0.15, 0.07]  # nominal 1.0 1.0 0.6 0.6 0.3 0.1 0.1
VISCOUS = [0.5, 0.9, 0.4, 0.6, 0.7, 0.3, 0.25]      # nominal 0.67 0.75 0.31 0.84 0.84 0.23 0.19
COULOMB = [0.5, 0.2, 0.6, 0.4, 0.3, 0.5, 0.2]       # nominal 0.3 each
CHAIN_KG = 0.5
# On the loaded, shared test machine the emulator and the robot were held up for up to 100 ms
# (load 11 on 2 cores): the age limit allows 240 ms, and a safety stop after a hold-up above
# 20 ms is retried, at most three attempts in all.
HELD_UP_CYCLES = 30
HELD_UP_MS = 20.0
ATTEMPTS = 3


def identify_scenario(tmp_path, armature=ARMATURE):
    path, s = drive_scenario(tmp_path)
    s["plant"]["drive_values"] = {"armature": armature, "viscous": VISCOUS, "coulomb": COULOMB}
    s["plant"]["friction_timeconst"] = 0.001  # dry friction that sticks (docs/identification.md)
    s["plant"]["chain"]["mass"] = CHAIN_KG
    s["sensor"].update({"encoder_noise_rad": 5e-6, "joint_torque_noise_Nm": 0.05, "joint_torque_offset_Nm": 0.2})
    path.write_text(yaml.safe_dump(s, sort_keys=False))
    return path


def errors(result, setup, armature=ARMATURE):
    """Per arm and joint: relative errors of rotor inertia and viscous, absolute Coulomb (N·m), payload (kg)."""
    out = {}
    for arm, mass in (("A", CHAIN_KG), ("B", 0.0)):
        drive = setup["arms"][arm]["drive"]
        loop = 1.0 / (1.0 + drive["torque_loop"]["gain"])
        e = result["arms"][arm]
        out[arm] = {
            "armature": [b / t - 1 for b, t in zip(e["armature"]["value"], armature)],
            # The sum the command sees (link side + motor side through the torque loop) ...
            "viscous": [v / (t + loop * m) - 1
                        for v, t, m in zip(e["commanded_viscous"]["value"], VISCOUS, drive["motor_viscous"])],
            "coulomb": [c - (t + loop * m) for c, t, m in zip(e["commanded_coulomb"]["value"], COULOMB, drive["motor_coulomb"])],
            # ... and the link side alone, from msrJntTrq (identified.yaml's viscous/coulomb).
            "link_viscous": [v / t - 1 for v, t in zip(e["viscous"]["value"], VISCOUS)],
            "link_coulomb": [c - t for c, t in zip(e["coulomb"]["value"], COULOMB)],
            "separated": e["friction_separated"],
            "coulomb_truth": [t + loop * m for t, m in zip(COULOMB, drive["motor_coulomb"])],
            "mass": e["payload"]["mass_kg"]["value"] - mass,
        }
    return out


def identify_session(tmp_path, scenario, *options, duration=EXCITATION_S):
    """One emulator and `reldyn robot --identify`: (exit code, stdout, stderr, emulator statistics)."""
    s = Session(tmp_path, scenario, watchdog={"max_measurement_age_cycles": HELD_UP_CYCLES})
    s.start_emulator(duration=150)
    try:
        code, stdout, stderr = s.run_robot("--identify", "--out", tmp_path / "identify", "--duration", duration,
                                           "--no-plots", *options, timeout=150)
    finally:
        emulator = s.stop_emulator()
    print(stdout, stderr)
    return s, code, stdout, stderr, emulator


def held_up_ms(s, emulator):
    """The longest hold-up of either process in the session (robot_support.held_up_ms)."""
    return robot_held_up_ms(s.robot_log(), emulator, 1e3 * CYCLE_S)


def session_despite_hold_ups(tmp_path, scenario, *options, duration=EXCITATION_S):
    """identify_session, again (three attempts in all) after a safety stop that followed a hold-up."""
    s, code, stdout, stderr, emulator = identify_session(tmp_path, scenario, *options, duration=duration)
    for attempt in range(2, ATTEMPTS + 1):
        if code != 3 or held_up_ms(s, emulator) <= HELD_UP_MS:
            break
        # The shared test machine held a process up (even at SCHED_FIFO: about 100 ms, again and
        # again, at a load of 10-11), the KRCs then rate the answers as missed: again, only for that.
        print(f"held up for {held_up_ms(s, emulator):.0f} ms (safety stop: {stderr.strip()}): attempt {attempt}")
        s, code, stdout, stderr, emulator = identify_session(tmp_path, scenario, *options, duration=duration)
    return s, code, stdout, stderr, emulator


def target_misses(e, rotors_only=False):
    """Issue #27's targets missed, one line each."""
    misses = []
    for arm in ("A", "B"):
        for j in range(7):
            if abs(e[arm]["armature"][j]) > (0.10 if j < 4 else 0.20):
                misses.append(f"{arm}A{j + 1} rotor inertia {100 * e[arm]['armature'][j]:+.1f} %")
            if rotors_only:
                continue
            if abs(e[arm]["viscous"][j]) > 0.15:
                misses.append(f"{arm}A{j + 1} viscous {100 * e[arm]['viscous'][j]:+.1f} %")
            if abs(e[arm]["coulomb"][j]) > max(0.1, 0.2 * e[arm]["coulomb_truth"][j]):
                misses.append(f"{arm}A{j + 1} Coulomb {e[arm]['coulomb'][j]:+.3f} N·m")
            if abs(e[arm]["link_viscous"][j]) > 0.15:
                misses.append(f"{arm}A{j + 1} link viscous {100 * e[arm]['link_viscous'][j]:+.1f} %")
            if abs(e[arm]["link_coulomb"][j]) > max(0.1, 0.2 * COULOMB[j]):
                misses.append(f"{arm}A{j + 1} link Coulomb {e[arm]['link_coulomb'][j]:+.3f} N·m")
        if not e[arm]["separated"]:
            misses.append(f"{arm}: the torque sensors' fit is missing")
    if abs(e["A"]["mass"]) > 0.05 * CHAIN_KG:
        misses.append(f"A payload {e['A']['mass']:+.4f} kg")
    if abs(e["B"]["mass"]) > 0.02:
        misses.append(f"B payload {e['B']['mass']:+.4f} kg")
    return misses


def test_identification_through_fri_meets_issue_27s_targets(tmp_path):
    scenario = identify_scenario(tmp_path)
    s, code, stdout, stderr, emulator = session_despite_hold_ups(tmp_path, scenario)
    assert code == 0, (stdout, stderr, held_up_ms(s, emulator))
    out = tmp_path / "identify"
    assert "excitation recorded" not in stderr  # a clean end, not a stop message
    result = json.loads((out / "identification.json").read_text())
    identified = yaml.safe_load((out / "identified.yaml").read_text())
    assert identified["arms"]["A"]["payload"]["mass"] > 0
    setup = yaml.safe_load((ROOT / "models" / "dual_lwr4.yaml").read_text())
    e = errors(result, setup)
    print(json.dumps(e, indent=1))
    misses = target_misses(e)
    assert not misses, misses
    # The two passes of `reldyn identify`, through FRI: the small first one with the nominal
    # tracker, then the full one tracked with its fit (identification.json, the stderr line).
    passes = result["excitation"]["passes"]
    assert [(p["pass"], p["outcome"], p["attempt"]) for p in passes] == [("first", "completed", 0), ("full", "completed", 0)]
    assert passes[0]["tracker"] == {"A": "nominal", "B": "nominal"} and passes[0]["bandwidth_share"] == 0.6
    assert passes[0]["duration_s"] == FIRST_PASS_S and abs(passes[0]["amplitude_rad"] - 0.3 * 0.5) < 1e-12
    assert passes[1]["tracker"] == {"A": "first pass", "B": "first pass"} and passes[1]["bandwidth_share"] == 1.0
    assert passes[1]["duration_s"] == EXCITATION_S and passes[1]["max_tracking_error_rad"] < 0.05
    assert result["excitation"]["bandwidth_share"] == 1.0
    assert "identify: first pass recorded" in stderr and "the full pass is tracked with the first pass's fit of both arms" in stderr
    stats = s.robot_stats()
    assert stats["identification"]["passes"] == 2
    assert stats["never_answered"] == []
    assert stats["identification"]["complete"] is True
    assert stats["identification"]["rows"]["A"] == round(EXCITATION_S / CYCLE_S)  # every cycle but the first
    assert stats["identification"]["max_tracking_error_rad"] < 0.05
    assert stats["stopped_by"] is None and not stats["details"]["fault"]



DRAKE = [3.38, 3.38, 3.38, 3.38, 1.32, 1.16, 1.16]  # issue #27: Drake's per-joint rotor estimate, kg·m²
HEAVY = [1.25 * b for b in DRAKE]  # the heavy end of issue #27's range: 4.2 × nominal at A1, 14.5 × at A7


def test_the_heavy_end_of_the_rotor_range_through_fri(tmp_path):
    """Rotors 1.25 × Drake's estimate (the nominal model 3-14 times too light): an 8 s first pass
    with the nominal tracker, its fit, a 12 s full pass tracked with it, every rotor within issue
    #27's targets. (Tracked with the nominal model instead, B's A7 lagged 0.2 rad within 3 s of
    the full pass: the next test.)"""
    scenario = identify_scenario(tmp_path, HEAVY)
    s, code, stdout, stderr, emulator = session_despite_hold_ups(tmp_path, scenario, "--first-pass", 8, duration=12)
    assert code == 0, (stdout, stderr, held_up_ms(s, emulator))
    result = json.loads((tmp_path / "identify" / "identification.json").read_text())
    passes = result["excitation"]["passes"]
    assert [(p["pass"], p["outcome"], p["tracker"]["A"], p["tracker"]["B"]) for p in passes] == [
        ("first", "completed", "nominal", "nominal"), ("full", "completed", "first pass", "first pass")]
    assert passes[1]["max_tracking_error_rad"] < 0.05
    e = errors(result, yaml.safe_load((ROOT / "models" / "dual_lwr4.yaml").read_text()), HEAVY)
    print(json.dumps({arm: {"armature": e[arm]["armature"], "mass": e[arm]["mass"]} for arm in "AB"}, indent=1))
    misses = target_misses(e, rotors_only=True)
    assert not misses, misses


def test_a_runaway_through_fri_is_retried_at_lower_bandwidths_then_stops_safely(tmp_path):
    """The same plant without a first pass: the nominal model's tracker lags (B's A7) past 0.2 rad.
    Each runaway brings both arms back to the centre and the pass runs again at 0.6, then 0.35 of
    the bandwidth, as `reldyn identify` does; a softer tracker lags more, so the last share's runaway
    stops the run: a safety stop, the reason on stderr, nothing written."""
    scenario = identify_scenario(tmp_path, HEAVY)
    s, code, stdout, stderr, emulator = session_despite_hold_ups(tmp_path, scenario, "--first-pass", 0, duration=8)
    assert code == 3, (stdout, stderr)
    assert "ran away" in stderr and ": again at 0.6 of the tracker's bandwidth" in stderr, stderr
    assert ": again at 0.35 of the tracker's bandwidth" in stderr, stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("reldyn: stopped: identify: the excitation ran away") and last.endswith("at 0.35 of the tracker's bandwidth"), last
    assert not (tmp_path / "identify" / "identification.json").exists()
    stats = s.robot_stats()
    assert stats["details"]["fault"] and stats["identification"]["complete"] is False
    assert stats["identification"]["passes"] == 3 and stats["identification"]["bandwidth_share"] == 0.35
    # Between the attempts the arms came back: each runaway stopped its pass short of 0.3 rad.
    assert stats["identification"]["max_tracking_error_rad"] < 0.3
