"""Every table under docs/results/, rebuilt from the records archives (``make tables-all``).

    python runners/tables_all.py                 # rebuild them all in place (docs/results/)
    python runners/tables_all.py --check         # rebuild into a temp dir, compare byte for byte
    python runners/tables_all.py --list          # the commands, one per line

:data:`BUILDS` is the one list of what makes which files: ``runners/tables.py`` on a folder's
``records.jsonl.gz`` (or on another folder's archive with ``--env-prefix`` / ``--methods``, for the
tables of one part of a sweep) and ``runners/compare_policies.py`` on two archives. Files made
from a sweep *directory* (``collisions.md`` and ``collision_causes.json``: the per-step log is not
in the archive), figures and the policy-evaluation records are not rebuilt here;
``docs/results/README.md`` says which and why. ``tests/test_results_tree.py`` checks the same list.
"""

from __future__ import annotations

import argparse
import contextlib
import filecmp
import importlib.util
import io
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
ARCHIVE = "records.jsonl.gz"
#: the files runners/tables.py writes (besides the ones named by the env: table_<env>.md/.tex)
TABLE_GLOBS = ("table_*.md", "table_*.tex", "summary.txt", "results.csv")


@dataclass(frozen=True)
class Tables:
    """``runners/tables.py <records> --out <folder> <args>``; ``records`` defaults to the folder's own."""

    folder: str
    args: tuple[str, ...] = ()
    records: str | None = None
    also: tuple[str, ...] = ()  # folders whose archives join the records (``--with``): a block's other seed

    def argv(self, out: Path) -> list[str]:
        src = RESULTS / (self.records or f"{self.folder}/{ARCHIVE}")
        more = [a for f in self.also for a in ("--with", str(RESULTS / f / ARCHIVE))]
        return [str(src), "--out", str(out), *self.args, *more]

    def command(self) -> str:
        src = f"docs/results/{self.records or f'{self.folder}/{ARCHIVE}'}"
        more = [a for f in self.also for a in ("--with", f"docs/results/{f}/{ARCHIVE}")]
        return " ".join(["python runners/tables.py", src, "--out", f"docs/results/{self.folder}", *self.args, *more])


@dataclass(frozen=True)
class Compare:
    """``runners/compare_policies.py <before> <after> --labels A B [--env-prefix P] --out <file>``."""

    file: str
    before: str
    after: str
    labels: tuple[str, str] = ("v1", "v10")
    env_prefix: str = ""
    extra: tuple[str, ...] = field(default=())

    @property
    def folder(self) -> str:
        return str(Path(self.file).parent)

    def argv(self, out: Path) -> list[str]:
        argv = [str(RESULTS / self.before / ARCHIVE), str(RESULTS / self.after / ARCHIVE),
                "--labels", *self.labels, "--out", str(out / Path(self.file).name)]
        return argv + (["--env-prefix", self.env_prefix] if self.env_prefix else [])

    def command(self) -> str:
        parts = ["python runners/compare_policies.py", f"docs/results/{self.before}/{ARCHIVE}",
                 f"docs/results/{self.after}/{ARCHIVE}", "--labels", *self.labels]
        if self.env_prefix:
            parts += ["--env-prefix", self.env_prefix]
        return " ".join(parts + ["--out", f"docs/results/{self.file}"])


@dataclass(frozen=True)
class Aggregate:
    """``runners/<script>.py <folder>/records.jsonl.gz --out <folder>``: a figure runner whose table
    (``files``, a CSV) is rebuilt; its figure is not (a PNG's bytes depend on matplotlib)."""

    folder: str
    script: str
    files: tuple[str, ...]
    extra: tuple[str, ...] = ()  # more arguments, as given
    ideal: tuple[str, ...] = ()  # results folders whose archives go in as ``--ideal`` (robustness_figure)
    also: tuple[str, ...] = ()  # results folders whose archives go in as ``--with`` (variant_table)

    def _inputs(self, root: str) -> list[str]:
        """The ``--ideal`` and ``--with`` archives, under ``root``."""
        return ([a for f in self.ideal for a in ("--ideal", f"{root}/{f}/{ARCHIVE}")]
                + [a for f in self.also for a in ("--with", f"{root}/{f}/{ARCHIVE}")])

    def argv(self, out: Path) -> list[str]:
        return [str(RESULTS / self.folder / ARCHIVE), "--out", str(out), *self.extra, *self._inputs(str(RESULTS))]

    def command(self) -> str:
        return " ".join([f"python runners/{self.script}.py docs/results/{self.folder}/{ARCHIVE}",
                         f"--out docs/results/{self.folder}", *self.extra, *self._inputs("docs/results")])


