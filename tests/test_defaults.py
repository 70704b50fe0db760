"""The defaults are defined once, in the Rust core: the stub and the runtime signatures show
the same values as ``mikp._mikp.defaults()``, and the method names of the stub's ``Literal``
are the core's registry."""

from __future__ import annotations

import ast
import inspect
import typing
from pathlib import Path

import mikp
import mikp._mikp as _mikp

STUB = Path(mikp.__file__).with_name("_mikp.pyi")

# Which defaults each callable shows: (stub class or None, function name, defaults() sections).
CALLABLES = [
    ("Robot", "solve", ["solve"]),
    ("Robot", "solve_batch", ["solve"]),
    ("Robot", "plan", ["solve", "plan"]),
    ("Robot", "tracker", ["solve", "tracker", "frame"]),
    ("Robot", "velocity_step", ["solve", "frame"]),
    ("Target", "__new__", ["Target"]),
    ("Stability", "__new__", ["Stability"]),
    ("JointChange", "__new__", ["JointChange"]),
    ("Posture", "__new__", ["Posture"]),
    ("ComCentring", "__new__", ["ComCentring"]),
    ("SelfCollision", "__new__", ["SelfCollision"]),
    ("Collision", "__new__", ["Collision"]),
    ("Robot", "decomposed_collision", ["decomposed_collision"]),
]


def _stub_defaults(cls: str, fn: str) -> dict[str, object]:
    tree = ast.parse(STUB.read_text())
    node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
    func = next(f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == fn)
    args = func.args.args[len(func.args.args) - len(func.args.defaults) :] + func.args.kwonlyargs
    values = func.args.defaults + func.args.kw_defaults
    return {a.arg: ast.literal_eval(v) for a, v in zip(args, values) if v is not None}


def _runtime_defaults(cls: str, fn: str) -> dict[str, object]:
    obj = getattr(getattr(_mikp, cls), fn if fn != "__new__" else "__new__")
    target = getattr(_mikp, cls) if fn == "__new__" else obj
    sig = inspect.signature(target)
    return {n: p.default for n, p in sig.parameters.items() if p.default is not inspect.Parameter.empty}


#: Solve options a tracker frame does not take: it is one start of the whole-body step.
NOT_PER_FRAME = {"minimal_motion", "iterates"}


def _core(sections: list[str]) -> dict[str, object]:
    out: dict[str, object] = {}
    for s in sections:
        out.update(_mikp.defaults()[s])
    return out


def test_stub_and_runtime_defaults_are_the_cores() -> None:
    for cls, fn, sections in CALLABLES:
        core = _core(sections)
        for shown, where in [(_stub_defaults(cls, fn), "stub"), (_runtime_defaults(cls, fn), "runtime")]:
            for name, value in core.items():
                if fn in ("tracker", "velocity_step") and name in NOT_PER_FRAME:
                    assert name not in shown, (cls, fn, where, name)
                    continue
                if name == "gravity":  # shown as None: the core's -z
                    assert shown.get(name) is None, (cls, fn, where)
                    continue
                if cls in ("Stability", "SelfCollision", "Collision") and name == "priority":
                    assert shown.get(name) is None, (cls, fn, where)  # None: the core's -1
                    continue
                assert name in shown, f"{cls}.{fn} ({where}) does not show {name}"
                assert shown[name] == value and type(shown[name]) is type(value), (
                    f"{cls}.{fn} ({where}): {name}={shown[name]!r}, the core's default is {value!r}"
                )


def test_method_literal_is_the_registry() -> None:
    tree = ast.parse(STUB.read_text())
    alias = next(
        n for n in tree.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name) and n.target.id == "_Method"
    )
    assert isinstance(alias.value, ast.Subscript)
    names = [ast.literal_eval(e) for e in typing.cast(ast.Tuple, alias.value.slice).elts]
    assert names == list(mikp.METHODS)
    assert _mikp.defaults()["solve"]["method"] in names


def test_omitted_keywords_take_the_core_defaults() -> None:
    nao = mikp.models.nao()
    q0 = nao.postures["stand"]
    goal = nao.link_pose(q0, "r_gripper")[:3, 3] + [0.02, 0.0, 0.02]
    d = _mikp.defaults()["solve"]
    implicit = nao.solve([mikp.Target("r_gripper", goal)], q0=q0)
    explicit = nao.solve([mikp.Target("r_gripper", goal)], q0=q0, **d)  # type: ignore[arg-type]
    assert implicit.q.tolist() == explicit.q.tolist() and implicit.iterations == explicit.iterations
    assert mikp.Stability().margin == _mikp.defaults()["Stability"]["margin"]
    assert mikp.Stability().priority == _mikp.defaults()["Stability"]["priority"]
    for cls in (mikp.SelfCollision(), mikp.Collision([])):
        core = _mikp.defaults()[type(cls).__name__]
        assert (cls.margin, cls.activation, cls.priority) == (core["margin"], core["activation"], core["priority"])
    assert mikp.JointChange().weight == _mikp.defaults()["JointChange"]["weight"]
