"""`reldyn sweep` at scale (docs/sweeps.md): cases in parallel child processes with results that
do not depend on --jobs, a journal that survives a killed sweep and resumes it to the very same
sweep.json, crashing and hanging cases recorded as failed without stopping the sweep, and the
heat maps of python/reldyn_plots/sweep.py. Small grids of 0.5 s cases keep it to well under a minute."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from sweep_cases import CASES, same_case, sweep_file  # noqa: E402

CLI = os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn"))


def sweep(*args, env=None, cores=None):
    """`reldyn sweep ARGS`, on the given set of cores if any."""
    return subprocess.run([CLI, "sweep", *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env={**os.environ, **(env or {})}, preexec_fn=cores and (lambda: os.sched_setaffinity(0, cores)))


def journal(out):
    """cases.jsonl: its header and its records (every line must be complete JSON)."""
    lines = (out / "cases.jsonl").read_text().splitlines()
    return json.loads(lines[0]), [json.loads(line) for line in lines[1:]]


def assert_same_sweep(out, reference):
    got, want = (json.loads((d / "sweep.json").read_text()) for d in (out, reference))
    settings = lambda s: {k: v for k, v in s.items() if k not in ("cases", "sweep_file")}  # noqa: E731
    assert settings(got) == settings(want)
    assert [c["index"] for c in got["cases"]] == list(range(CASES))
    for g, w in zip(got["cases"], want["cases"]):
        assert same_case(g, w), g["name"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted --jobs 2 run."""
    folder = tmp_path_factory.mktemp("reference")
    r = sweep(sweep_file(folder), "--out", folder / "out", "--jobs", 2, "--no-plots")
    assert r.returncode == 0, r.stderr
    return folder / "out"


