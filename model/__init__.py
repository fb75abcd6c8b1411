"""THSA physics model (paper sections 2-3, parameters Table 2) and its compiled simulator.

The compiled functions are cached by numba (``cache=True``), whose index is keyed on the source file
of each function alone: the kernel (model/drivetrain.py) and the adaptive solver (model/adaptive.py)
inline the force laws of model/components/ and the implicit step of model/linear_implicit.py, so an
edit there, or a ``git pull`` that changes only those files, left the old machine code in use
(halving the torque limiter's slip torque in components/gearbox.py did not move the jam's detection
until the cache was cleared). The cache therefore lives in a directory named after a hash of every
source file of this package: any change to the model's code compiles afresh, and unchanged code
keeps its cache. Under ``NUMBA_CACHE_DIR`` if set, else the package's ``__pycache__``; the caches of
other versions of the sources are removed once unused for a week.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

_STALE_S = 7 * 86400          # an unused cache of other sources is removed after this long


def _source_hash(root: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _set_numba_cache_dir() -> None:
    import numba

    root = Path(__file__).resolve().parent
    base = Path(os.environ.get("NUMBA_CACHE_DIR") or root / "__pycache__")
    mine = base / f"thsa-model-{_source_hash(root)}"
    numba.config.CACHE_DIR = str(mine)
    try:
        if mine.is_dir():
            os.utime(mine)        # its mtime says when it was last used (the tidy-up below reads it)
        for old in base.glob("thsa-model-*"):
            if old != mine and time.time() - old.stat().st_mtime > _STALE_S:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:               # an unreadable or vanished cache directory: nothing to tidy
        pass


_set_numba_cache_dir()
