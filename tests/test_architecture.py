"""The package's import graph: no cycles anywhere in ``odg/`` (module-level or lazy imports
inside functions alike), and the rooms keep to their layers: the analysis never reaches the
simulator, the policy or the closed loop (it reads records only); the policy is inference only
(never training, the simulator, the planner or the loop); training and data generation
(``odg.training``) sit above the policy, the simulator and the planner and are imported by no
other room; rendering (``odg.render``) is used by the loop and the analysis and imports neither,
and the loop and the analysis never import each other."""

from __future__ import annotations

import ast
import functools
import sys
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


@functools.lru_cache(maxsize=1)  # one parse per session: the tree does not change under the tests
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


def _offenders(importers: str | tuple[str, ...], forbidden: tuple[str, ...]) -> dict[str, list[str]]:
    """``{module: [forbidden modules it imports]}`` for the modules under ``importers``."""
    bad = {m: sorted(d for d in deps if d.startswith(forbidden))
           for m, deps in import_graph().items() if m.startswith(importers)}
    return {m: d for m, d in bad.items() if d}


def _under(prefix: str) -> tuple[str, str]:
    """A package and its modules (``odg.eval`` and ``odg.eval.*``, not ``odg.evaluation``)."""
    return prefix, prefix + "."


def test_the_layer_checks_see_a_planted_import(monkeypatch):
    graph = {"odg.policy.x": {"odg.training.train", "odg.policy.nomad"}, "odg.render.y": {"odg.eval.capture"}}
    monkeypatch.setattr(sys.modules[__name__], "import_graph", lambda: graph)
    assert _offenders("odg.policy.", ("odg.training.",)) == {"odg.policy.x": ["odg.training.train"]}
    assert _offenders("odg.render.", ("odg.eval.",)) == {"odg.render.y": ["odg.eval.capture"]}


def test_analysis_reads_records_only():
    forbidden = ("odg.sim", "odg.policy", "odg.eval", "odg.factory", "odg.guidance", "odg.selection",
                 "odg.control", "odg.planning.replan", "odg.training", "odg.callbacks")
    bad = {m: sorted(d for d in deps if d.startswith(forbidden))
           for m, deps in import_graph().items() if m.startswith("odg.analysis")}
    assert not {m: d for m, d in bad.items() if d}


def test_lower_stages_do_not_import_the_loop_or_the_factory():
    """mapping, planning, selection, control, guidance, policy and sim are stages: they never
    import the closed loop (odg.eval), the analysis or the factory that builds them; nor do the
    rendering, the labels and training, which sit beside the loop, not above it."""
    stages = ("odg.mapping", "odg.planning", "odg.selection", "odg.control", "odg.guidance", "odg.policy",
              "odg.sim", "odg.config", "odg.render", "odg.labels", "odg.training")
    upward = ("odg.eval", "odg.analysis", "odg.factory", "odg.callbacks")
    bad = {m: sorted(d for d in deps if d.startswith(upward))
           for m, deps in import_graph().items() if m.startswith(stages)}
    assert not {m: d for m, d in bad.items() if d}


def test_policy_is_inference_only():
    """odg.policy (model, checkpoints, sampler, engines, runtime) never imports training, the
    simulator, the planner, the loop or the rendering."""
    forbidden = _under("odg.training") + _under("odg.sim") + _under("odg.planning") + _under("odg.eval") + \
        _under("odg.render") + _under("odg.analysis") + ("odg.factory", "odg.callbacks")
    assert not _offenders(_under("odg.policy"), forbidden)


def test_training_sits_above_the_policy_and_is_imported_by_no_other_room():
    """odg.training may import the policy, the simulator and the planner, never the loop, the
    analysis, the rendering or the factory; nothing else in the package imports it (runners,
    benchmarks and tests do)."""
    assert not _offenders(_under("odg.training"), _under("odg.eval") + _under("odg.analysis") + _under("odg.render")
                          + ("odg.factory", "odg.callbacks"))
    graph = import_graph()
    users = {m: sorted(d for d in deps if d.startswith(_under("odg.training")))
             for m, deps in graph.items() if not m.startswith(_under("odg.training"))}
    assert not {m: d for m, d in users.items() if d}
    assert {"odg.policy.nomad", "odg.sim.world", "odg.planning.global_planner"} <= set().union(
        *(deps for m, deps in graph.items() if m.startswith("odg.training.")))  # it does use them


def test_rendering_is_one_room_that_imports_neither_the_loop_nor_the_analysis():
    """odg.render draws from arrays and records: the loop (odg.eval) and the analysis use it, it
    imports neither of them, nor the simulator, the policy, training or the factory."""
    forbidden = _under("odg.eval") + _under("odg.analysis") + _under("odg.sim") + _under("odg.policy") + \
        _under("odg.training") + _under("odg.guidance") + _under("odg.selection") + _under("odg.control") + \
        _under("odg.planning") + ("odg.factory", "odg.callbacks")
    assert not _offenders(_under("odg.render"), forbidden)
    graph = import_graph()
    for room in ("odg.eval.", "odg.analysis."):  # both use it
        assert any(d.startswith("odg.render.") for m, deps in graph.items() if m.startswith(room) for d in deps), room


def test_the_loop_and_the_analysis_do_not_import_each_other():
    assert not _offenders(_under("odg.eval"), _under("odg.analysis"))
    assert not _offenders(_under("odg.analysis"), _under("odg.eval"))


def test_labels_import_nothing_of_the_package():
    assert import_graph()["odg.labels"] == set()
