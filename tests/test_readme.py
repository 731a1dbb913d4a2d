"""The README's Python snippets run as written (in order, in one namespace, from the
repository root, as a reader would paste them)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _snippets() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_readme_has_python_snippets():
    assert len(_snippets()) >= 5


@pytest.mark.slow
def test_readme_python_snippets_run(capsys):
    ns: dict = {}
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for i, code in enumerate(_snippets()):
            exec(compile(code, f"README.md python snippet {i + 1}", "exec"), ns)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "M_aileron_outboard_right" in out  # the example aircraft's named inputs