GEO = ("--reference", "odg_plus_geo")


def _odg_people_realistic(sub: str) -> tuple:
    """odg_people under realistic sensors: ``realistic_people{sub}/`` and, with odg_plus_geo, offices
    10-29 in ``procgen_realistic_safe_30{sub}/`` (joined with offices 0-9), each paired with its ideal
    runs of the same tracker (``people_*{sub}/``). ``sub``: "" (shipped) or "/tracker_1s"."""
    return (
        Tables(f"procgen_realistic_safe_30{sub}", ("--ci", "--methods", "odg_plus_geo,odg_people", "--env-prefix", "procgen"),
               also=("procgen_realistic", f"realistic_people{sub}")),
        *(Compare(f"procgen_realistic_safe_30{sub}/ideal_vs_realistic_{m}.md", a, f"procgen_realistic_safe_30{sub}",
                  ("ideal", "realistic"), env_prefix="procgen")
          for m, a in (("odg_plus_geo", "procgen"), ("odg_people", f"people_procgen{sub}"))),
        Tables(f"realistic_people{sub}", ("--ci", "--reference", "odg_people"), also=("randobs_realistic", "procgen_realistic")),
        *(Compare(f"realistic_people{sub}/ideal_vs_realistic_{e}.md", a, f"realistic_people{sub}", ("ideal", "realistic"),
                  env_prefix=e) for e, a in (("randobs", f"people_randobs{sub}"), ("procgen", f"people_procgen{sub}"))),
    )


