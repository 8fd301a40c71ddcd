"""The README's Python example runs as it is written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_python_example_runs(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Use it from Python", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the section holds one Python block"
    monkeypatch.chdir(ROOT)
    exec(compile(blocks[0], "README.md", "exec"), {"__name__": "readme"})
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2
    scans, persons = re.match(r"(\d+) scans at [\d.]+ Hz, (\d+) persons", lines[0]).groups()
    assert int(scans) > 100 and int(persons) >= 1
    assert lines[1].split()[0] in ("goal", "collision", "walker", "furniture", "timeout")
    assert lines[1].endswith("crossing ahead")
