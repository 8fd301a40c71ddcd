"""Package faces whose names load on first use (PEP 562), declared once in a type stub.

A package's ``__init__.pyi`` lists its public names as plain imports
(``from estimation.tracker import MultiPersonTracker``) and its ``__all__``; type checkers and
editors read it as they read any stub. Its ``__init__.py`` calls :func:`attach_stub`, which
reads those imports and loads a name's module only when the name is first asked for — the
convention of Scientific Python's SPEC 1 (``lazy_loader.attach_stub``). So
``from estimation import MultiPersonTracker`` loads the tracker's modules and none of the
body simulator's (placo, CasADi, pinocchio, trimesh), which a user tracking a log never needs.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["attach_stub"]


def _stub_names(stub: Path) -> tuple[dict[str, tuple[str, str]], list[str]]:
    """The stub's imported names (name → (module, name there)) and its ``__all__``."""
    tree = ast.parse(stub.read_text(encoding="utf-8"), filename=str(stub))
    names: dict[str, tuple[str, str]] = {}
    listed: list[str] | None = None
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                names[alias.asname or alias.name] = (node.module, alias.name)
        elif isinstance(node, ast.Assign) and any(
            isinstance(target, ast.Name) and target.id == "__all__" for target in node.targets
        ):
            listed = list(ast.literal_eval(node.value))
    if listed is None:
        raise ImportError(f"{stub} has no literal __all__")
    unknown = sorted(set(listed) - set(names))
    if unknown:
        raise ImportError(f"{stub}: __all__ names {unknown} that it does not import")
    return names, listed


def attach_stub(
    package: str, init_file: str
) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``__getattr__``, ``__dir__`` and ``__all__`` for a package from its ``__init__.pyi``.

    Args:
        package: The package's ``__name__``.
        init_file: Its ``__file__`` (the stub beside it is read).

    Returns:
        The module-level ``__getattr__`` (a public name loads its module once; a submodule
        name imports the submodule), ``__dir__`` and ``__all__`` as the stub lists it.

    Raises:
        ImportError: If the stub has no literal ``__all__`` or lists a name it does not import.
    """
    names, listed = _stub_names(Path(init_file).with_suffix(".pyi"))

    def __getattr__(name: str) -> Any:  # noqa: N807 (the PEP 562 hook's own name)
        module = sys.modules[package]
        if name in names:
            source, original = names[name]
            value = getattr(importlib.import_module(source), original)
            setattr(module, name, value)
            return value
        if importlib.util.find_spec(f"{package}.{name}") is not None:
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:  # noqa: N807
        return sorted(set(listed) | set(vars(sys.modules[package])))

    return __getattr__, __dir__, listed
