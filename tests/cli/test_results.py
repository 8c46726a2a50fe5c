"""What `reldyn sim` reports (issue #26): a run that diverged or was unstable never reads as a good
one (null errors, diverged_at_s, stable, the scenario's targets), no silent data loss (--run
merges into an earlier folder, --no-render makes no render folder), the same case gives the same
bits through `reldyn sim` and `reldyn sweep`, and the options a person can get wrong say so."""
import json
import os
import subprocess
from pathlib import Path

import pytest

from cli_support import CLI, ROOT, expect_error, run  # noqa: E402
SETUP = ROOT / "models" / "dual_lwr4.yaml"






def metrics(out):
    return {m["name"]: m for m in json.loads((out / "metrics.json").read_text())["runs"]}


def scenario_copy(tmp_path, name="chain_cleaning.yaml", changes=(), file="s.yaml"):
    """A copy of scenarios/NAME with (old, new) text replacements, its setup path made absolute."""
    text = (ROOT / "scenarios" / name).read_text().replace("setup: ../models/dual_lwr4.yaml", f"setup: {SETUP}")
    for old, new in changes:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / file
    path.write_text(text)
    return path


# ---- a failed run never reads as a good one ---------------------------------------------------

def test_a_diverged_run_has_null_errors_and_says_when(tmp_path):
    """The paper's configuration diverges within 0.4 s, before the statistics window: its errors
    are null (not 0.0), diverged_at_s says when, it is unstable, misses its targets, and is
    marked as expected to (its configuration's `expected: fail`)."""
    out = tmp_path / "d"
    r = run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "paper_125hz_none", "--duration", "1",
            "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    m = metrics(out)["paper_125hz_none"]
    assert m["diverged"] and 0.0 < m["diverged_at_s"] < 1.0
    for key in ("force_mean_N", "force_rms_error_N", "force_sensor_mean_N", "position_rms_error_m",
                "position_max_error_m", "orientation_rms_error_rad", "contact_fraction"):
        assert m[key] is None, (key, m[key])
    assert m["stable"] is False and m["unstable_reason"].startswith("diverged at")
    assert m["targets_met"] is False and m["targets_missed"][0].startswith("diverged at")
    assert m["expected"] == "fail"
    row = next(line for line in r.stdout.splitlines() if line.startswith("paper_125hz_none"))
    assert "missed, as expected" in row and "DIVERGED at" in row, row
    assert "0.00" not in row.split("missed")[0].split("10.00", 1)[1].split("m ")[0], row  # no 0.00 errors
    assert "1 miss them as expected" in r.stdout


def test_a_run_at_the_torque_limits_is_unstable(tmp_path):
    """Experiment 1 at 1 kHz on a plant with 4x the rotor inertia (plant.scale.armature: 4; over
    20 s: 14 N force RMS, 76 % contact, torques at a limit 28 % of the time, no divergence), with
    the earlier 1 kHz gains (K_p 4000, K_v 126: the default's K_p 3000, K_v 70 hold this plant).
    The first 1.5 s already clamp the torques in more than 1 % of the cycles: stable false, and the
    summary says UNSTABLE and MISSED (the run is not expected to fail). Without the observer's
    disturbance compensation, which holds this plant (1.04 N force RMS over the same 1.5 s)."""
    out = tmp_path / "u"
    scenario = scenario_copy(tmp_path, changes=[("  drive: true ", "  scale: {armature: 4}\n  drive: true "),
                                                ("    kp: [3000, 0, 3000, 3000, 3000, 3000]\n    kv: [70, 0, 70, 70, 70, 70]",
                                                 "    kp: [4000, 0, 4000, 4000, 4000, 4000]\n    kv: [126, 0, 126, 126, 126, 126]"),
                                                ("    disturbance_compensation: true\n    yield_damping: 50\n  # Ours before",
                                                 "    disturbance_compensation: false\n    yield_damping: 50\n  # Ours before")])
    r = run("sim", scenario, "--out", out, "--run", "default_1khz_1000hz_none", "--duration", "1.5", "--no-render",
            "--no-plots")
    assert r.returncode == 0, r.stderr
    m = metrics(out)["default_1khz_1000hz_none"]
    assert not m["diverged"], m["failure"]
    assert m["plant_scale"]["armature"] == 4.0
    assert m["saturated_fraction"] > 0.01
    assert m["stable"] is False and "torques at a limit in" in m["unstable_reason"], m["unstable_reason"]
    assert m["targets_met"] is False and m["targets_missed"][0].startswith("unstable: torques at a limit")
    assert m["expected"] == "pass"
    row = next(line for line in r.stdout.splitlines() if line.startswith("default_1khz_1000hz_none"))
    assert " MISSED " in row and "UNSTABLE: torques at a limit" in row, row
    assert "1 MISS them" in r.stdout


