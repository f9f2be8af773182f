"""Paper tables from a hand-made results frame: means, rounding, bold/ties, order, LaTeX, ratio."""

from __future__ import annotations

import pandas as pd
import pytest

from odg.analysis import tables as T
from odg.analysis.results import read_results_csv, records_to_frame

# (method, path) -> per-seed (success, closeness, collided, spl), env noobs
NOOBS = {
    ("nomad", 1): [(1, 0.3, 1, 0.5), (0, 0.9, 1, 0.0), (0, 1.2, 0, 0.0)],
    ("navidiffusor", 1): [(1, 0.2, 0, 0.9), (1, 0.4, 0, 0.6), (0, 0.9, 1, 0.0)],
    ("odg_noca", 1): [(1, 0.1, 0, 1.0), (1, 0.2, 0, 0.9), (1, 0.15, 0, 0.95)],
    ("odg_full", 1): [(1, 0.1, 0, 0.9), (1, 0.1, 0, 0.9), (1, 0.1, 0, 0.9)],
    # path 2: every method identical -> every cell bold
    **{(m, 2): [(1, 0.5, 0, 0.8)] * 3 for m in ("nomad", "navidiffusor", "odg_noca", "odg_full")},
}
# randobs: extra unknown methods, a rounding tie on Clo. (0.1131 vs 0.1129 -> both 0.113)
RANDOBS = {
    ("zeta", 1): [(0, 2.0, 1, 0.0)] * 2,
    ("odg_full", 1): [(1, 0.1131, 0, 1.0)] * 2,
    ("alpha", 1): [(0, 3.0, 1, 0.0)] * 2,
    ("odg_noca", 1): [(1, 0.1129, 1, 0.7)] * 2,
    ("nomad", 1): [(0, 1.0, 1, 0.0)] * 2,
}


def make_frame() -> pd.DataFrame:
    rows = []
    for env, table in (("randobs", RANDOBS), ("noobs", NOOBS)):  # deliberately unsorted
        for (m, p), runs in table.items():
            for seed, (s, c, col, spl) in enumerate(runs):
                rows.append(dict(method=m, env=env, path=p, seed=seed, success=bool(s),
                                 closeness_m=c, collided=bool(col), collisions=int(col) * 2, spl=spl,
                                 path_length_m=5.0, shortest_path_m=4.5, steps=100,
                                 sim_time_s=10.0, wall_time_s=3.0, complete=True))
    return records_to_frame(rows)


def md_rows(md: str) -> dict[str, list[str]]:
    lines = [ln for ln in md.splitlines() if ln.startswith("| ")]
    out = {}
    for ln in lines[1:]:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        out[cells[0]] = cells[1:]
    return out


def test_frame_sorted_paper_order():
    df = make_frame()
    assert list(df["env"].unique()) == ["noobs", "randobs"]
    assert list(df[df.env == "noobs"]["method"].unique()) == ["nomad", "navidiffusor", "odg_noca", "odg_full"]
    assert list(df[df.env == "randobs"]["method"].unique()) == ["nomad", "odg_noca", "odg_full", "alpha", "zeta"]


def test_means_and_bold_markdown():
    md = T.table_markdown(make_frame(), "noobs")
    rows = md_rows(md)
    assert list(rows) == ["NoMaD (exploration)", "NaviDiffusor (goal guid.)",
                          "ODG-NoMaD w/o coll. avoid.", "ODG-NoMaD (full)"]
    assert all(len(v) == 2 * 4 for v in rows.values())  # 2 paths x (SR, Clo., CR, SPL)
    # path 1, hand-computed means
    assert rows["NoMaD (exploration)"][:4] == ["0.33", "0.800", "0.67", "0.167"]
    assert rows["NaviDiffusor (goal guid.)"][:4] == ["0.67", "0.500", "0.33", "0.500"]
    assert rows["ODG-NoMaD w/o coll. avoid."][:4] == ["**1.00**", "0.150", "**0.00**", "**0.950**"]
    assert rows["ODG-NoMaD (full)"][:4] == ["**1.00**", "**0.100**", "**0.00**", "0.900"]
    # path 2: full tie -> all bold
    for v in rows.values():
        assert v[4:] == ["**1.00**", "**0.500**", "**0.00**", "**0.800**"]
    assert "n = 3" in md


def test_unknown_methods_and_rounding_tie():
    df = make_frame()
    rows = md_rows(T.table_markdown(df, "randobs"))
    assert list(rows) == ["NoMaD (exploration)", "ODG-NoMaD w/o coll. avoid.", "ODG-NoMaD (full)",
                          "alpha", "zeta"]
    assert rows["ODG-NoMaD (full)"] == ["**1.00**", "**0.113**", "**0.00**", "**1.000**"]
    assert rows["ODG-NoMaD w/o coll. avoid."] == ["**1.00**", "**0.113**", "1.00", "0.700"]
    assert rows["alpha"] == ["0.00", "3.000", "1.00", "0.000"]
    tex = T.table_latex(df, "randobs")
    assert r"alpha & 0.00 & 3.000 & 1.00 & 0.000 \\" in tex


