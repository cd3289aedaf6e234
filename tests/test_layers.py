"""The package's import graph: no circle, and no module imports from a layer above its own.

Layers, bottom to top (``DESIGN.md``): records < robot, config < backends < lipm < learners <
step location < controllers < trial loop and end rules < store, parallel, tracking, plots <
experiments < cli. Imports under ``TYPE_CHECKING`` count too.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "pushrec"

# Module (dotted, without the package) or sub-package → layer number.
LAYERS: dict[str, int] = {
    "records": 0,
    "kernel_cache": 0,
    "fmath": 0,
    "robot": 1,
    "urdf": 1,
    "mjcf": 1,
    "config": 1,
    "backends": 2,
    "lipm": 3,
    "learners": 4,
    "step_location": 5,
    "controllers": 6,
    "trial": 7,
    "outcome": 7,
    "recording": 7,
    "store": 8,
    "parallel": 8,
    "cluster": 8,
    "tracking": 8,
    "plots": 8,
    "filmstrip": 8,
    "video": 8,
    "protocols": 8,
    "evaluation": 8,
    "summary": 8,
    "parity": 8,
    "report": 8,
    "capture_bound": 8,
    "push_strength": 8,
    "sectors": 8,
    "capture_regions": 8,
    "oracle": 8,
    "oracle_wide": 8,
    "crossing_geometry": 8,
    "experiments": 9,
    "cli": 10,
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        if parts:
            out[".".join(parts)] = path
    return out


def _layer(module: str) -> int:
    for key in (module, module.split(".")[0]):
        if key in LAYERS:
            return LAYERS[key]
    raise AssertionError(f"pushrec.{module} has no layer: add it to LAYERS (and DESIGN.md)")


def _imports(path: Path, module: str) -> set[str]:
    """The pushrec modules ``path`` imports (relative imports resolved), TYPE_CHECKING too."""
    tree = ast.parse(path.read_text())
    package = module.split(".")[:-1] if path.name != "__init__.py" else module.split(".")
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                names = [".".join(["pushrec", *base, *([node.module] if node.module else [])])]
            else:
                names = [node.module or ""]
            names += [f"{names[0]}.{a.name}" for a in node.names]
        else:
            continue
        for n in names:
            if n.startswith("pushrec."):
                found.add(n.removeprefix("pushrec."))
    return found


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    graph = {}
    for name, path in mods.items():
        deps = set()
        for imp in _imports(path, name):
            # "a.b.c" may name a module or a symbol in module "a.b": take the longest module.
            parts = imp.split(".")
            for k in range(len(parts), 0, -1):
                cand = ".".join(parts[:k])
                if cand in mods:
                    if cand != name:
                        deps.add(cand)
                    break
        graph[name] = deps
    return graph


def test_every_module_has_a_layer() -> None:
    for name in _modules():
        _layer(name)


def test_no_module_imports_from_a_higher_layer() -> None:
    bad = [
        f"pushrec.{m} (layer {_layer(m)}) imports pushrec.{d} (layer {_layer(d)})"
        for m, deps in _graph().items()
        for d in sorted(deps)
        if _layer(d) > _layer(m)
    ]
    assert not bad, "\n".join(bad)


def test_no_import_circle() -> None:
    graph = _graph()
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        path.append(n)
        for d in sorted(graph[n]):
            if state.get(d) == 1:
                return [*path[path.index(d) :], d]
            if d not in state and (cycle := visit(d)):
                return cycle
        path.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (cycle := visit(n)):
            raise AssertionError("import circle: " + " → ".join(f"pushrec.{c}" for c in cycle))


def test_the_walker_sees_a_type_checking_import(tmp_path: Path) -> None:
    src = tmp_path / "m.py"
    src.write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pushrec.trial import X\n"
        "from . import lipm\n"
    )
    assert _imports(src, "learners.m") == {"trial", "trial.X", "learners", "learners.lipm"}


def test_no_experiment_imports_another() -> None:
    bad = [
        f"pushrec.{m} imports pushrec.{d}"
        for m, deps in _graph().items()
        if m.startswith("experiments.")
        for d in deps
        if d.startswith("experiments.")
    ]
    assert not bad, "\n".join(bad)