#: every generated table under docs/results/, in the order docs/results/README.md lists them
BUILDS: tuple[Tables | Compare | Aggregate, ...] = (
    Tables("paper"),
    Tables("paper_n10"),
    Tables("paper_n10/randobs", ("--env-prefix", "randobs", "--methods",
                                 "odg_noca,odg_full_guidance_only,odg_full,odg_plus,odg_plus_geo", *GEO),
           records=f"paper_n10/{ARCHIVE}"),
    Tables("procgen", GEO),
    Tables("randobs_reseed", GEO),
    Tables("v1_rerun/paper_n10"),
    Tables("v1_rerun/procgen"),
    Tables("dynamic", ("--ci", *GEO)),
    Aggregate("dynamic", "mover_contacts", ("mover_contacts.md",)),
    Tables("randobs_fixed", GEO),
    Tables("replan"),
    Tables("corridor"),
    Tables("guidance"),
    Aggregate("guidance", "sensitivity", ("sensitivity.csv",)),
    Tables("odometry_noise"),
    Aggregate("odometry_noise", "odometry_figure", ("odometry_noise.csv",)),
    Tables("procgen_val/methods"),
    Tables("procgen_val/plus_noreplan"),
    Tables("procgen_val/plus"),
    Tables("procgen_val/geo_rail0.08"),
    Tables("procgen_val/geo_rail0.00"),
    Tables("procgen_val/geo_rail0.15"),
    Tables("barn/mapped_turtlebot4_seed0", ("--ci",)),
    Tables("barn/mapped_jackal_seed0", ("--ci",)),
    Tables("barn/unmapped_turtlebot4_seed0", ("--ci",)),
    Tables("barn/unmapped_jackal_seed0", ("--ci",)),
    Tables("barn/mapped_turtlebot4_seed1", ("--ci",)),
    Tables("barn/mapped_turtlebot4_seeds01", ("--ci",), records=f"barn/mapped_turtlebot4_seed0/{ARCHIVE}",
           also=("barn/mapped_turtlebot4_seed1",)),
    Tables("barn/unmapped_turtlebot4_seed1", ("--ci",)),
    Tables("barn/unmapped_turtlebot4_seeds01", ("--ci",), records=f"barn/unmapped_turtlebot4_seed0/{ARCHIVE}",
           also=("barn/unmapped_turtlebot4_seed1",)),
    Tables("barn/val_jackal/margin0.05", ("--ci",)),
    Tables("barn/val_jackal/margin0.0", ("--ci",)),
    Tables("barn/mapped_jackal_seed0_margin0", ("--ci",)),
    Tables("barn/unmapped_jackal_seed0_margin0", ("--ci",)),
    *(Compare(f"barn/{v}_jackal_seed0_margin0/vs_margin0.05.md", f"barn/{v}_jackal_seed0",
              f"barn/{v}_jackal_seed0_margin0", ("margin0.05", "margin0.0")) for v in ("mapped", "unmapped")),
    Compare("barn/val_jackal/margin0.05_vs_0.0.md", "barn/val_jackal/margin0.05", "barn/val_jackal/margin0.0",
            ("margin0.05", "margin0.0")),
    *(Tables(f"barn/val_jackal_box/radius{r}", ("--ci",)) for r in ("0.28", "0.25", "0.215", "0.32_partial")),
    *(Tables(f"barn/{v}_jackal_box_seed{k}", ("--ci",)) for v in ("mapped", "unmapped") for k in (0, 1)),
    *(Tables(f"barn/{v}_jackal_box_seeds01", ("--ci",), records=f"barn/{v}_jackal_box_seed0/{ARCHIVE}",
             also=(f"barn/{v}_jackal_box_seed1",)) for v in ("mapped", "unmapped")),
    *(Tables(f"barn/odg_people/{v}_{r}_seed0", ("--ci", "--reference", "odg_people"), also=(f"barn/{v}_{r}_seed0",))
      for v in ("mapped", "unmapped") for r in ("turtlebot4", "jackal_box")),
    *(Tables(f"people_ahead/barn/{v}_{r}_seed0", ("--ci", "--reference", "odg_people_ahead"),
             also=(f"barn/{v}_{r}_seed0", f"barn/odg_people/{v}_{r}_seed0"))
      for v in ("mapped", "unmapped") for r in ("turtlebot4", "jackal_box")),
    *(Compare(f"barn/{v}_jackal_box_seed0/vs_jackal_disc.md", f"barn/{v}_jackal_seed0", f"barn/{v}_jackal_box_seed0",
              ("disc", "box")) for v in ("mapped", "unmapped")),
    Tables("randobs_safe", ("--ci",)),
    Tables("randobs_safe_static", ("--ci",)),
    Tables("procgen_val_corner/methods"),
    Tables("procgen_val_corner/safe_margin0.05"),
    Tables("procgen_val_corner/safe_margin0.025"),
    Tables("procgen_val_corner/safe_nostatic"),
    *(Tables(f"procgen_val_people/{v}", ("--ci",)) for v in (
        "methods", "caution0.1_tall1.0_grid", "caution0.2_tall1.0_grid", "caution0.1_all", "caution0.2_all",
        "nolook_tall1.0", "nolook_tall0.9", "look_tall1.0", "look_tall0.9", "shipped")),
    *(Tables(f"procgen_val_corner/{v}", ("--ci",)) for v in (
        "people_look", "people_nolook", "people_quiet1.0_blockoff", "people_quiet1.0_block0.5",
        "people_quiet2.0_blockoff", "people_quiet2.0_block0.5", "people_skipdyn",
        "people_dynamic_skipdyn_off", "people_dynamic_skipdyn_on", "people_dynamic_tall", "people_dynamic_structure",
        "people_structure")),
    *(Tables(f"procgen_val_people/{v}", ("--ci",)) for v in (
        "quiet1.0", "quiet2.0", "seeds_shipped", "seeds_tall_renew", "seeds_caution3", "static_shipped",
        "seeds_skipdyn", "static_skipdyn", "static_structure")),
    Tables("people_randobs", ("--ci", "--reference", "odg_people")),
    Tables("people_procgen", ("--ci", "--reference", "odg_people")),
    Tables("randobs_fixed_people", ("--ci", "--reference", "odg_people"), also=("randobs_fixed_mppi",)),
    Tables("randobs_reseed_people", ("--ci", "--reference", "odg_people"),
           also=("randobs_reseed", "randobs_reseed_mppi")),
    # odg_people_ahead on the reported sets, beside the archived rows of the same episodes
    Tables("people_ahead/randobs", ("--ci", "--reference", "odg_people_ahead"), also=("people_randobs",)),
    Tables("people_ahead/randobs_fixed", ("--ci", "--reference", "odg_people_ahead"),
           also=("randobs_fixed_people", "randobs_fixed_mppi")),
    Tables("people_ahead/reseed", ("--ci", "--reference", "odg_people_ahead"),
           also=("randobs_reseed_people", "randobs_reseed", "randobs_reseed_mppi")),
    Tables("people_ahead/procgen", ("--ci", "--reference", "odg_people_ahead"), also=("people_procgen",)),
    Tables("people_ahead/realistic", ("--ci", "--reference", "odg_people_ahead"),
           also=("randobs_realistic", "realistic_people")),
    # localizer=map (kept for odg_people_ahead by localizer_ahead_val), beside its own dead-reckoning runs of the
    # same episodes (localizer/ holds the other methods' runs with it, under two sensor settings: not joined)
    Tables("people_ahead/realistic_localizer", ("--ci",)),
    Aggregate("people_ahead/realistic_localizer", "variant_table", ("variant_table.md",),
              extra=("--key", "localizer._target_", "--methods", "odg_people_ahead"), also=("people_ahead/realistic",)),
    Tables("people_ahead/procgen_realistic", ("--ci", "--reference", "odg_people_ahead", "--env-prefix", "procgen",
                                              "--methods", "odg_plus_geo,odg_people,odg_people_ahead"),
           also=("procgen_realistic_safe_30", "procgen_realistic", "realistic_people")),
    Tables("people_ahead/procgen_realistic_localizer", ("--ci",)),
    Aggregate("people_ahead/procgen_realistic_localizer", "variant_table", ("variant_table.md",),
              extra=("--key", "localizer._target_", "--methods", "odg_people_ahead"), also=("people_ahead/procgen_realistic",)),
    Compare("people_ahead/procgen_realistic_localizer/ideal_vs_realistic.md", "people_ahead/procgen",
            "people_ahead/procgen_realistic_localizer", ("ideal", "realistic"), env_prefix="procgen"),
    Tables("people_randobs/first", ("--ci", "--reference", "odg_people")),
    Tables("people_procgen/first", ("--ci", "--reference", "odg_people")),
    Tables("people_randobs/tracker_1s", ("--ci", "--reference", "odg_people")),
    Tables("people_procgen/tracker_1s", ("--ci", "--reference", "odg_people")),
    Tables("randobs_mppi", ("--ci",)),
    Tables("randobs_fixed_mppi", ("--ci",)),
    Tables("randobs_reseed_mppi", ("--ci",)),
    Tables("randobs_realistic", ("--ci",)),
    Aggregate("randobs_realistic", "robustness_figure", ("robustness.csv", "robustness.md"),
              extra=("--env", "randobs"), ideal=("randobs_mppi", "randobs_safe", "paper_n10")),
    # ideal -> realistic over the same episodes, per ideal archive (McNemar exact over episode pairs)
    *(Compare(f"randobs_realistic/ideal_vs_realistic_{a}.md", a, "randobs_realistic", ("ideal", "realistic"),
              env_prefix="randobs") for a in ("paper_n10", "randobs_safe", "randobs_mppi")),
    Tables("procgen_realistic", ("--ci",)),
    # the paper's methods on eval offices 10-29 under realistic sensors, joined with offices 0-9: the claims on all 30
    Tables("procgen_realistic_30", ("--ci", "--methods", "nomad,navidiffusor,odg_full"), also=("procgen_realistic",)),
    Compare("procgen_realistic_30/ideal_vs_realistic.md", "procgen", "procgen_realistic_30", ("ideal", "realistic")),
    # odg_plus_geo and odg_people on offices 10-29 under realistic sensors, joined with offices 0-9: the target on all 30
    *_odg_people_realistic(""),  # tracks held 3 s, as shipped
    *_odg_people_realistic("/tracker_1s"),  # the runs before, with 1 s
    Tables("people_realistic", ("--ci",)),
    *(Compare(f"people_realistic/ideal_vs_realistic_{e}.md", a, "people_realistic", ("ideal", "realistic"),
              env_prefix=e) for e, a in (("randobs_dynamic", "people_randobs/tracker_1s"), ("procgen_dynamic", "people_procgen/tracker_1s"))),
    Aggregate("people_realistic", "mover_contacts", ("mover_contacts.md",)),
    Aggregate("procgen_realistic", "robustness_figure", ("robustness.csv", "robustness.md"),
              ideal=("procgen", "archive/v1/procgen")),  # v10's rows first; mppi (no policy) from v1's archive
    Aggregate("robustness", "robustness_figure", ("robustness.csv", "robustness.md"),
              ideal=("procgen", "archive/v1/procgen")),  # mppi's level 0 from v1's archive, as for procgen_realistic
    Aggregate("localizer_val", "variant_table", ("variant_table.md",),
              extra=("--key", "localizer._target_", "--key", "localizer.max_dist_m", "--key", "localizer.confirm_m")),
    Aggregate("localizer", "variant_table", ("variant_table.md",),  # beside the same episodes' dead-reckoning runs
              extra=("--key", "localizer._target_", "--methods", "odg_plus_geo,odg_people", "--compared-only"),
              also=("randobs_realistic", "procgen_realistic", "realistic_people/tracker_1s", "robustness")),
    Aggregate("sensor_factors", "robustness_figure", ("robustness.csv", "robustness.md"),  # one factor at a time, randobs
              extra=("--env", "randobs", "--methods", "odg_people,odg_safe", "--by-factor"),
              ideal=("people_randobs/tracker_1s", "randobs_safe"), also=("realistic_people/tracker_1s", "randobs_realistic")),
    Aggregate("latency_val", "variant_table", ("variant_table.md",), extra=("--key", "execution.compensate_latency")),
    Aggregate("narrow_val", "variant_table", ("variant_table.md",),
              extra=("--key", "selector.narrow_gain_m", "--key", "execution.narrow_turn_deg")),
    Aggregate("hidden_val", "variant_table", ("variant_table.md",),
              extra=("--key", "memory.hidden_max_m", "--key", "memory.structure_m")),
    Aggregate("clip_val", "variant_table", ("variant_table.md",),  # beside the same val episodes' shipped runs
              extra=("--key", "mapper.bev.clip_rows", "--methods", "odg_people"),
              also=("procgen_val_people/seeds_shipped", "procgen_val_people/static_shipped",
                    "procgen_val_corner/people_quiet1.0_block0.5")),
    Aggregate("clip_val", "mover_contacts", ("mover_contacts.md",)),
    Aggregate("tracker_val", "variant_table", ("variant_table.md",),  # beside the same val episodes' shipped runs
              extra=("--key", "memory.movers.max_age_s", "--methods", "odg_people", "--reference", "1.0"),
              also=("procgen_val_people/seeds_shipped", "procgen_val_people/static_shipped",
                    "procgen_val_corner/people_quiet1.0_block0.5", "procgen_val_corner/people_dynamic_skipdyn_off")),
    Aggregate("tracker_val", "mover_contacts", ("mover_contacts.md",)),
    Aggregate("blocked_val", "variant_table", ("variant_table.md",),  # beside the same val episodes' shipped runs
              extra=("--key", "replanner.blocked_ahead_m", "--key", "memory.movers.max_age_s", "--methods", "odg_people",
                     "--reference", "none,3.0"), also=("tracker_val",)),
    Aggregate("blocked_val", "mover_contacts", ("mover_contacts.md",)),
    Aggregate("localizer_ahead_val", "variant_table", ("variant_table.md",), extra=("--key", "localizer._target_")),
    Aggregate("caution_val", "variant_table", ("variant_table.md",),  # beside the same val episodes' shipped runs
              extra=("--key", "mapper.bev.tall_m", "--key", "execution.caution_v", "--reference", "0.9,0.1")),
    Aggregate("caution_drift", "variant_table", ("variant_table.md",),  # beside the same episodes' shipped runs
              extra=("--key", "localizer._target_", "--key", "memory.hidden_max_m", "--key", "memory.structure_m",
                     "--methods", "odg_people", "--compared-only"), also=("realistic_people/tracker_1s", "localizer")),
    Aggregate("caution_drift/people", "variant_table", ("variant_table.md",),  # beside people_realistic's runs
              extra=("--key", "memory.hidden_max_m", "--key", "memory.structure_m", "--compared-only"),
              also=("people_realistic",)),
    Aggregate("caution_drift/people", "mover_contacts", ("mover_contacts.md",)),
    Tables("numerics/default_epyc_avx2"),
    Tables("numerics/portable_epyc_avx2"),
    Tables("numerics/default_epyc_zen3"),
    Tables("numerics/portable_epyc_zen3"),
    Tables("numerics/onnx_epyc_zen3"),
    Tables("numerics/openvino_epyc_zen3"),
    Tables("numerics/onnx_procgen_slice_epyc_zen3", GEO),
    Compare("compare/paper.md", "archive/v1/paper", "paper"),
    Compare("compare/paper_n10_noobs.md", "archive/v1/paper_n10", "paper_n10", env_prefix="noobs"),
    Compare("compare/paper_n10_randobs.md", "archive/v1/paper_n10", "paper_n10", env_prefix="randobs"),
    Compare("compare/paper_n10_randobs_beyond.md", "archive/v1/paper_n10_randobs_geo", "paper_n10",
            env_prefix="randobs"),
    Compare("compare/paper_n10_noobs_v1_today.md", "v1_rerun/paper_n10", "paper_n10", ("v1_today", "v10"),
            env_prefix="noobs"),
    Compare("compare/paper_n10_randobs_v1_today.md", "v1_rerun/paper_n10", "paper_n10", ("v1_today", "v10"),
            env_prefix="randobs"),
    Compare("compare/procgen.md", "archive/v1/procgen", "procgen"),
    Compare("compare/procgen_v1_today.md", "v1_rerun/procgen", "procgen", ("v1_today", "v10")),
    Compare("compare/randobs_reseed.md", "archive/v1/randobs_reseed", "randobs_reseed"),
    Compare("numerics/default_vs_archive.md", "paper", "numerics/default_epyc_avx2", ("archive", "epyc_avx2")),
    Compare("numerics/default_zen3_vs_archive.md", "paper", "numerics/default_epyc_zen3", ("archive", "epyc_zen3")),
    Compare("numerics/portable_zen1_vs_zen3.md", "numerics/portable_epyc_avx2", "numerics/portable_epyc_zen3",
            ("zen1", "zen3")),
    Compare("numerics/onnx_vs_fast_zen3.md", "numerics/default_epyc_zen3", "numerics/onnx_epyc_zen3", ("fast", "onnx")),
    Compare("numerics/openvino_vs_fast_zen3.md", "numerics/default_epyc_zen3", "numerics/openvino_epyc_zen3",
            ("fast", "openvino")),
    Compare("numerics/onnx_vs_archive_procgen_slice.md", "procgen", "numerics/onnx_procgen_slice_epyc_zen3",
            ("archive", "onnx_zen3")),
    Compare("numerics/portable_vs_default.md", "numerics/default_epyc_avx2", "numerics/portable_epyc_avx2",
            ("default", "portable")),
    Compare("v1_rerun/archive_commit_replay/vs_archive.md", "archive/v1/paper_n10",
            "v1_rerun/archive_commit_replay", ("archive_16dec", "d2726c8_21dec")),
    Compare("v1_rerun/archive_commit_replay/vs_v1_rerun.md", "v1_rerun/archive_commit_replay",
            "v1_rerun/paper_n10", ("d2726c8_21dec", "v1_rerun_19dec")),
    # the first checkpoint's archives (superseded by the v10 sweeps above; docs/results/README.md)
    Tables("archive/v1/paper"),
    Tables("archive/v1/paper_n10"),
    Tables("archive/v1/paper_n10/randobs", ("--env-prefix", "randobs", "--methods",
                                            "odg_noca,odg_full_guidance_only,odg_full,odg_plus"),
           records=f"archive/v1/paper_n10/{ARCHIVE}"),
    Tables("archive/v1/paper_n10_randobs_geo", GEO),
    Tables("archive/v1/procgen", GEO),
    Tables("archive/v1/procgen/without_mppi_geo",
           ("--methods", "nomad,navidiffusor,odg_noca,odg_full,odg_plus"), records=f"archive/v1/procgen/{ARCHIVE}"),
    Tables("archive/v1/procgen/without_geo",
           ("--methods", "nomad,navidiffusor,odg_noca,odg_full,odg_plus,mppi"), records=f"archive/v1/procgen/{ARCHIVE}"),
    Tables("archive/v1/randobs_reseed", GEO),
    Tables("archive/v1/randobs_reseed/without_geo", ("--methods", "odg_full,odg_plus"),
           records=f"archive/v1/randobs_reseed/{ARCHIVE}"),
)


