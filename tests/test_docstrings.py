"""``help()`` shows the stub's text: every docstring of ``_mikp.pyi`` (classes with their
``__new__``, methods, properties, module functions) is the compiled object's ``__doc__``.
``docs/sync_docstrings.py`` writes them into the PyO3 sources."""

from __future__ import annotations

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import mikp._mikp as _mikp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs"))
import sync_docstrings  # noqa: E402

DOCS = sync_docstrings.stub_docs()


def _runtime(cls: str | None, member: str) -> object:
    owner = _mikp if cls is None else getattr(_mikp, cls)
    return owner if member == "" else inspect.getattr_static(owner, member)


@pytest.mark.parametrize("key", sorted(DOCS, key=str), ids=lambda k: ".".join(p for p in k if p))
def test_runtime_docstring_is_the_stubs(key: tuple[str | None, str]) -> None:
    cls, member = key
    obj = _runtime(cls, member)
    doc = obj.__doc__ if not isinstance(obj, staticmethod) else obj.__func__.__doc__
    assert doc is not None, f"{key} has no runtime docstring"
    assert inspect.cleandoc(doc) == inspect.cleandoc(DOCS[key])


def test_the_sources_are_in_sync_with_the_stub() -> None:
    r = subprocess.run([sys.executable, str(ROOT / "docs" / "sync_docstrings.py"), "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
