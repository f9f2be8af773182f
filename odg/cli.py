"""Entry-point helpers: user errors as one line on stderr, tracebacks only on request."""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

from odg.errors import OdgError


def debug_enabled() -> bool:
    return os.environ.get("HYDRA_FULL_ERROR") == "1" or os.environ.get("ODG_DEBUG") == "1"


def error_lines(e: OdgError) -> list[str]:
    """The lines an error prints: one per problem of a config error, else its message."""
    return list(getattr(e, "lines", None) or [str(e)])


@contextlib.contextmanager
def user_errors(cell: str | None = None):
    """Turn an :class:`OdgError` into ``error: <message>`` on stderr (one line per problem of a
    :class:`odg.schema.ConfigError`) and exit code 2.

    ``cell`` (a multirun job's overrides) is for a sweep: the error line names the cell, the
    failure is noted for :func:`cell_failures` and the exception is swallowed, so Hydra goes on
    with the other cells (the code after the ``with`` block runs instead)."""
    try:
        yield
    except OdgError as e:
        if debug_enabled():
            raise
        where = f"[{cell}] " if cell is not None else ""
        for line in error_lines(e):
            print(f"error: {where}{line}", file=sys.stderr, flush=True)
        if cell is None:
            sys.exit(2)
        note_cell_failure(cell)


_FAILED_CELLS_ENV = "ODG_FAILED_CELLS_FILE"


def note_cell_failure(cell: str) -> None:
    """Append a failed cell to the file :func:`cell_failures` set up (inherited by launcher
    worker processes through the environment); no-op outside it."""
    path = os.environ.get(_FAILED_CELLS_ENV)
    if not path:
        return
    try:
        with open(path, "a") as f:
            f.write(cell.replace("\n", " ") + "\n")
    except OSError:
        pass


@contextlib.contextmanager
def cell_failures():
    """Around a (multi)run: exit code 2 after it if any sweep cell failed. A failed cell does not
    stop the sweep (see :func:`user_errors`): Hydra runs the others, the results callback writes
    results.csv from their records, and only then does the process exit non-zero."""
    import tempfile

    fd, path = tempfile.mkstemp(prefix="odg_failed_cells_", suffix=".txt")
    os.close(fd)
    before = os.environ.get(_FAILED_CELLS_ENV)
    os.environ[_FAILED_CELLS_ENV] = path
    try:
        yield
    finally:
        try:
            failed = [ln for ln in Path(path).read_text().splitlines() if ln.strip()]
        except OSError:
            failed = []
        Path(path).unlink(missing_ok=True)
        if before is None:
            os.environ.pop(_FAILED_CELLS_ENV, None)
        else:
            os.environ[_FAILED_CELLS_ENV] = before
    if failed:
        print(f"[sweep] {len(failed)} cell(s) failed (error lines on stderr); the other cells ran", flush=True)
        sys.exit(2)


def _searchpath_dirs(argv: list[str]) -> list[Path]:
    """Directories of ``hydra.searchpath=[file://...]`` overrides (user config dirs)."""
    dirs = []
    for a in argv:
        if a.lstrip("+").startswith("hydra.searchpath="):
            for item in a.split("=", 1)[1].strip("[]").split(","):
                item = item.strip().strip("'\"")
                if item.startswith("file://"):
                    dirs.append(Path(item[len("file://"):]))
    return dirs


def _yaml_problem(f: Path) -> str | None:
    import yaml

    try:
        yaml.safe_load(f.read_text())
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        return f"{f}: not valid YAML{line}: {getattr(e, 'problem', None) or e}"
    return None


def check_group_choices(argv: list[str], conf_dir: Path) -> str | None:
    """One-line message for a command-line choice of a config group that does not exist
    (``method=bogus``), checked before Hydra composes (whose message spans many lines)."""
    roots = [conf_dir, *_searchpath_dirs(argv)]
    for a in argv:
        if a.startswith("-") or "=" not in a or a.startswith(("hydra.", "hydra/", "~")):
            continue
        key, val = a.split("=", 1)
        key = key.lstrip("+")
        if not any((r / key).is_dir() for r in roots) or val in ("", "null"):
            continue
        for choice in val.split(","):
            choice = choice.strip()
            if choice.startswith(("choice(", "range(", "glob(")):
                continue
            files = [r / key / f"{choice}.yaml" for r in roots if (r / key / f"{choice}.yaml").is_file()]
            if files:
                problem = _yaml_problem(files[-1])  # a later search-path entry wins in Hydra
                if problem:
                    return problem
                continue
            options = sorted({p.stem for r in roots if (r / key).is_dir() for p in (r / key).glob("*.yaml")})
            hint = "" if len(roots) > 1 or key != "env" else (
                "; for a layout outside the repo add hydra.searchpath=[file:///abs/dir] with /abs/dir/env/<name>.yaml")
            return f"unknown {key} {choice!r}; choose one of: {', '.join(options)}{hint}"
    return None


