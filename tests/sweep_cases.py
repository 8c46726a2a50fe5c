"""What the two sweep suites (tests/cli/test_sweep_jobs.py, tests/python/test_sweep_dask.py) share:
the small sweep they run and how two runs' records must agree."""
import json
import math
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASES = 8
WALL_CLOCK = {"realtime_factor"}  # the only values allowed to differ between runs
# A RELDYN_NATIVE_ARCH build agrees between processes to rounding only: with AVX, Eigen's loops
# over dynamic-size vectors start at address-dependent offsets of their 16-byte aligned blocks,
# which reorders sums (docs/performance.md). The default build agrees bit for bit.
NATIVE_ARCH = os.environ.get("RELDYN_NATIVE_ARCH") == "1"


def sweep_file(folder):
    """Eight 0.5 s cases of Experiment 1: two mass errors x two noise levels x two rates."""
    path = folder / "small.yaml"
    path.write_text(f"""sweep: small
scenario: {ROOT / 'scenarios' / 'chain_cleaning.yaml'}
configuration: default
duration_s: 0.5
settle_s: 0.2
grid:
  link_mass_error: [-0.2, 0.2]
  ft_noise_N: [0.0, 0.5]
  rate_hz: [125, 1000]
""")
    return path


def cases_of(out):
    """The case records of OUT/sweep.json."""
    return json.loads((out / "sweep.json").read_text())["cases"]


def _agree(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_agree(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(map(_agree, a, b))
    if NATIVE_ARCH and isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return a == b


def same_case(got, want):
    """Two records of one case agree, wall-clock values aside: == on every float (1e-9 relative
    in a RELDYN_NATIVE_ARCH build)."""
    strip = lambda case: {k: v for k, v in case.items() if k not in WALL_CLOCK}  # noqa: E731
    return _agree(strip(got), strip(want))


def same_cases(got, want):
    return len(got) == len(want) and all(map(same_case, got, want))
