"""Sweeps through Python and on a Dask cluster (docs/sweeps.md): reldyn.Sweep's records are the
CLI's; `python3 -m reldyn.sweep` on a local cluster of 2 worker processes (127.0.0.1 only) gives
the sweep.json of `reldyn sweep --jobs 2` case by case, resumes a folder the CLI left
interrupted, records crashing and hanging cases as failed, and says so when the scheduler cannot
be reached."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import reldyn
import reldyn.sweep

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from sweep_cases import CASES, cases_of, same_case, same_cases, sweep_file  # noqa: E402

CLI = os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn"))
# distributed 2022.12 on Debian's tornado
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The sweep's file and an uninterrupted `reldyn sweep --jobs 2` of it."""
    folder = tmp_path_factory.mktemp("reference")
    file = sweep_file(folder)
    r = subprocess.run([CLI, "sweep", str(file), "--out", str(folder / "out"), "--jobs", "2", "--no-plots"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return file, folder / "out"


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and 2 worker processes on 127.0.0.1; the workers' temporary folder (where the
    cases write the controller's models) is a test folder."""
    distributed = pytest.importorskip("distributed")
    workers_tmp = tmp_path_factory.mktemp("workers")
    saved = os.environ.get("TMPDIR")
    os.environ["TMPDIR"] = str(workers_tmp)  # inherited by the worker processes
    try:
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None) as c, distributed.Client(c) as client:
            yield c.scheduler_address, client, workers_tmp
    finally:
        if saved is None:
            del os.environ["TMPDIR"]
        else:
            os.environ["TMPDIR"] = saved


def dask_sweep(file, out, scheduler, *args):
    return subprocess.run([sys.executable, "-m", "reldyn.sweep", str(file), "--out", str(out), "--scheduler", scheduler,
                           *map(str, args)], capture_output=True, text=True, timeout=180)


def test_sweep_records_are_the_clis(tmp_path, reference):
    file, out = reference
    s = reldyn.Sweep(str(file))
    assert (s.name, len(s.cases), s.duration) == ("small", CASES, 0.5)
    given = {k: s.cases[5][k] for k in ("index", "name", "link_mass_error", "ft_noise_N", "rate_hz", "delay_cycles")}
    assert given == {"index": 5, "name": "mass+20%_noise0.0N_1000hz", "link_mass_error": 0.2, "ft_noise_N": 0.0,
                     "rate_hz": 1000.0, "delay_cycles": 0.0}
    assert s.hash == json.loads((out / "sweep.json").read_text())["sweep_hash"]
    assert same_case(s.run_case(5, str(tmp_path / "models")), cases_of(out)[5])
    failed = s.failed_record(2, "lost")
    assert failed["failed"] and failed["error"] == "lost" and failed["name"] == s.cases[2]["name"]
    with pytest.raises(reldyn.Error, match="no case 8 in"):
        s.run_case(8, str(tmp_path / "models"))
    assert reldyn.Sweep(str(file), duration=0.4).hash != s.hash
    with pytest.raises(reldyn.Error, match="holds results of another sweep"):
        reldyn.SweepResults(str(out), reldyn.Sweep(str(file), duration=0.4))
    assert reldyn.sweep.worker_hash(str(tmp_path / "missing.yaml"), 0.0).startswith("error on ")


def test_dask_sweep_equals_the_jobs_run(tmp_path, reference, cluster):
    file, out = reference
    r = dask_sweep(file, tmp_path / "out", cluster[0])
    assert r.returncode == 0, r.stderr
    assert "8 of 8 cases to run on tcp://127.0.0.1:" in r.stdout and "0 failed" in r.stdout
    assert same_cases(cases_of(tmp_path / "out"), cases_of(out))
    sweep_hash = json.loads((out / "sweep.json").read_text())["sweep_hash"]
    assert len(list((cluster[2] / f"reldyn-sweep-{sweep_hash}" / "models").glob("*/setup.yaml"))) == 2


def test_dask_resumes_a_folder_the_cli_left(tmp_path, reference, cluster):
    """An interrupted `reldyn sweep` leaves its header and the finished cases' records (see
    tests/cli/test_sweep_jobs.py); the Dask path runs only the others."""
    file, out = reference
    (tmp_path / "out").mkdir()
    lines = (out / "cases.jsonl").read_text().splitlines(keepends=True)
    (tmp_path / "out" / "cases.jsonl").write_text("".join(lines[:4]))
    r = dask_sweep(file, tmp_path / "out", cluster[0])
    assert r.returncode == 0, r.stderr
    assert "3 of 8 cases already recorded" in r.stdout and "5 of 8 cases to run" in r.stdout
    assert sum(line.startswith("mass") for line in r.stdout.splitlines()) == 5
    assert same_cases(cases_of(tmp_path / "out"), cases_of(out))


def test_dask_records_crashing_and_hanging_cases(tmp_path, reference, cluster):
    file, out = reference
    client = cluster[1]
    client.run(os.putenv, "RELDYN_SWEEP_TEST_FAULTS", "0=abort,3=hang")  # the C environment the cases see
    try:
        r = dask_sweep(file, tmp_path / "out", cluster[0], "--case-timeout", 10)  # room for a loaded machine
    finally:
        client.run(os.unsetenv, "RELDYN_SWEEP_TEST_FAULTS")
    assert r.returncode == 0, r.stderr
    got = {c["index"]: c for c in cases_of(tmp_path / "out")}
    assert got[0]["failed"] and got[0]["error"] == "crashed: signal 6 (Aborted)"
    assert got[3]["failed"] and got[3]["error"].startswith("timed out after 10 s")
    assert "2 failed" in r.stdout, [c.get("error") for c in got.values()]
    r = dask_sweep(file, tmp_path / "out", cluster[0], "--retry-failed")
    assert r.returncode == 0, r.stderr
    assert same_cases(cases_of(tmp_path / "out"), cases_of(out))


def test_unreachable_scheduler_is_one_error_line(tmp_path, reference):
    r = dask_sweep(reference[0], tmp_path / "out", "tcp://127.0.0.1:1", "--connect-timeout", 2)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith("reldyn.sweep: error: cannot reach the Dask scheduler at tcp://127.0.0.1:1"), r.stderr
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address=None) as empty:
        r = dask_sweep(reference[0], tmp_path / "out", empty.scheduler_address, "--connect-timeout", 2)
    assert r.returncode == 2 and "has no workers (waited 2 s)" in r.stderr, r.stderr
    r = dask_sweep(ROOT / "missing.yaml", tmp_path / "out", "tcp://127.0.0.1:1")
    assert r.returncode == 2 and "cannot open sweep file" in r.stderr, r.stderr
