"""Atomic writes: a failed write leaves the old file and no temporary file behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from common.files import replace_folder, write_atomic


class _Boom(Exception):
    pass


class _FailingText(str):
    def encode(self, *args: object, **kwargs: object) -> bytes:  # type: ignore[override]
        raise _Boom


def test_write_atomic_writes_text_and_bytes(tmp_path: Path) -> None:
    write_atomic(tmp_path / "a" / "t.txt", "héllo")
    write_atomic(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "a" / "t.txt").read_text(encoding="utf-8") == "héllo"
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "t.txt"
    write_atomic(target, "old")
    with pytest.raises(_Boom):
        write_atomic(target, _FailingText("new"))
    assert target.read_text(encoding="utf-8") == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.txt"]


def test_replace_folder_swaps_the_whole_folder(tmp_path: Path) -> None:
    target, new = tmp_path / "meshes", tmp_path / "staging"
    target.mkdir()
    (target / "old.stl").write_text("o")
    new.mkdir()
    (new / "new.stl").write_text("n")
    replace_folder(new, target)
    assert sorted(p.name for p in target.iterdir()) == ["new.stl"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["meshes"]


def test_strict_json_writes_null_where_python_writes_nan() -> None:
    import json
    import math

    from common.files import strict_json

    value = {"a": math.nan, "b": [1.5, math.inf, -math.inf], "c": (True, None, "x", 2)}
    text = strict_json(value)
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": None, "b": [1.5, None, None], "c": [True, None, "x", 2]}
    assert strict_json({"x": 0.1}, indent=None) == json.dumps({"x": 0.1})
