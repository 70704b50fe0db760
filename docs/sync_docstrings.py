"""Writes the docstrings of the typed stub (``python/mikp/_mikp.pyi``) into the PyO3 sources as
doc comments, so that ``help()`` in a REPL or notebook shows the same text as the stub.

The stub is the one place the Python API is documented; PyO3 turns a ``#[pymethods]`` item's
Rust doc comment into its ``__doc__``. This script replaces the ``///`` block of every class,
method, property and module function that the stub documents (a class's ``__new__`` docstring
is appended to the class's), and the docstring argument of each ``create_exception!``. ``tests/test_docstrings.py`` checks the compiled module against the
stub, so run this after editing a docstring::

    python docs/sync_docstrings.py          # rewrite crates/mikp-py/src/*.rs
    python docs/sync_docstrings.py --check  # exit 1 when a source is out of date
"""

from __future__ import annotations

import ast
import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUB = ROOT / "python" / "mikp" / "_mikp.pyi"
SOURCES = sorted((ROOT / "crates" / "mikp-py" / "src").glob("*.rs"))


def stub_docs() -> dict[tuple[str | None, str], str]:
    """(class or None, member or None for the class itself) -> cleaned docstring."""
    docs: dict[tuple[str | None, str], str] = {}
    for node in ast.parse(STUB.read_text()).body:
        if isinstance(node, ast.FunctionDef) and (doc := ast.get_docstring(node)):
            docs[(None, node.name)] = doc
        if not isinstance(node, ast.ClassDef):
            continue
        parts = [d for d in [ast.get_docstring(node)] if d]
        for item in node.body:
            if not isinstance(item, ast.FunctionDef) or not (doc := ast.get_docstring(item)):
                continue
            if item.name == "__new__":
                parts.append(doc)
            elif not item.name.startswith("__"):
                docs[(node.name, item.name)] = doc
        if parts:
            docs[(node.name, "")] = "\n\n".join(parts)
    return docs


def doc_lines(doc: str, indent: str) -> list[str]:
    return [f"{indent}///{' ' + line if line else ''}" for line in inspect.cleandoc(doc).splitlines()]


def rewrite(text: str, docs: dict[tuple[str | None, str], str]) -> str:
    lines = text.splitlines()
    # Where each item is: a pyclass struct, a method in a #[pymethods] impl, a #[pyfunction].
    targets: list[tuple[int, tuple[str | None, str]]] = []
    rust_to_py: dict[str, str] = {}
    for i, line in enumerate(lines):
        if m := re.search(r'#\[pyclass\(.*name = "(\w+)"', line):
            j = next(k for k in range(i, len(lines)) if re.match(r"\s*pub\(crate\) struct (\w+)", lines[k]))
            rust = re.match(r"\s*pub\(crate\) struct (\w+)", lines[j]).group(1)  # type: ignore[union-attr]
            rust_to_py[rust] = m.group(1)
            targets.append((j, (m.group(1), "")))
    current: str | None = None
    pyfunction = False
    for i, line in enumerate(lines):
        if m := re.match(r"impl (Py\w+) \{", line) if i and lines[i - 1].strip() == "#[pymethods]" else None:
            current = rust_to_py.get(m.group(1))
        elif line.startswith("}"):
            current = None
        if line.strip() == "#[pyfunction]":
            pyfunction = True
        if m := re.match(r"\s*fn (?:r#)?(\w+)", line):
            key: tuple[str | None, str] | None = None
            if current is not None and line.startswith("    fn "):
                key = (current, m.group(1))
            elif pyfunction:
                key = (None, m.group(1))
            pyfunction = False
            if key in docs:
                targets.append((i, key))
    for i, key in sorted(targets, reverse=True):
        indent = re.match(r"\s*", lines[i]).group(0)  # type: ignore[union-attr]
        start = i
        while start > 0:
            above = lines[start - 1].strip()
            if above == ")]":  # the end of an attribute rustfmt split over lines
                while not lines[start - 1].strip().startswith("#["):
                    start -= 1
            elif not above.startswith(("#[", "///")):
                break
            start -= 1
        block = [l for l in lines[start:i] if not l.strip().startswith("///")]
        if key in docs:
            lines[start:i] = doc_lines(docs[key], indent) + block
    return "\n".join(lines) + "\n"


def rewrite_exceptions(text: str, docs: dict[tuple[str | None, str], str]) -> str:
    """The docstring argument of every ``create_exception!(mikp, Name, Base, "...")``."""

    def one(m: re.Match[str]) -> str:
        doc = docs.get((m.group(2), ""))
        if doc is None:
            return m.group(0)
        literal = inspect.cleandoc(doc).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'{m.group(1)}"{literal}"{m.group(3)}'

    pattern = r'(create_exception!\(\s*mikp,\s*(\w+),\s*\w+,\s*)"(?:[^"\\]|\\.)*"(\s*\);)'
    return re.sub(pattern, one, text)


def main() -> int:
    docs = stub_docs()
    stale = []
    for path in SOURCES:
        text = path.read_text()
        new = rewrite_exceptions(rewrite(text, docs), docs)
        if new != text:
            stale.append(path)
            if "--check" not in sys.argv:
                path.write_text(new)
    if stale and "--check" in sys.argv:
        print("out of date:", ", ".join(str(p.relative_to(ROOT)) for p in stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