_KNOWN_FLAGS = ("-m", "--multirun")  # the only flags the key check understands; any other: skip it
_MAX_COMPOSES = 16  # group choices of a sweep checked one at a time (not their product), at most this many


def _group_choices(o) -> list[str]:
    """A group override as one override per choice (a sweep over a group: each of its choices)."""
    if o.is_delete():
        return [o.input_line]
    prefix = "++" if o.is_force_add() else ("+" if o.is_add() else "")
    name = o.key_or_group + (f"@{o.package}" if o.package else "")
    if o.is_sweep_override():
        choices = list(o.sweep_string_iterator())  # glob() needs Hydra's loader: raises
        if not choices:
            raise ValueError("empty sweep")
        return [f"{prefix}{name}={c}" for c in choices]
    return [o.input_line]


def check_override_keys(argv: list[str], conf_dir: Path) -> list[str]:
    """One line per ``key=value`` (command line, or ``hydra.sweeper.params`` of a multirun) whose
    key does not exist in the composed config, with the nearest existing keys
    (:func:`odg.schema.unknown_key_message`) or the option of its group that has it. Checked
    before Hydra composes, whose message spans several lines and names no alternative.

    The config is composed with Hydra's compose API and the same group choices; for a sweep over
    groups, with the first choice of each and then with each other choice of one group at a time
    (Hydra fails on the first cell that lacks the key). Keys under ``hydra.``, added (``+key``)
    or deleted ones are left to Hydra, and so is anything this pre-check cannot decide (no line)."""
    if any(a.startswith("-") and a not in _KNOWN_FLAGS for a in argv):
        return []  # --config-name, --config-dir, ...: another config than conf/config.yaml
    multirun = any(a in _KNOWN_FLAGS for a in argv)
    tokens = [a for a in argv if a not in _KNOWN_FLAGS]
    roots = [conf_dir, *_searchpath_dirs(argv)]
    try:
        from hydra import compose, initialize_config_dir
        from hydra.core.override_parser.overrides_parser import OverridesParser
        from omegaconf import OmegaConf

        parser = OverridesParser.create()

        def is_group(o) -> bool:
            g = o.key_or_group
            return "/" in g or o.package is not None or any((r / g).is_dir() for r in roots)

        def split(ovs):
            groups, keys, added = {}, [], []  # groups: override's left side -> its choices
            for o in ovs:
                k = o.key_or_group
                if is_group(o):
                    groups[o.input_line.split("=", 1)[0].lstrip("+~")] = _group_choices(o)
                elif k.startswith("hydra."):
                    if k == "hydra.searchpath":
                        groups[k] = [o.input_line]
                elif o.is_add() or o.is_force_add():
                    added.append(k)
                elif not o.is_delete() and "[" not in k:
                    keys.append(k)
            return groups, keys, added

        groups, keys, added = split(parser.parse_overrides(tokens))
        if not keys and not multirun:
            return []
        with initialize_config_dir(config_dir=str(conf_dir.resolve()), version_base="1.3", job_name="odg_check"):
            def cfg_of(choice: dict) -> dict:
                cfg = compose("config", overrides=[v[0] for v in choice.values()], return_hydra_config=True)
                return OmegaConf.to_container(cfg, resolve=False)

            if multirun:  # the sweeper's own params (e.g. +sweep=guidance); the command line wins
                params = (cfg_of(groups)["hydra"].get("sweeper") or {}).get("params") or {}
                p_groups, p_keys, p_added = split(parser.parse_overrides([f"{k}={v}" for k, v in params.items()]))
                groups = {**{k: v for k, v in p_groups.items() if k not in groups}, **groups}
                keys, added = p_keys + keys, p_added + added
            keys = [k for k in dict.fromkeys(keys) if not any(k == a or k.startswith(a + ".") for a in added)]
            if not keys:
                return []
            variants = [{k: v[:1] for k, v in groups.items()}]
            for g, alts in groups.items():
                variants += [{**variants[0], g: [a]} for a in alts[1:]]
            trees = [cfg_of(v) for v in variants[:_MAX_COMPOSES]]
    except Exception:  # noqa: BLE001 - only a pre-check: Hydra reports what it cannot decide
        return []
    from odg.schema import config_keys, unknown_key_message

    out = []
    for k in keys:
        for tree in trees:
            if _key_exists(tree, k):
                continue
            choices = tree.get("hydra", {}).get("runtime", {}).get("choices", {})
            tree = {n: v for n, v in tree.items() if n != "hydra"}
            group = k.split(".", 1)[0]
            others = _options_with_key(k, roots) if "." in k else []
            if others and choices.get(group) not in others:
                out.append(f"unknown key {k} with {group}={choices.get(group)}; it exists with "
                           + " or ".join(f"{group}={o}" for o in others))
            else:
                out.append(unknown_key_message(k, config_keys(tree)))
            break
    return out