def test_results_do_not_depend_on_jobs(tmp_path, reference):
    r = sweep(sweep_file(tmp_path), "--out", tmp_path / "out", "--jobs", 1, "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "8 of 8 cases to run, 1 at a time" in r.stdout
    assert_same_sweep(tmp_path / "out", reference)  # bit for bit: == on every float (sweep_cases.same_case)
    header, records = journal(reference)
    assert header["cases"] == CASES and header["sweep"] == "small" and len(records) == CASES
    result = json.loads((reference / "sweep.json").read_text())
    assert [g["key"] for g in result["grid"] if len(g["values"]) > 1] == ["link_mass_error", "ft_noise_N", "rate_hz"]
    assert result["sweep_hash"] == header["sweep_hash"] and result["cases_failed"] == 0
    # every case has the metrics table's keys (as `reldyn sim`'s metrics.json) and its grid values
    assert {"force_rms_error_N", "contact_fraction", "diverged", "meets_target", "ft_noise_N"} <= result["cases"][0].keys()
    assert len({c["force_rms_error_N"] for c in result["cases"]}) == CASES  # the cases do differ


def wait_for_records(out, count, process, timeout=60):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        path = out / "cases.jsonl"
        if path.exists() and len(path.read_text().splitlines()) > count:
            return
        assert process.poll() is None, "the sweep ended before it could be interrupted"
        time.sleep(0.05)
    raise AssertionError("no %d records after %g s" % (count, timeout))


def group_is_gone(pgid, timeout=5.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("target,sig", [("group", signal.SIGINT),     # Ctrl-C on a terminal
                                        ("parent", signal.SIGKILL),   # kill -9 of the sweep alone
                                        ("parent", signal.SIGTERM)])  # a batch system's cancel
def test_an_interrupted_sweep_resumes_to_the_same_result(tmp_path, reference, target, sig):
    file, out = sweep_file(tmp_path), tmp_path / "out"
    p = subprocess.Popen([CLI, "sweep", str(file), "--out", str(out), "--jobs", "2", "--no-plots"], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        wait_for_records(out, 2, p)
        os.killpg(p.pid, sig) if target == "group" else os.kill(p.pid, sig)
        _, stderr = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == -sig
    assert group_is_gone(p.pid), "case processes outlived the sweep"
    if sig != signal.SIGKILL:
        assert "interrupted" in stderr and "rerun the same command to resume" in stderr, stderr
    _, records = journal(out)
    assert 2 <= len(records) < CASES
    assert not any(r["failed"] for r in records), "an interrupted case was recorded as failed"
    assert not (out / "sweep.json").exists()

    r = sweep(file, "--out", out, "--jobs", 2, "--no-plots")
    assert r.returncode == 0, r.stderr
    assert f"{len(records)} of {CASES} cases already recorded" in r.stdout
    rows = [line for line in r.stdout.splitlines() if line.startswith("mass")]
    assert len(rows) == CASES - len(records)  # only the missing cases ran
    assert_same_sweep(out, reference)


def test_crashing_and_hanging_cases_are_recorded_as_failed(tmp_path, reference):
    file, out = sweep_file(tmp_path), tmp_path / "out"
    # a case takes ~0.6 s alone; the limit leaves room for a loaded machine
    r = sweep(file, "--out", out, "--jobs", 2, "--case-timeout", 10, "--no-plots",
              env={"RELDYN_SWEEP_TEST_FAULTS": "1=abort,2=hang,5=throw"})
    assert r.returncode == 0, r.stderr
    result = json.loads((out / "sweep.json").read_text())
    assert result["cases_failed"] == 3, [c.get("error") for c in result["cases"]]
    want = {c["index"]: c for c in json.loads((reference / "sweep.json").read_text())["cases"]}
    errors = {1: "crashed: signal 6 (Aborted)", 2: "timed out after 10 s", 5: "test fault of case 5"}
    for c in result["cases"]:
        if c["index"] in errors:
            assert c["failed"] and not c["meets_target"] and errors[c["index"]] in c["error"], c
            assert c["name"] == want[c["index"]]["name"] and "force_rms_error_N" not in c
        else:
            assert same_case(c, want[c["index"]])
    assert r.stdout.count("  failed: ") == 3 and "timed out after 10 s" in r.stdout

    r = sweep(file, "--out", out, "--jobs", 2, "--no-plots")  # a rerun keeps them
    assert r.returncode == 0 and "8 of 8 cases already recorded" in r.stdout and "3 failed" in r.stdout
    r = sweep(file, "--out", out, "--jobs", 2, "--no-plots", "--retry-failed")
    assert r.returncode == 0, r.stderr
    assert "0 failed" in r.stdout
    assert_same_sweep(out, reference)


def test_a_folder_of_another_sweep_is_refused(tmp_path, reference):
    file = sweep_file(tmp_path)
    r = sweep(file, "--out", reference, "--duration", 0.4, "--no-plots")
    assert r.returncode == 2
    assert r.stderr.startswith("reldyn: error: ") and "holds results of another sweep" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1

    # a record cut short by a kill in mid-write is dropped, and the case runs again; without
    # --jobs, as many at a time as the sweep may use cores
    out = tmp_path / "out"
    out.mkdir()
    lines = (reference / "cases.jsonl").read_text().splitlines(keepends=True)
    (out / "cases.jsonl").write_text("".join(lines[:4]) + lines[4][:50])
    r = sweep(file, "--out", out, "--no-plots", cores={0})
    assert r.returncode == 0, r.stderr
    assert "3 of 8 cases already recorded" in r.stdout and "5 of 8 cases to run, 1 at a time" in r.stdout
    assert_same_sweep(out, reference)

    (out / "cases.jsonl").write_text(lines[0] + "not json\n")
    r = sweep(file, "--out", out, "--no-plots")
    assert r.returncode == 2 and "cases.jsonl line 2 is not a case record of sweep 'small'" in r.stderr, r.stderr


@pytest.mark.parametrize("option,message", [(["--jobs", "-1"], "--jobs must be >= 1"),
                                            (["--case-timeout", "0"], "--case-timeout must be > 0"),
                                            (["--duration", "-1"], "--duration must be > 0")])
def test_bad_options_exit_2(tmp_path, option, message):
    r = sweep(sweep_file(tmp_path), "--out", tmp_path / "out", *option)
    assert r.returncode == 2 and r.stderr.startswith("reldyn: error: ") and message in r.stderr, r.stderr


def test_heat_maps_per_pair_of_axes(tmp_path, reference):
    out = tmp_path / "out"
    out.mkdir()
    (out / "sweep.json").write_text((reference / "sweep.json").read_text())
    plot = ["/usr/bin/python3", "-m", "reldyn_plots.sweep", str(out)]
    env = {**os.environ, "PYTHONPATH": str(ROOT / "python")}
    r = subprocess.run(plot + ["--metric", "force_rms_error_N", "--metric", "diverged"], capture_output=True,
                       text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    axes = ["link_mass_error", "ft_noise_N", "rate_hz"]
    pairs = [(a, b) for i, a in enumerate(axes) for b in axes[i + 1:]]
    want = {f"heatmap_{m}__{a}__{b}.png" for m in ("force_rms_error_N", "diverged") for a, b in pairs}
    assert {p.name for p in (out / "plots").iterdir()} == want
    assert all((out / "plots" / name).stat().st_size > 20000 for name in want)
    assert (out / "sweep.png").stat().st_size > 20000
    r = subprocess.run(plot + ["--metric", "name"], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode != 0 and "'name' is not a numeric key of the cases" in r.stderr
