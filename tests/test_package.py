"""The package's public face: what `dir()` shows is what importing gives, and nothing more is loaded."""

from __future__ import annotations

import subprocess
import sys

import pytest

import tetherviz

DESIGN_NAMES = ("fly", "optimize", "size_tether", "trim_alpha0", "TrimResult", "SizingResult", "OptimizationResult")


@pytest.mark.parametrize("name", DESIGN_NAMES)
def test_the_design_names_are_listed_beside_the_core_ones_and_resolve(name):
    assert name in dir(tetherviz) and name in tetherviz.__all__
    assert getattr(tetherviz, name) is getattr(tetherviz.design, name)


def test_every_listed_name_resolves():
    missing = [name for name in tetherviz.__all__ if not hasattr(tetherviz, name)]
    assert not missing


def test_listing_the_package_loads_neither_the_design_layer_nor_scipy():
    script = "import sys, tetherviz; names = dir(tetherviz); print('tetherviz.design' in sys.modules, 'scipy' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "False"]


@pytest.mark.parametrize(
    ("package", "name", "heavy"),
    [("study", "run_study", "dask"), ("recording", "load_recording", "rerun"), ("explorer", "serve", "viser")],
)
def test_the_lazily_loading_packages_list_what_they_load_later_without_loading_it(package, name, heavy):
    script = (
        f"import sys, tetherviz.{package} as p; listed = {name!r} in dir(p) and set(p.__all__) <= set(dir(p)); "
        f"print(listed, {heavy!r} in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["True", "False"]