def _runner(name: str):
    spec = importlib.util.spec_from_file_location(f"_odg_runner_{name}", ROOT / "runners" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def build(b: Tables | Compare | Aggregate, out: Path, quiet: bool = True) -> list[Path]:
    """Run one build into ``out`` (a fresh folder); returns the table files it wrote there."""
    out.mkdir(parents=True, exist_ok=True)
    script = {Tables: "tables", Compare: "compare_policies"}.get(type(b)) or b.script
    sink = io.StringIO()
    with contextlib.redirect_stdout(sink) if quiet else contextlib.nullcontext():
        rc = _runner(script).main(b.argv(out))
    if rc:
        raise SystemExit(f"{b.command()}: exit {rc}\n{sink.getvalue()}")
    made = sorted(p for p in out.iterdir() if p.is_file())
    return [p for p in made if p.name in b.files] if isinstance(b, Aggregate) else made


def built_names(b: Tables | Compare | Aggregate, folder: Path) -> list[str]:
    """The tracked files of ``folder`` that build ``b`` makes."""
    if isinstance(b, Compare):
        return [Path(b.file).name]
    if isinstance(b, Aggregate):
        return list(b.files)
    return sorted({p.name for g in TABLE_GLOBS for p in folder.glob(g)})


def check(builds=BUILDS) -> list[str]:
    """Rebuild every build into a temp dir; the problems (missing or differing files), empty when all agree."""
    problems = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, b in enumerate(builds):
            out = Path(tmp) / str(i)
            made = {p.name for p in build(b, out)}
            for name in built_names(b, RESULTS / b.folder):
                if name not in made:
                    problems.append(f"{b.folder}/{name}: not made by `{b.command()}`")
                elif not filecmp.cmp(RESULTS / b.folder / name, out / name, shallow=False):
                    problems.append(f"{b.folder}/{name}: differs from `{b.command()}`")
            if isinstance(b, Tables):
                for name in sorted(made - set(built_names(b, RESULTS / b.folder))):
                    problems.append(f"{b.folder}/{name}: made by `{b.command()}` but not in the tree")
    return problems


def rebuild_in_place(builds=BUILDS) -> None:
    """Every build into a temp dir, then its table files copied over the tree's."""
    with tempfile.TemporaryDirectory() as tmp:
        for i, b in enumerate(builds):
            print(f"[tables-all] {b.command()}", flush=True)
            dest = RESULTS / b.folder
            dest.mkdir(parents=True, exist_ok=True)
            for f in build(b, Path(tmp) / str(i)):
                shutil.copyfile(f, dest / f.name)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="rebuild into a temp dir and compare; exit 1 on a difference")
    ap.add_argument("--list", action="store_true", help="print the commands")
    a = ap.parse_args(argv)
    if a.list:
        print("\n".join(b.command() for b in BUILDS))
        return 0
    if a.check:
        problems = check()
        print("\n".join(problems) if problems else f"[tables-all] {len(BUILDS)} builds: every file identical")
        return 1 if problems else 0
    rebuild_in_place()
    print(f"[tables-all] {len(BUILDS)} builds rebuilt in place (git status docs/results shows what changed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
