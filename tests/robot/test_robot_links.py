"""The robot side stands alone: `reldyn-robot` and the libraries behind it link none of the
simulator, MuJoCo, EGL/OpenGL, OpenCV or libpng (ldd), and it runs `reldyn robot`'s options."""
import os
import subprocess
from pathlib import Path

import pytest

ROBOT_CLI = Path(os.environ["RELDYN_ROBOT_CLI"])
FORBIDDEN = ("mujoco", "libegl", "libgl", "libopengl", "opencv", "libpng", "reldyn_sim", "reldyn_plant",
             "reldyn_vision.so", "reldyn_emulator", "reldyn_sweep")


def linked(path):
    out = subprocess.run(["ldd", str(path)], capture_output=True, text=True, check=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


@pytest.mark.parametrize("name", ["reldyn-robot", "libreldyn_robot_loop.so", "libreldyn_experiment.so"])
def test_no_simulator_gl_or_opencv(name):
    path = ROBOT_CLI if name == "reldyn-robot" else ROBOT_CLI.parent.parent / "lib" / name
    libraries = linked(path)
    assert any("reldyn" in lib for lib in libraries), libraries  # ldd did read it
    bad = [lib for lib in libraries if any(f in lib.lower() for f in FORBIDDEN)]
    assert not bad, f"{name} links {bad}"


def test_runs_the_robot_options():
    r = subprocess.run([str(ROBOT_CLI), "--help"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0 and "--duration" in r.stdout and "--dry-run" in r.stdout
    r = subprocess.run([str(ROBOT_CLI), "/nonexistent.yaml"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert r.stderr.startswith("reldyn-robot: error: ") and r.stderr.count("\n") == 1, r.stderr
