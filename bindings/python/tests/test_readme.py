"""The README's Python examples run as written."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_examples_run(capsys, monkeypatch):
    monkeypatch.chdir(README.parents[2])  # the examples use paths from the project root
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 2
    for i, block in enumerate(blocks):
        exec(compile(block, f"{README.name} example {i + 1}", "exec"), {})
    out = capsys.readouterr().out
    assert "straight REACHED" in out and "ocean_nav_rollout: on land" in out