def test_targets_are_data_and_strict(tmp_path):
    """targets: per rate or one number; a rate without a limit, an unknown key and a fraction
    above 1 are errors naming the key."""
    bad = [("contact_fraction_min: 0.99", "contact_fraction_min: 1.5", "'targets.contact_fraction_min' must be in [0, 1]"),
           ("contact_fraction_min: 0.99", "contact_fraction_mn: 0.99", "'targets.contact_fraction_mn' is not a known key"),
           ("force_rms_error_max_N: {125: 1.5, 1000: 1.0}", "force_rms_error_max_N: {125: 1.5}",
            "'targets.force_rms_error_max_N' has no limit for 1000 Hz (run default_1khz_1000hz_none)"),
           ("force_rms_error_max_N: {125: 1.5, 1000: 1.0}", "force_rms_error_max_N: {}", "'targets.force_rms_error_max_N'"),
           ("reference_travel_min_m: 0.1", "reference_travel_min_m: 0.1\n  contact_onset_peak_max_N: 15",
            "applies to a task sequence only"),
           ("  - {configuration: default, rate_hz: 125, disturbance: by_hand}",
            "  - {configuration: default, rate_hz: 125, disturbance: by_hand, expected: maybe}", "'runs[1].expected'")]
    for old, new, message in bad:
        scenario = scenario_copy(tmp_path, changes=[(old, new)])
        expect_error(run("sim", scenario, "--out", tmp_path / "out", "--no-render", "--no-plots"), message)


def test_a_run_that_misses_a_target_names_it(tmp_path):
    """A target the run misses is listed with its value and limit; the undisturbed run is not held
    to the travel target."""
    out = tmp_path / "t"
    scenario = scenario_copy(tmp_path, changes=[("settle_s: 3", "settle_s: 1.5"),
                                                ("force_rms_error_max_N: {125: 1.5, 1000: 1.0}",
                                                 "force_rms_error_max_N: {125: 0.01, 1000: 1.0}")])
    r = run("sim", scenario, "--out", out, "--run", "default_125hz_none", "--duration", "2", "--no-render",
            "--no-plots")
    assert r.returncode == 0, r.stderr
    m = metrics(out)["default_125hz_none"]
    assert m["stable"] and not m["diverged"]
    assert m["targets_met"] is False and len(m["targets_missed"]) == 1, m["targets_missed"]
    assert m["targets_missed"][0].startswith("force RMS error ") and m["targets_missed"][0].endswith("> 0.01 N")
    assert "MISSED" in r.stdout and ", 1 MISS them" in r.stdout


# ---- no silent data loss --------------------------------------------------------------------

