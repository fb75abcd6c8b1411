"""The compiled model's cache follows every source file of the model (model/__init__.py).

numba keys a cached function on its own file only, while the kernel and the adaptive solver inline the
force laws of model/components/ and the implicit step: the cache directory is named after a hash of all
of them, so an edit to any one compiles afresh.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numba

import thsa_verify.model as model_pkg
from thsa_verify.model import _source_hash


def test_the_cache_directory_is_named_after_every_model_source(tmp_path):
    root = Path(model_pkg.__file__).resolve().parent
    assert Path(numba.config.CACHE_DIR).name == f"thsa-model-{_source_hash(root)}"
    copy = tmp_path / "model"
    shutil.copytree(root, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = _source_hash(copy)
    assert before == _source_hash(root)
    gearbox = copy / "components" / "gearbox.py"           # a force law the kernel inlines, not its own file
    gearbox.write_text(gearbox.read_text().replace("t_out = math.copysign(T_tl, t)", "t_out = math.copysign(0.5 * T_tl, t)"))
    assert _source_hash(copy) != before
