"""What the CLI's test files share: where the CLI is, running it, and the one-line error contract."""
import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn"))


def run(*args, cwd=ROOT, timeout=300):
    return subprocess.run([CLI, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def expect_error(r, *parts):
    """Status 2 and one `reldyn: error:` line holding every part, and no C++ name; returns the line."""
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("reldyn: error: "), r.stderr
    for p in parts:
        assert p in lines[0], (p, lines[0])
    assert "::" not in lines[0], lines[0]
    return lines[0]
