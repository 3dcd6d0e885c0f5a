"""The compiled-kernel cache is keyed on the package's sources (sphref/__init__.py)."""
import shutil
from pathlib import Path

import numba

import sphref


def test_cache_folder_follows_every_source_file(tmp_path):
    """An edit to a module that other kernels inline (kernels.py) moves the cache to a new
    folder, so nothing compiled from the old source is reused; an unchanged copy elsewhere
    finds the same folder name."""
    here = Path(sphref.__file__).parent
    copy = tmp_path / "sphref"
    shutil.copytree(here, copy, ignore=shutil.ignore_patterns("__pycache__"))
    name = Path(sphref.compiled_cache_dir(here)).name
    assert Path(sphref.compiled_cache_dir(copy)).name == name
    kernels = copy / "kernels.py"
    kernels.write_text(kernels.read_text() + "\n# an edit\n")
    assert Path(sphref.compiled_cache_dir(copy)).name != name
    assert numba.config.CACHE_DIR == sphref.compiled_cache_dir(here)
