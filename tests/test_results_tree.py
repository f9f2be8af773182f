"""docs/results/: every table rebuilds byte for byte from its records archive.

``runners/tables_all.py`` (``make tables-all``) holds the one list of builds. These tests check
that the list covers every table file in the tree, and rebuild into temporary folders and compare
bytes: every records-only file of every build (results.csv, the per-env tables, summary.txt, the
sensitivity and odometry CSVs) and every confidence-interval table. The paired and compare tables (exact permutation tests, minutes in all on 2 cores) are checked by
``python runners/tables_all.py --check``; docs/results/README.md says so.
"""

from __future__ import annotations

import filecmp
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"_test_{name}", ROOT / "runners" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses resolve their module
    spec.loader.exec_module(mod)
    return mod


TA = _load("tables_all")
TABLE_BUILDS = [b for b in TA.BUILDS if isinstance(b, TA.Tables)]
#: files no build makes, on purpose (docs/results/README.md, "Not rebuilt from an archive")
NOT_BUILT = ("archive/reference_4e9d756/",)


@pytest.fixture(scope="module", autouse=True)
def _archives_loaded_once():
    """Each archive is parsed once for the whole module (parsing is most of a rebuild's time);
    every caller gets its own list of its own dicts."""
    from odg.analysis import results

    real, cache = results.load_sweep_records, {}

    def cached(path, *a, **kw):
        key = (str(Path(path).resolve()), a, tuple(sorted(kw.items())))
        if key not in cache:
            cache[key] = real(path, *a, **kw)
        return [dict(r) for r in cache[key]]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(results, "load_sweep_records", cached)
        yield


def _tracked_tables() -> set[str]:
    """Every table-like file under docs/results/ (relative paths)."""
    names = set()
    for pattern in (*TA.TABLE_GLOBS, "compare/*.md", "vs_*.md", "sensitivity.csv", "odometry_noise.csv"):
        for p in RESULTS.rglob(pattern):
            rel = p.relative_to(RESULTS).as_posix()
            if p.is_file() and not rel.startswith(NOT_BUILT) and rel != "README.md":
                names.add(rel)
    return names


def test_builds_cover_every_table_and_every_archive():
    built = {f"{b.folder}/{n}" for b in TA.BUILDS for n in TA.built_names(b, RESULTS / b.folder)}
    assert _tracked_tables() - built == set(), "tables no build in runners/tables_all.py makes"
    for b in TA.BUILDS:
        assert (RESULTS / b.folder).is_dir(), b.folder
        for arg in b.argv(Path("/nonexistent")):
            if arg.endswith(TA.ARCHIVE):
                assert Path(arg).is_file(), arg
    used = {a for b in TA.BUILDS for a in b.argv(Path("/nonexistent")) if a.endswith(TA.ARCHIVE)}
    archives = {str(p) for p in RESULTS.rglob(TA.ARCHIVE)}
    assert archives - used == set(), "records archives no table is made from"


def test_every_folder_is_in_the_index():
    index = (RESULTS / "README.md").read_text()
    for b in TA.BUILDS:
        assert f"`{b.folder}/`" in index or f"`{Path(b.folder).parent}/`" in index, b.folder


def _rebuild_and_compare(b, out: Path, extra: tuple[str, ...], names) -> list[str]:
    mod = _load("tables" if isinstance(b, TA.Tables) else b.script)
    assert mod.main([*b.argv(out), *extra]) == 0
    bad = []
    for name in names:
        mine, tree = out / name, RESULTS / b.folder / name
        if not mine.is_file():
            bad.append(f"{b.folder}/{name}: not made")
        elif not filecmp.cmp(mine, tree, shallow=False):
            bad.append(f"{b.folder}/{name}: differs")
    return bad


def _fast_names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name in ("results.csv", "summary.txt")
                  or (p.name.startswith("table_") and not p.name.startswith(("table_ci", "table_paired"))))


def test_records_only_tables_rebuild_byte_for_byte(tmp_path, capsys):
    """results.csv, table_<env>.md/.tex and summary.txt of every build (no CI), and the CSVs of
    the figure runners."""
    bad = []
    for i, b in enumerate(TA.BUILDS):
        if isinstance(b, TA.Tables):
            bad += _rebuild_and_compare(b, tmp_path / str(i), ("--no-ci",), _fast_names(RESULTS / b.folder))
        elif isinstance(b, TA.Aggregate):
            bad += _rebuild_and_compare(b, tmp_path / str(i), (), b.files)
    capsys.readouterr()
    assert bad == []


@pytest.mark.parametrize("b", [b for b in TABLE_BUILDS if (RESULTS / b.folder / "table_ci.md").is_file()],
                         ids=lambda b: b.folder)
def test_ci_tables_rebuild(b, tmp_path, capsys):
    """table_ci.md/.tex of every build that has them (the paired tables are not made: --no-paired)."""
    names = [n for n in ("table_ci.md", "table_ci.tex") if (RESULTS / b.folder / n).is_file()]
    bad = _rebuild_and_compare(b, tmp_path, ("--no-paired",), names)
    capsys.readouterr()
    assert bad == []