def test_run_into_a_folder_keeps_the_other_runs(tmp_path):
    """--run R into a folder with other runs replaces R's entry and log only; log.csv stays the
    log of metrics.json's first run; a folder of another scenario is refused."""
    out = tmp_path / "m"
    short = ["--duration", "0.2", "--no-render", "--no-plots"]
    assert run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "default_125hz_none",
               "--run", "default_125hz_horizontal", *short).returncode == 0
    first = metrics(out)
    horizontal_log = (out / "log_default_125hz_horizontal.csv").read_bytes()
    assert (out / "log.csv").read_bytes() == (out / "log_default_125hz_none.csv").read_bytes()
    r = run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "default_125hz_vertical", *short)
    assert r.returncode == 0, r.stderr
    r = run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "default_125hz_none",
            "--duration", "0.3", "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    merged = json.loads((out / "metrics.json").read_text())["runs"]
    assert [m["name"] for m in merged] == ["default_125hz_none", "default_125hz_horizontal", "default_125hz_vertical"]
    assert merged[0]["duration_s"] == 0.3                          # replaced
    assert merged[1] == first["default_125hz_horizontal"]          # kept as it was
    assert (out / "log_default_125hz_horizontal.csv").read_bytes() == horizontal_log
    assert (out / "log.csv").read_bytes() == (out / "log_default_125hz_none.csv").read_bytes()
    rows = (out / "log_default_125hz_none.csv").read_text().splitlines()
    assert abs(float(rows[-1].split(",")[0]) - 0.3) < 0.01        # the new log
    expect_error(run("sim", "scenarios/cabinet_doors.yaml", "--out", out, "--run", "default_JR_125hz", *short),
                 "holds the runs of scenario \"chain_cleaning\"")
    assert [m["name"] for m in json.loads((out / "metrics.json").read_text())["runs"]] == [m["name"] for m in merged]


def test_no_render_makes_no_render_folder(tmp_path):
    out = tmp_path / "n"
    r = run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "default_125hz_none", "--duration", "0.2",
            "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert not (out / "render").exists() and not (out / "plots").exists()
    assert "renders:" not in r.stdout and "metrics:" in r.stdout


