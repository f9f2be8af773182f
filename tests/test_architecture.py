"""The package's import graph: no cycles anywhere in ``odg/`` (module-level or lazy imports
inside functions alike), and the analysis room never reaches the simulator, the policy or the
closed loop (it reads records only)."""

from __future__ import annotations

import ast
from pathlib import Path

ODG = Path(__file__).resolve().parents[1] / "odg"


def _module_name(path: Path) -> str:
    rel = path.relative_to(ODG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(path: Path, modules: set[str]) -> set[str]:
    """Every ``odg`` module that ``path`` imports, at any depth except ``if TYPE_CHECKING``."""
    tree = ast.parse(path.read_text())
    me = _module_name(path)
    pkg = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out: set[str] = set()

    def resolve(name: str) -> str | None:
        while name and name not in modules:  # ``from odg.x import func``: the module is odg.x
            name = name.rpartition(".")[0]
        return name or None

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for c in child.orelse:
                    visit(c)
                continue
            if isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.startswith("odg"):
                        out.add(resolve(a.name))
            elif isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    anchor = pkg.split(".")
                    anchor = anchor[: len(anchor) - child.level + 1]
                    base = ".".join(anchor + ([base] if base else []))
                if base.startswith("odg"):
                    for a in child.names:
                        full = f"{base}.{a.name}"
                        out.add(full if full in modules else resolve(base))
            visit(child)

    visit(tree)
    out.discard(None)
    out.discard(me)
    return out


def import_graph() -> dict[str, set[str]]:
    files = sorted(ODG.rglob("*.py"))
    modules = {_module_name(f) for f in files}
    return {_module_name(f): _imports(f, modules) for f in files}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a list of modules (first == last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(u: str) -> list[str] | None:
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if v.startswith("odg") and v.count(".") == 0:  # the package root itself
                continue
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if state.get(v) is None:
                c = dfs(v)
                if c:
                    return c
        stack.pop()
        state[u] = 2
        return None

    for m in sorted(graph):
        if state.get(m) is None:
            c = dfs(m)
            if c:
                return c
    return None


def test_the_cycle_finder_finds_a_planted_cycle():
    g = {"odg.a": {"odg.b"}, "odg.b": {"odg.c"}, "odg.c": {"odg.a"}, "odg.d": {"odg.a"}}
    assert find_cycle(g) == ["odg.a", "odg.b", "odg.c", "odg.a"]
    assert find_cycle({"odg.a": {"odg.b"}, "odg.b": set()}) is None


def test_the_import_parser_sees_lazy_and_relative_imports(tmp_path):
    graph = import_graph()
    assert "odg.factory" in graph["odg.eval.replay"]  # a lazy import inside a function
    assert "odg.policy.tracing" in graph["odg.policy.fast_unet"]


def test_no_import_cycle_in_the_package():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_analysis_reads_records_only():
    forbidden = ("odg.sim", "odg.policy", "odg.eval", "odg.factory", "odg.guidance", "odg.selection",
                 "odg.control", "odg.planning.replan")
    bad = {m: sorted(d for d in deps if d.startswith(forbidden))
           for m, deps in import_graph().items() if m.startswith("odg.analysis")}
    assert not {m: d for m, d in bad.items() if d}


def test_lower_stages_do_not_import_the_loop_or_the_factory():
    """mapping, planning, selection, control, guidance, policy and sim are stages: they never
    import the closed loop (odg.eval), the analysis or the factory that builds them."""
    stages = ("odg.mapping", "odg.planning", "odg.selection", "odg.control", "odg.guidance", "odg.policy",
              "odg.sim", "odg.config")
    upward = ("odg.eval", "odg.analysis", "odg.factory")
    bad = {m: sorted(d for d in deps if d.startswith(upward))
           for m, deps in import_graph().items() if m.startswith(stages)}
    assert not {m: d for m, d in bad.items() if d}
