"""Every code example in the docs runs: the Python blocks of README.md and docs/*.md (each
file's blocks in order, in one namespace, from a scratch directory), and the doctests of the
``mikp`` modules. The Rust blocks run as doctests of mikp-core (``cargo test``), and
docs/api.md is the generator's current output."""

from __future__ import annotations

import doctest
import importlib
import os
import pkgutil
import re
import subprocess
import sys
import webbrowser
from pathlib import Path
from typing import Any

import plotly.graph_objects as go
import pytest

import mikp

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def python_blocks(path: Path) -> list[str]:
    return BLOCK.findall(path.read_text())


def test_the_docs_have_examples() -> None:
    assert len(python_blocks(ROOT / "README.md")) >= 2
    assert len(python_blocks(ROOT / "docs" / "guide.md")) >= 10


@pytest.mark.parametrize("path", [p for p in DOCS if python_blocks(p)], ids=lambda p: p.name)
def test_python_examples_run(path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    shown: list[go.Figure] = []
    monkeypatch.setattr(go.Figure, "show", lambda self, *a, **k: shown.append(self))  # no browser in tests
    monkeypatch.setattr(webbrowser, "open", lambda url, *a, **k: True)  # view() "opens" its page
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, Any] = {"__name__": "__docs__"}
    for i, block in enumerate(python_blocks(path)):
        try:
            exec(compile(block, f"{path.name}[block {i + 1}]", "exec"), namespace)
        except Exception as e:
            raise AssertionError(f"{path.name}, block {i + 1} failed:\n{block}") from e


def _modules() -> list[str]:
    names = ["mikp"]
    names += [m.name for m in pkgutil.walk_packages(mikp.__path__, "mikp.") if not m.name.endswith("__main__")]
    return names


@pytest.mark.parametrize("name", _modules())
def test_module_doctests(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(go.Figure, "show", lambda self, *a, **k: None)
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_api_reference_is_current() -> None:
    out = subprocess.run([sys.executable, str(ROOT / "docs" / "gen_api.py"), "--check"], capture_output=True, text=True, env={**os.environ})
    assert out.returncode == 0, out.stdout + out.stderr


def test_the_readmes_rust_block_is_a_whole_program() -> None:
    # pasted into src/main.rs it compiles: no doctest-only hidden lines (`# ...`), a main of its
    # own (mikp-core's doctests compile and run it as it is)
    blocks = re.findall(r"^```rust\n(.*?)^```", (ROOT / "README.md").read_text(), re.S | re.M)
    assert len(blocks) == 1
    assert "fn main()" in blocks[0] and not any(line.lstrip().startswith("# ") or line.strip() == "#" for line in blocks[0].splitlines())
    assert "use mikp_core::nalgebra::" in blocks[0]


def test_the_readme_and_the_guide_name_the_examples() -> None:
    for doc in (ROOT / "README.md", ROOT / "docs" / "guide.md"):
        text = doc.read_text()
        for example in sorted((ROOT / "examples").glob("*.py")):
            assert f"examples/{example.name}" in text, f"{doc.name} does not name examples/{example.name}"


def test_the_benches_and_their_docs_name_one_robots_variable() -> None:
    # the Python benches, the Rust benches and docs/benchmarks.md find example-robot-data's
    # robots folder under the same environment variable (issue 17: two names were in use)
    files = [*ROOT.glob("bench/*.py"), *ROOT.glob("crates/*/benches/**/*.rs"), *DOCS]
    named = {name for f in files for name in re.findall(r"EXAMPLE_ROBOT_DATA\w*", f.read_text())}
    assert named == {"EXAMPLE_ROBOT_DATA_ROBOTS"}, named
