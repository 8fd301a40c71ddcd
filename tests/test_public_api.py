"""Every name a package exports in ``__all__`` exists, and ``__all__`` is sorted."""

from __future__ import annotations

import importlib

import pytest

PACKAGES = [
    "common",
    "world",
    "biped",
    "biped.pedestrian",
    "biped.swing",
    "biped.walk",
    "robot",
    "estimation",
    "control",
    "validation",
]
WITH_ERRORS = ["world", "biped", "robot", "estimation", "control", "validation"]


@pytest.mark.parametrize("package", PACKAGES)
def test_every_name_in_all_imports(package: str) -> None:
    module = importlib.import_module(package)
    exported = getattr(module, "__all__", None)
    assert isinstance(exported, list)
    missing = [name for name in exported if not hasattr(module, name)]
    assert missing == []


@pytest.mark.parametrize("package", PACKAGES)
def test_all_is_sorted_and_unique(package: str) -> None:
    # isort-style, as ruff's RUF022 keeps it: CONSTANTS, then Classes, then functions.
    def key(name: str) -> tuple[int, str]:
        return (0 if name.isupper() else 1 if name[0].isupper() else 2, name)

    exported = importlib.import_module(package).__all__
    assert exported == sorted(set(exported), key=key)


@pytest.mark.parametrize("package", WITH_ERRORS)
def test_package_errors_share_one_base(package: str) -> None:
    errors = importlib.import_module(f"{package}.errors")
    classes = [
        obj
        for obj in vars(errors).values()
        if isinstance(obj, type)
        and issubclass(obj, Exception)
        and obj.__module__ == errors.__name__
    ]
    roots = [cls for cls in classes if not any(base in classes for base in cls.__mro__[1:])]
    assert len(roots) == 1
    assert all(issubclass(cls, roots[0]) for cls in classes)
