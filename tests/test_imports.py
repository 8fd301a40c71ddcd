"""Package faces: light to import, every public name loadable, declared once in a stub."""

from __future__ import annotations

import importlib
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from common.lazy import attach_stub

PACKAGES = ["common", "world", "biped", "robot", "estimation", "control", "validation"]
BODY_SIMULATOR = ["placo", "casadi", "pinocchio", "trimesh"]


def _loaded_after(code: str) -> list[str]:
    report = f"print(' '.join(m for m in {BODY_SIMULATOR!r} if m in sys.modules))"
    probe = f"import sys\n{code}\n{report}"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return done.stdout.split()


@pytest.mark.parametrize("package", ["world", "estimation", "control"])
def test_the_tracker_and_the_controllers_load_none_of_the_body_simulator(package: str) -> None:
    # Every public name, as a user of the package would import them.
    code = f"import {package}\nfor name in {package}.__all__: getattr({package}, name)"
    assert _loaded_after(code) == []


def test_reading_and_tracking_a_log_loads_none_of_the_body_simulator() -> None:
    assert (
        _loaded_after("import robot.recording, validation.cli.track, validation.reports.tracks")
        == []
    )


def test_the_body_simulator_is_still_one_import_away() -> None:
    assert _loaded_after("from biped import Walker") == BODY_SIMULATOR


@pytest.mark.parametrize("package", PACKAGES)
def test_a_public_name_loads_on_first_use_and_an_unknown_one_is_named(package: str) -> None:
    module = importlib.import_module(package)
    name = module.__all__[0]
    source = getattr(module, name)
    assert vars(module)[name] is source  # loaded once, then an ordinary attribute
    assert set(module.__all__) <= set(dir(module))
    with pytest.raises(AttributeError, match=rf"module '{package}' has no attribute 'nothing'"):
        _ = module.nothing


def test_a_stub_that_lists_a_name_it_does_not_import_is_refused(tmp_path: Path) -> None:
    init = tmp_path / "__init__.py"
    (tmp_path / "__init__.pyi").write_text(
        textwrap.dedent("""
            from math import pi
            __all__ = ["pi", "tau"]
        """)
    )
    with pytest.raises(ImportError, match=r"__all__ names \['tau'\] that it does not import"):
        attach_stub("anything", str(init))


LAYERS = ["common", "world", "biped", "robot", "estimation", "control", "validation"]
"""Lowest first: a package imports only the packages below it (and itself)."""


def _imported_packages(path: Path) -> set[str]:
    import ast

    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module.split(".")[0])
    return found & set(LAYERS)


@pytest.mark.parametrize("package", LAYERS)
def test_no_import_runs_upward(package: str) -> None:
    root = Path(__file__).resolve().parents[1] / package
    above = set(LAYERS[LAYERS.index(package) + 1 :])
    upward = {
        f"{path.relative_to(root.parent)} imports {', '.join(sorted(bad))}"
        for path in sorted(root.rglob("*.py*"))
        if path.suffix in (".py", ".pyi") and (bad := _imported_packages(path) & above)
    }
    assert upward == set()


def test_numba_loads_only_when_a_compiled_path_first_runs() -> None:
    # The CLI, every package face and the modules with kernels import without numba (its
    # import costs about a second); the first cut, cast, detection or filter step loads it.
    probe = textwrap.dedent("""
        import sys
        import validation.cli, biped.section, robot.laser, estimation.tracker, common.kernels
        for package in ("world", "estimation", "control"):
            module = __import__(package)
            for name in module.__all__:
                getattr(module, name)
        before = "numba" in sys.modules
        import numpy as np
        from estimation.kalman import LegFilter
        LegFilter(np.zeros(2), 0.0).predict(0.1)
        print(before, "numba" in sys.modules)
    """)
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "True"]