def test_a_sweep_case_gives_the_same_bits_through_sim(tmp_path):
    """One case of a drive-train sweep (rotors x2, the KRC's stiffness and 2 cycles of latency)
    and the same plant written into the scenario: every metric but the run's name, how the plant
    is described and the wall clock is the same to the last bit."""
    sweep = tmp_path / "one.yaml"
    sweep.write_text(f"""sweep: one
scenario: {ROOT / 'scenarios' / 'cabinet_doors.yaml'}
configuration: {{125: default, 1000: default_1khz}}
duration_s: 0.6
settle_s: 0.2
grid:
  plant_armature_scale: [2]
  plant_krc_stiffness: [100]
  command_latency_cycles: [2]
  rate_hz: [1000]
""")
    r = run("sweep", sweep, "--out", tmp_path / "sw", "--no-plots", "--jobs", "1")
    assert r.returncode == 0, r.stderr
    (case,) = json.loads((tmp_path / "sw" / "sweep.json").read_text())["cases"]
    assert not case["failed"], case.get("error")
    scenario = scenario_copy(tmp_path, "cabinet_doors.yaml", [
        ("duration_s: 20\nsettle_s: 3", "duration_s: 0.6\nsettle_s: 0.2"),
        ("  drive: true ", "  scale: {armature: 2}\n  robot_controller: {stiffness: 100, latency_cycles: 2}\n  drive: true "),
        ("  - {configuration: default_1khz, rate_hz: 1000, jacobian: relative, name: default_JR_1000hz}",
         "  - {configuration: default_1khz, rate_hz: 1000, name: default_JR_1000hz}")])
    r = run("sim", scenario, "--out", tmp_path / "sim", "--run", "default_JR_1000hz", "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    sim = metrics(tmp_path / "sim")["default_JR_1000hz"]
    assert not sim["diverged"] and sim["contact_fraction"] > 0.9
    differ = {k: (sim[k], case[k]) for k in sim if sim[k] != case[k]}
    assert set(differ) <= {"name", "realtime_factor"}, differ


def heavy_rotor_model(folder):
    """The setup with twice the nominal rotor inertias on every joint: a controller model that differs from
    the plant's (the default 125 Hz configuration adds half of them to its A_i)."""
    text = SETUP.read_text().replace("urdf: lwr4_", f"urdf: {SETUP.parent}/lwr4_")
    nominal = "armature: [1.0, 1.0, 0.6, 0.6, 0.3, 0.1, 0.1]"
    assert text.count(nominal) == 2
    path = folder / "heavy_rotors.yaml"
    path.write_text(text.replace(nominal, "armature: [2.0, 2.0, 1.2, 1.2, 0.6, 0.2, 0.2]"))
    return path


def test_a_sweep_with_a_model_setup_gives_the_bits_of_sim_with_it(tmp_path):
    """`model_setup` in a sweep file (relative to it) and `reldyn sweep --model-setup` give the controller its
    model from that file, the plant staying the scenario's: the case equals `reldyn sim --model-setup` to the
    last bit, and differs from the same sweep without it."""
    model = heavy_rotor_model(tmp_path)
    body = f"""scenario: {ROOT / 'scenarios' / 'chain_cleaning.yaml'}
configuration: default
duration_s: 0.6
settle_s: 0.2
grid:
  rate_hz: [125]
"""
    (tmp_path / "with.yaml").write_text("sweep: with\nmodel_setup: heavy_rotors.yaml\n" + body)
    (tmp_path / "without.yaml").write_text("sweep: without\n" + body)
    cases = {}
    for name, extra in (("with", []), ("without", []), ("option", ["--model-setup", model])):
        r = run("sweep", tmp_path / ("without.yaml" if name == "option" else name + ".yaml"), "--out", tmp_path / name,
                "--no-plots", "--jobs", "1", *extra)
        assert r.returncode == 0, r.stderr
        result = json.loads((tmp_path / name / "sweep.json").read_text())
        (cases[name],) = result["cases"]
        assert not cases[name]["failed"], cases[name].get("error")
        assert (result["model_setup"] is None) == (name == "without"), result["model_setup"]
    scenario = scenario_copy(tmp_path, changes=[("duration_s: 20\nsettle_s: 3", "duration_s: 0.6\nsettle_s: 0.2")])
    r = run("sim", scenario, "--out", tmp_path / "sim", "--run", "default_125hz_none", "--model-setup", model,
            "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    sim = metrics(tmp_path / "sim")["default_125hz_none"]
    assert not sim["diverged"]
    for name in ("with", "option"):
        differ = {k: (sim[k], cases[name][k]) for k in sim if sim[k] != cases[name][k]}
        assert set(differ) <= {"name", "realtime_factor", "model_setup"}, (name, differ)
    assert cases["without"]["force_rms_error_N"] != cases["with"]["force_rms_error_N"]
    # a folder of the sweep without a model setup is not resumed with one
    expect_error(run("sweep", tmp_path / "without.yaml", "--out", tmp_path / "without", "--model-setup", model),
                 "another sweep")
    expect_error(run("sweep", tmp_path / "without.yaml", "--out", tmp_path / "bad", "--model-setup", tmp_path / "none.yaml"),
                 "model_setup", "none.yaml")


# ---- options a person can get wrong -------------------------------------------------------------

def test_negative_snapshots_are_rejected(tmp_path):
    expect_error(run("sim", "scenarios/chain_cleaning.yaml", "--out", tmp_path / "o", "--snapshots", "-1"),
                 "--snapshots must be >= 0")
    expect_error(run("sim", "scenarios/chain_cleaning.yaml", "--out", tmp_path / "o", "--video", "--no-render"),
                 "--video", "--no-render")
    assert not (tmp_path / "o").exists()


def test_a_duration_shorter_than_settle_s_is_a_warning_with_the_window_it_uses(tmp_path):
    out = tmp_path / "w"
    r = run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "default_125hz_none", "--duration", "0.4",
            "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip() == ("reldyn: warning: --duration 0.4 s is not longer than the scenario's settle_s (3 s): "
                                "the statistics are taken after 0.2 s (half the duration)")
    m = metrics(out)["default_125hz_none"]
    assert (m["duration_s"], m["settle_s"]) == (0.4, 0.2)
    r = run("sim", "scenarios/chain_cleaning.yaml", "--out", out, "--run", "default_125hz_none", "--duration", "3.5",
            "--no-render", "--no-plots")
    assert r.returncode == 0 and "warning" not in r.stderr, r.stderr
