"""Writing files so that nothing on disk is ever half-written.

Every writer in pedlab goes through here: data goes to a temporary name in the target's own
folder (so the rename stays on one file system and is atomic), then is renamed over the target.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

__all__ = ["replace_folder", "write_atomic"]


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
