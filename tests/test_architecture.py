"""The layers of the package: each imports only those below it, and the import graph has no cycles.

    core -> design -> study -> front ends (display, explorer, recording, notebook) -> cli

Every `import` and `from ... import` in every module is read (including those inside functions,
which are imports all the same); the package root and `_version` are not layers.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "tetherviz"
LAYERS = {
    "core": 0,
    "data": 0,
    "design": 1,
    "study": 2,
    "display": 2,  # what a picture means: shared by the studies' figures and the front ends
    "explorer": 3,
    "recording": 3,
    "notebook": 3,
    "cli": 4,
}
FRONT_ENDS = ("display", "explorer", "recording", "notebook")
NOT_LAYERS = ("tetherviz", "tetherviz._version")  # the public facade, and the version string


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> set[str]:
    """Every tetherviz module that `path` imports, resolved to absolute names."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.startswith("tetherviz")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("tetherviz"):
                continue
            found.add(target)
            for alias in node.names:  # `from . import _kernels` imports a module
                candidate = f"{target}.{alias.name}"
                where = PACKAGE.parent / Path(*candidate.split("."))
                if where.with_suffix(".py").exists() or (where / "__init__.py").exists():
                    found.add(candidate)
    return found


def layer_of(module: str) -> str | None:
    if module in NOT_LAYERS:
        return None
    return module.split(".")[1]


@functools.cache
def import_graph() -> dict[str, set[str]]:
    return {module_name(p): imported_modules(p) for p in sorted(PACKAGE.rglob("*.py"))}


def test_every_package_is_in_a_layer():
    for module in import_graph():
        layer = layer_of(module)
        assert layer is None or layer in LAYERS, f"{module} belongs to no layer; add it to LAYERS"


def test_no_module_imports_a_layer_above_its_own():
    upward = []
    for module, imports in import_graph().items():
        layer = layer_of(module)
        if layer is None:
            continue
        for target in imports:
            target_layer = layer_of(target)
            if target_layer is not None and LAYERS[target_layer] > LAYERS[layer]:
                upward.append(f"{module} -> {target}")
    assert not upward, "imports from a higher layer:\n" + "\n".join(upward)


@pytest.mark.parametrize("lower", ["core", "design", "study", *FRONT_ENDS])
def test_nothing_below_the_command_line_imports_it(lower):
    graph = import_graph()
    offenders = [
        m for m, imports in graph.items() if layer_of(m) == lower and any(layer_of(t) == "cli" for t in imports)
    ]
    assert not offenders


def test_the_core_imports_no_front_end_and_front_ends_share_only_display():
    graph = import_graph()
    for module, imports in graph.items():
        layer = layer_of(module)
        targets = {layer_of(t) for t in imports} - {None}
        if layer == "core":
            assert not targets & {"design", "study", *FRONT_ENDS, "cli"}, module
        if layer in ("explorer", "recording"):  # the explorer may replay recordings; display is shared
            assert targets <= {"core", "design", "study", "display", "recording", layer}, module
        if layer == "recording":
            assert "explorer" not in targets, module


def test_the_import_graph_has_no_cycles():
    modules = set(import_graph())
    graph = {m: {t for t in imports if t in modules} for m, imports in import_graph().items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt == node or _is_package_of(nxt, node):
                continue  # a module's own package __init__ is executed first, not a cycle of imports
            if state.get(nxt) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(nxt) :] + [nxt]))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)


def _is_package_of(package: str, module: str) -> bool:
    return module.startswith(package + ".")


def test_no_module_refers_to_documents_outside_the_repository():
    offenders = [
        str(p.relative_to(PACKAGE.parent))
        for p in PACKAGE.rglob("*")
        if p.suffix in (".py", ".toml") and "SPEC" in p.read_text()
    ]
    assert not offenders, f"these refer to a SPEC that is not in the repository: {offenders}"


def layer_listing() -> str:
    """Which layer imports which, one line each: the picture in docs/architecture.md."""
    edges = set()
    for module, imports in import_graph().items():
        for target in imports:
            a, b = layer_of(module), layer_of(target)
            if a and b and a != b:
                edges.add((a, b))
    return "\n".join(f"{a} -> {b}" for a, b in sorted(edges, key=lambda e: (LAYERS[e[0]], e[0], LAYERS[e[1]], e[1])))


def test_the_documented_picture_is_the_import_graph():
    doc = (PACKAGE.parent / "docs" / "architecture.md").read_text()
    block = doc.split("<!-- import graph: tests/test_architecture.py -->", 1)[1].split("```", 2)[1].strip()
    assert block == layer_listing(), "docs/architecture.md is stale; paste `python tests/test_architecture.py`"


if __name__ == "__main__":
    print(layer_listing())