def _key_exists(tree, key: str) -> bool:
    from odg.schema import select_key

    return select_key(tree, key)[0]


def _options_with_key(key: str, roots: list[Path]) -> list[str]:
    """Options of the group ``key`` starts with whose YAML holds the rest of ``key``
    (``selector.num_headings`` -> ``traversability``); options in another package are skipped."""
    import yaml

    group, rest = key.split(".", 1)
    found: list[str] = []
    for r in roots:
        d = r / group
        for f in sorted(d.glob("*.yaml")) if d.is_dir() else []:
            try:
                text = f.read_text()
                if "@package" in "".join(text.splitlines(True)[:3]):
                    continue
                if _key_exists(yaml.safe_load(text) or {}, rest) and f.stem not in found:
                    found.append(f.stem)
            except Exception:  # noqa: BLE001 - a broken option is reported when chosen
                continue
    return found


def _static_dir_prefix(value: str) -> Path | None:
    """The leading part of a Hydra output-dir value that holds no interpolation:
    ``outputs/${now:%Y-%m-%d}/x`` -> ``outputs``; ``/tmp/runs/a`` -> ``/tmp/runs/a``."""
    value = value.strip().strip("'\"")
    if "${" in value:
        value = value[: value.index("${")]
        value = value[: value.rfind("/") + 1] if "/" in value else ""
    value = value.rstrip("/") or ("/" if value.startswith("/") else "")
    return Path(value) if value else None


def _config_output_dir(conf_dir: Path, key: str) -> str | None:
    """``hydra.run.dir`` / ``hydra.sweep.dir`` as written in ``<conf_dir>/config.yaml``."""
    try:
        import yaml

        node = yaml.safe_load((conf_dir / "config.yaml").read_text()) or {}
        v = node.get("hydra", {}).get(key, {}).get("dir")
        return v if isinstance(v, str) else None
    except Exception:  # noqa: BLE001 - only a pre-check; Hydra reports its own errors
        return None


def check_output_dir(argv: list[str], conf_dir: Path) -> str | None:
    """One-line message when the run dir (or, with ``-m``, the sweep dir) cannot be created or
    written. Hydra creates it before any of our code runs and fails with a traceback."""
    multirun = any(a in ("-m", "--multirun") for a in argv)
    key = "sweep" if multirun else "run"
    value = None
    for a in argv:
        k, _, v = a.lstrip("+").partition("=")
        if k == f"hydra.{key}.dir" and _:
            value = v
    other_config = any(a.split("=", 1)[0] in ("--config-name", "-cn", "--config-path", "-cp", "--config-dir", "-cd")
                       for a in argv)
    if value is None and not other_config:  # another primary config may set another dir
        value = _config_output_dir(conf_dir, key)
    if value is None:
        return None
    target = _static_dir_prefix(value)
    if target is None:
        return None
    hint = f"set hydra.{key}.dir=<a writable dir>"
    p = target if target.is_absolute() else Path.cwd() / target
    while not p.exists() and p != p.parent:  # the first ancestor that exists decides
        if p.is_symlink():  # a dangling link cannot be created through
            return f"output dir {value} cannot be created: {p} is a broken link; {hint}"
        p = p.parent
    if not p.is_dir():
        return f"output dir {value} cannot be created: {p} is not a directory; {hint}"
    if not os.access(p, os.W_OK | os.X_OK):
        return f"output dir {value} is not writable: no write permission on {p}; {hint}"
    return None


def ensure_writable_dir(out_dir: Path) -> None:
    """Create ``out_dir`` and check that a file can be written there, or raise one line."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OdgError(f"output dir {out_dir} is not writable ({e.strerror}); set hydra.run.dir=<a writable dir>") from None


def guard_cli(conf_dir: Path) -> None:
    """Exit with one line for an unknown config-group choice on the command line, for each
    ``key=value`` whose key does not exist (with the nearest keys), or for an output dir that
    cannot be written (checked before Hydra creates it)."""
    if debug_enabled():
        return
    argv = sys.argv[1:]
    if any(a in ("-h", "--help", "--hydra-help", "--version", "--cfg", "-c", "--info", "-i",
                 "--shell-completion", "-sc") or a.startswith(("--cfg=", "--info=")) for a in argv):
        msg = check_group_choices(argv, conf_dir)  # nothing is written: skip the dir check
        msgs = [msg] if msg else []
    else:
        msg = check_group_choices(argv, conf_dir)
        msgs = [msg] if msg else (check_override_keys(argv, conf_dir)
                                  or [m for m in [check_output_dir(argv, conf_dir)] if m])
    if msgs:
        for m in msgs:
            print(f"error: {m}", file=sys.stderr, flush=True)
        sys.exit(2)
