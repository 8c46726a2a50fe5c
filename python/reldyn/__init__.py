# The package `reldyn`: everything of the compiled extension reldyn._reldyn (its docstring is the
# package's), and the submodule reldyn.sweep (sweeps on a Dask cluster, imported on demand).
from . import _reldyn
from ._reldyn import *  # noqa: F401,F403

__doc__ = _reldyn.__doc__
__all__ = [name for name in dir(_reldyn) if not name.startswith("_")]
