"""Writing files so that nothing on disk is ever half-written.

Every writer in pedlab goes through here: data goes to a temporary name in the target's own
folder (so the rename stays on one file system and is atomic), then is renamed over the target.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["pedlab_version", "replace_folder", "strict_json", "write_atomic"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file and a rename.

    Args:
        path: The file to write; its folder is created if missing.
        data: Text (written as UTF-8) or bytes.

    Returns:
        The path written.

    Raises:
        IsADirectoryError: If ``path`` is a folder (nothing is written).
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(21, "the output is a folder, not a file", str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data.encode("utf-8") if isinstance(data, str) else data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes it owner-only
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def replace_folder(new: Path, target: Path) -> None:
    """Move the folder ``new`` to ``target`` by renames, replacing any folder already there.

    ``target`` is never seen half-written: it holds the old folder or the new one, complete
    (between the two renames, for an instant, neither). ``new`` gets the permissions a folder
    made with the process's umask would have.
    """
    os.chmod(new, 0o777 & ~_umask())
    if target.exists():
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        target.rename(old)
        new.rename(target)
        shutil.rmtree(old, ignore_errors=True)
    else:
        new.rename(target)


def strict_json(value: Any, *, indent: int | None = 2, sort_keys: bool = False) -> str:
    """``value`` as strict JSON (RFC 8259): NaN and infinities become ``null``.

    Python's ``json`` writes ``NaN`` and ``Infinity``, which strict parsers (browsers'
    ``JSON.parse``, jq, Go, Rust) reject; a report's "no value" is ``null`` instead.
    """
    return json.dumps(_finite(value), indent=indent, sort_keys=sort_keys, allow_nan=False)


def _finite(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(item) for item in value]
    return value


def pedlab_version() -> str:
    """The installed pedlab's version, which every file pedlab writes records (or "unknown")."""
    import importlib.metadata

    try:
        return importlib.metadata.version("pedlab")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"
