# The package `reldyn`: everything of the compiled extension reldyn._reldyn (its docstring is the
# package's), and the submodule reldyn.sweep (sweeps on a Dask cluster, imported on demand).
# numpy first: the extension's arrays are numpy arrays, and without it the first call would fail
# deep inside pybind11 instead of here, saying what is missing.
import sys as _sys

try:
    import numpy as _numpy  # noqa: F401
except ImportError as _error:
    raise ImportError(
        "reldyn needs numpy, which this Python (%s) cannot import: install Debian's python3-numpy "
        "(apt-get install python3-numpy) and run /usr/bin/python3, or pip install numpy" % _sys.executable,
        name="numpy") from _error

from . import _reldyn
from ._reldyn import *  # noqa: F401,F403

__doc__ = _reldyn.__doc__
__all__ = [name for name in dir(_reldyn) if not name.startswith("_")]