def test_latex_structure():
    df = make_frame()
    tex = T.table_latex(df, "noobs")
    lines = tex.splitlines()
    for tok in (r"\toprule", r"\midrule", r"\bottomrule", r"\begin{tabular}{l cccc cccc}",
                r"\label{tab:env_noobs}", r"\end{table*}"):
        assert tok in lines
    assert r"\cmidrule(lr){2-5} \cmidrule(lr){6-9}" in lines
    assert r"& \multicolumn{4}{c}{Path~1} & \multicolumn{4}{c}{Path~2} \\" in lines
    assert r"Method & SR & Clo. & CR & SPL & SR & Clo. & CR & SPL \\" in lines
    assert "$n=3$" in tex and r"\emph{Env-NoObs}" in tex
    assert lines.index(r"\toprule") < lines.index(r"\midrule") < lines.index(r"\bottomrule")
    body = lines[lines.index(r"\midrule") + 1: lines.index(r"\bottomrule")]
    assert [b.split(" & ")[0] for b in body] == [
        "NoMaD (exploration)", "NaviDiffusor (goal guid.)", r"ODG-NoMaD w/o coll.\ avoid.", "ODG-NoMaD (full)"]
    assert all(b.count("&") == 8 and b.endswith(r"\\") for b in body)
    assert body[3].startswith(r"ODG-NoMaD (full) & \textbf{1.00} & \textbf{0.100} & \textbf{0.00} & 0.900 &")
    assert "**" not in tex
    assert r"\label{tab:env_randobs}" in T.table_latex(df, "randobs") and "$n=2$" in T.table_latex(df, "randobs")


def test_summary_ratio():
    df = make_frame()
    nomad = [0.3, 0.9, 1.2, 0.5, 0.5, 0.5, 1.0, 1.0]
    full = [0.1, 0.1, 0.1, 0.5, 0.5, 0.5, 0.1131, 0.1131]
    expect = (sum(nomad) / len(nomad)) / (sum(full) / len(full))
    assert T.closeness_ratio(df) == pytest.approx(expect)
    assert T.summary_line(df) == f"closeness ratio nomad/odg_full = {expect:.1f}x (paper: ~7x)"
    assert T.summary_text(df).startswith(T.summary_line(df))
    assert "n/a" in T.summary_line(df[df.method != "odg_full"])


def test_csv_roundtrip(tmp_path):
    df = make_frame()
    p = tmp_path / "results.csv"
    df.to_csv(p, index=False)
    back = read_results_csv(p)
    assert T.table_markdown(back, "noobs") == T.table_markdown(df, "noobs")
    assert T.table_latex(back, "randobs") == T.table_latex(df, "randobs")


def _tables_runner():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "runners" / "tables.py"
    spec = importlib.util.spec_from_file_location("tables_runner_out", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.main


def test_runner_on_an_archive_writes_everything_into_out(tmp_path, capsys):
    """tables.py ARCHIVE --out DIR: results.csv and every table in DIR, nothing beside the archive."""
    import shutil
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "docs/results/archive/v1/paper/records.jsonl.gz"
    arch = tmp_path / "in" / "records.jsonl.gz"
    arch.parent.mkdir()
    shutil.copyfile(src, arch)
    out = tmp_path / "out"
    assert _tables_runner()([str(arch), "--out", str(out)]) == 0
    assert sorted(p.name for p in arch.parent.iterdir()) == ["records.jsonl.gz"]
    made = sorted(p.name for p in out.iterdir())
    assert made == ["results.csv", "summary.txt", "table_noobs.md", "table_noobs.tex",
                    "table_randobs.md", "table_randobs.tex"]
    assert len(read_results_csv(out / "results.csv")) == 72
    capsys.readouterr()


def test_runner_env_and_method_filters(tmp_path, capsys):
    """--env-prefix / --methods: the tables of that part of the archive only."""
    from pathlib import Path

    arch = Path(__file__).resolve().parents[1] / "docs/results/archive/v1/paper/records.jsonl.gz"
    run = _tables_runner()
    assert run([str(arch), "--out", str(tmp_path / "a"), "--env-prefix", "randobs",
                "--methods", "odg_noca,odg_full"]) == 0
    df = read_results_csv(tmp_path / "a" / "results.csv")
    assert set(df["env"]) == {"randobs"} and set(df["method"]) == {"odg_noca", "odg_full"} and len(df) == 18
    assert not (tmp_path / "a" / "table_noobs.md").exists()
    with pytest.raises(SystemExit) as e:  # nothing left: one line, exit 2 (odg.cli.user_errors)
        run([str(arch), "--out", str(tmp_path / "b"), "--methods", "no_such_method"])
    assert e.value.code == 2 and "no record left" in capsys.readouterr().err


def test_runner_with_a_second_archive(tmp_path, capsys):
    """--with RECORDS: a block archived per seed is tabled as one; an episode in both is a one-line error."""
    import gzip
    import json
    from pathlib import Path

    arch = Path(__file__).resolve().parents[1] / "docs/results/archive/v1/paper/records.jsonl.gz"
    lines = gzip.open(arch, "rt").read().splitlines()
    seed0, rest = tmp_path / "seed0.jsonl.gz", tmp_path / "rest.jsonl.gz"
    for path, keep in ((seed0, lambda r: r["seed"] == 0), (rest, lambda r: r["seed"] != 0)):
        with gzip.open(path, "wt") as f:
            f.write("\n".join(ln for ln in lines if keep(json.loads(ln))) + "\n")
    run = _tables_runner()
    assert run([str(seed0), "--out", str(tmp_path / "a"), "--with", str(rest)]) == 0
    both = read_results_csv(tmp_path / "a" / "results.csv")
    assert len(both) == 72 and set(both["seed"]) == {0, 1, 2}
    assert (tmp_path / "a" / "table_randobs.md").read_text() == _tables_of(run, arch, tmp_path / "b")
    with pytest.raises(SystemExit) as e:
        run([str(seed0), "--out", str(tmp_path / "c"), "--with", str(seed0)])
    assert e.value.code == 2 and "is in an input already" in capsys.readouterr().err


def _tables_of(run, arch, out) -> str:
    assert run([str(arch), "--out", str(out)]) == 0
    return (out / "table_randobs.md").read_text()
