"""The import graph of sbcore: no cycle, the layering of the house, no test code in production.

Every ``import`` of every module counts (at module level or inside a function: a lazy
import is still a dependency), except those under ``if TYPE_CHECKING:``.  An import of
``pkg.mod`` is an edge to that module; ``from pkg import name`` an edge to ``pkg.name``
when that is a module, else to the package ``pkg``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "sbcore"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or \
        (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for sub in child.orelse:
                    visit(sub)
                continue
            if isinstance(child, ast.Import):
                out.update(a.name for a in child.names if a.name in modules)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - child.level + 1]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                for a in child.names:
                    sub = f"{target}.{a.name}"
                    if sub in modules:
                        out.add(sub)
                    elif target in modules:
                        out.add(target)
            visit(child)

    visit(tree)
    out.discard(name)
    return out


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {n: _imports(n, p, modules) for n, p in modules.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def test_the_checker_finds_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_lazy_imports_and_skips_type_checking() -> None:
    graph = _graph()
    # lazy (inside a function): the linear evaluation of a problem uses sbcore.response
    assert "sbcore.response" in graph["sbcore.fitting.problem"]
    # report.py only names the Diagnosis type under TYPE_CHECKING
    assert "sbcore.diagnosis.result" not in graph["sbcore.diagnosis.report"]


def test_no_import_cycle() -> None:
    assert _cycles(_graph()) == []


#: the layers of the house (docs/design): a package imports only packages of lower layers
LAYERS = (
    ("sbcore.errors", "sbcore.atomic", "sbcore.resources"),
    ("sbcore.model", "sbcore.nonlinear", "sbcore.parameters", "sbcore.modelfile"),
    ("sbcore.fe", "sbcore.recordings", "sbcore.quality"),
    ("sbcore.response", "sbcore.hbm", "sbcore.prediction", "sbcore.compare"),
    ("sbcore.fitting",),
    ("sbcore.diagnosis",),
)


def _layer(module: str) -> int | None:
    for i, members in enumerate(LAYERS):
        if any(module == m or module.startswith(m + ".") for m in members):
            return i
    return None


@pytest.mark.parametrize("low, high", [("sbcore.fitting", "sbcore.diagnosis"),
                                       ("sbcore.recordings", "sbcore.fitting")])
def test_lower_packages_do_not_import_higher_ones(low: str, high: str) -> None:
    graph = _graph()
    bad = {m: sorted(t for t in ts if t == high or t.startswith(high + "."))
           for m, ts in graph.items() if m == low or m.startswith(low + ".")}
    assert {m: t for m, t in bad.items() if t} == {}


def test_fitting_and_diagnosis_follow_the_layers() -> None:
    graph = _graph()
    wrong = []
    for m, targets in graph.items():
        lm = _layer(m)
        if lm is None or lm < 4:
            continue
        for t in targets:
            lt = _layer(t)
            if lt is not None and lt > lm:
                wrong.append((m, t))
    assert wrong == []


def test_production_code_never_imports_the_test_generator() -> None:
    graph = _graph()
    users = sorted(m for m, ts in graph.items() if not m.startswith("sbcore.testing")
                   and any(t.startswith("sbcore.testing") for t in ts))
    assert users == []
