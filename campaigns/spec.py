"""The campaign spec (``graspcert campaign SPEC.toml``), read and checked.

docs/campaigns.md is the user's account of every key.  A spec names where scenarios
come from (files, globs relative to the spec, built-in names; random scenes of a
family), a grid of scenario keys whose every combination is run, the baselines to
compare with, a timeout per run, and optionally another implementation to run instead
of the reference.  :func:`expand` turns it into the ordered list of runs; the order,
and so every run's id, depends only on the spec and the files it names.

Errors are :class:`SpecError`: one line naming the key and what is wrong.
"""

from __future__ import annotations

import copy
import glob
import hashlib
import itertools
import json
import shlex
import string
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from graspcert import scenarios
from graspcert.reference.scenario_fields import (
    ARM_KEYS,
    SCENARIO_KEYS,
    TABLE_KEYS,
    URDF_KEYS,
    set_dotted,
)
from graspcert.traces.files import FileProblem, file_text

DEFAULT_TIMEOUT = 300.0  # seconds of wall time per run
KEYS = {"name", "description", "scenarios", "generate", "grid", "compare", "timeout",
        "producer"}


class SpecError(ValueError):
    """A campaign spec that cannot be used; the message names the key."""


@dataclass(frozen=True)
class Generate:
    """``[generate]``: ``count`` random scenes of ``family`` from ``seed``."""

    family: str
    count: int
    seed: int
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Spec:
    name: str
    description: str
    folder: Path  # the spec's folder: globs and files are relative to it
    scenarios: tuple[str, ...]
    generate: tuple[Generate, ...]
    grid: tuple[tuple[str, tuple[Any, ...]], ...]  # (dotted key, values), in spec order
    omniscient: bool
    breadth_first: bool
    timeout: float
    producer: tuple[str, ...] | None  # the command's words, with {scenario} and {trace}
    text: str  # the spec file as read

    @property
    def grid_keys(self) -> list[str]:
        return [k for k, _ in self.grid]


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign: the scenario to run and how it came about."""

    run: str  # the id: the run's position in the campaign, zero-padded
    key: str  # a digest of everything that makes the run what it is (checked by --resume)
    data: dict[str, Any]  # the scenario mapping, grid values applied
    folder: str | None  # where relative files of the scenario are looked for
    source: str  # the file, the built-in name, or "family:<name>"
    family: str | None
    seed: int | None
    index: int | None
    grid: dict[str, Any]
    omniscient: bool
    breadth_first: bool
    timeout: float
    producer: tuple[str, ...] | None


def _err(key: str, msg: str) -> SpecError:
    return SpecError(f"{key}: {msg}" if key else msg)


def _int(key: str, v: object, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise _err(key, f"expected a whole number, got {v!r}")
    if v < low:
        raise _err(key, f"expected at least {low}, got {v}")
    return v


def _generate(key: str, t: object) -> Generate:
    if not isinstance(t, dict):
        raise _err(key, "expected a table (family, count, seed, params)")
    unknown = sorted(set(t) - {"family", "count", "seed", "params"})
    if unknown:
        raise _err(f"{key}.{unknown[0]}", "unknown key (allowed: family, count, seed, params)")
    fam = t.get("family")
    if not isinstance(fam, str) or not fam:
        raise _err(f"{key}.family", "missing or not a string")
    from graspcert.campaigns import families  # the families' own checks name the key

    if fam not in families.FAMILIES:
        raise _err(f"{key}.family", f"unknown family {fam!r} (families: "
                   f"{', '.join(sorted(families.FAMILIES))})")
    count = _int(f"{key}.count", t.get("count", 1), 1)
    seed = _int(f"{key}.seed", t.get("seed", 0), 0)
    params = t.get("params", {})
    if not isinstance(params, dict):
        raise _err(f"{key}.params", "expected a table")
    try:
        families.generate(fam, seed, 0, params)  # the params are checked by the family
    except families.FamilyError as e:
        raise _err(f"{key}.params", str(e)) from None
    return Generate(fam, count, seed, dict(params))


def _not_a_scenario_key(parts: list[str]) -> str | None:
    """Why a dotted grid key names no key a scenario may hold, or None: its table and the
    key in it are checked against the loader's own lists (deeper parts are the
    loader's to check, run by run)."""
    top, key = parts[0], parts[1]
    if top not in SCENARIO_KEYS:
        return (f"not a scenario key: there is no [{top}] (scenario keys: "
                f"{', '.join(sorted(SCENARIO_KEYS))})")
    if top == "obstacles":
        return "not a scenario key: obstacles is a list of tables, which a grid cannot index"
    if top not in TABLE_KEYS and top != "robot":
        return f"not a scenario key: {top} is a string, not a table"
    known = ARM_KEYS | URDF_KEYS if top == "robot" else TABLE_KEYS[top]
    if key not in known:
        return f"not a scenario key: [{top}] has no {key!r} (its keys: {', '.join(sorted(known))})"
    return None


def _grid(t: object) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    if not isinstance(t, dict):
        raise _err("grid", "expected a table of dotted scenario keys, each a list of values")
    out = []
    for k, vals in t.items():
        if isinstance(vals, dict):  # [grid] sensor.radius = [...] is a nested table in TOML
            raise _err(f"grid.{k}", 'quote dotted keys: "sensor.radius" = [0.1, 0.2]')
        parts = k.split(".")
        if len(parts) < 2 or not all(parts):
            raise _err(f"grid.{k}", "expected a dotted scenario key such as \"sensor.radius\"")
        why = _not_a_scenario_key(parts)
        if why is not None:
            raise _err(f"grid.{k}", why)
        if not isinstance(vals, list) or not vals:
            raise _err(f"grid.{k}", "expected a non-empty list of values")
        out.append((k, tuple(vals)))
    return tuple(out)


def _producer(t: object, folder: Path) -> tuple[str, ...]:
    if not isinstance(t, dict):
        raise _err("producer", "expected a table with command")
    unknown = sorted(set(t) - {"command"})
    if unknown:
        raise _err(f"producer.{unknown[0]}", "unknown key (allowed: command)")
    cmd = t.get("command")
    if not isinstance(cmd, str) or not cmd.strip():
        raise _err("producer.command", "missing or not a string")
    try:
        words = tuple(shlex.split(cmd))
    except ValueError as e:
        raise _err("producer.command", f"cannot split into words ({e})") from None
    names: set[str] = set()
    for w in words:
        try:
            for _, name, _, _ in string.Formatter().parse(w):
                if name is not None:
                    names.add(name)
        except ValueError as e:
            raise _err("producer.command", f"{w!r}: {e}") from None
    bad = sorted(names - {"scenario", "trace"})
    if bad:
        raise _err("producer.command", f"unknown placeholder {{{bad[0]}}} (allowed: "
                   "{scenario}, {trace}; write {{ and }} for braces)")
    if "trace" not in names:
        raise _err("producer.command", "must name {trace}, where the trace is written")
    return tuple(_from_spec_folder(w, folder) for w in words)


def _from_spec_folder(word: str, folder: Path) -> str:
    """A command word as the run must see it: the command runs in a fresh temporary
    folder, so a relative path (a word that starts with ``./`` or ``../``, such as
    ``./my-planner``, or one that names a file or folder beside the spec, such as
    ``planner.py`` or ``bin/planner``) becomes the absolute path against the spec's
    folder.  Placeholders, options and other words (a program on PATH) are left as
    written."""
    if "{" in word or word.startswith("-") or Path(word).is_absolute():
        return word
    there = folder / word
    if word.startswith(("./", "../")) or there.exists():
        return str(there.resolve())
    return word


def _toml(text: str, where: str) -> dict[str, Any]:
    """tomllib's reading, its errors as one line after ``where``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{where}not valid TOML ({e})") from None
    except RecursionError:  # tomllib recurses once per level of nesting
        raise SpecError(f"{where}not valid TOML (nested too deeply)") from None
    except ValueError as e:
        raise SpecError(f"{where}not valid TOML ({str(e).splitlines()[0][:100]})") from None


def parse(text: str, folder: Path, where: str = "") -> Spec:
    """Check a spec's text; ``folder`` is where its relative names are looked for."""
    data = _toml(text, where)
    unknown = sorted(set(data) - KEYS)
    if unknown:
        raise _err(unknown[0], f"unknown key (allowed: {', '.join(sorted(KEYS))})")
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise _err("name", "missing, or not a non-empty string")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise _err("description", "expected a string")
    scen = data.get("scenarios", [])
    if not isinstance(scen, list) or not all(isinstance(s, str) and s for s in scen):
        raise _err("scenarios", "expected a list of file names, globs or built-in names")
    gen_raw = data.get("generate", [])
    if isinstance(gen_raw, dict):
        gens: tuple[Generate, ...] = (_generate("generate", gen_raw),)
    elif isinstance(gen_raw, list):
        gens = tuple(_generate(f"generate[{i}]", t) for i, t in enumerate(gen_raw))
    else:
        raise _err("generate", "expected a table, or [[generate]] tables")
    if not scen and not gens:
        raise SpecError("no runs: give scenarios = [...] or a [generate] table")
    grid = _grid(data.get("grid", {}))
    cmp_ = data.get("compare", {})
    if not isinstance(cmp_, dict):
        raise _err("compare", "expected a table (omniscient, breadth_first)")
    unknown = sorted(set(cmp_) - {"omniscient", "breadth_first"})
    if unknown:
        raise _err(f"compare.{unknown[0]}", "unknown key (allowed: omniscient, breadth_first)")
    flags = {}
    for k in ("omniscient", "breadth_first"):
        v = cmp_.get(k, False)
        if not isinstance(v, bool):
            raise _err(f"compare.{k}", f"expected true or false, got {v!r}")
        flags[k] = v
    timeout = data.get("timeout", DEFAULT_TIMEOUT)
    if isinstance(timeout, bool) or not isinstance(timeout, int | float) or not timeout > 0:
        raise _err("timeout", f"expected a positive number of seconds, got {timeout!r}")
    producer = _producer(data["producer"], folder) if "producer" in data else None
    return Spec(name.strip(), desc, folder, tuple(scen), gens, grid, flags["omniscient"],
                flags["breadth_first"], float(timeout), producer, text)


def load(path: str | Path) -> Spec:
    p = Path(path)
    if not p.exists():
        raise SpecError(f"{p}: no such file")
    try:
        text = file_text(p)
    except FileProblem as e:
        raise SpecError(f"{p}: {e}") from None
    try:
        return parse(text, p.resolve().parent, "")
    except SpecError as e:
        raise SpecError(f"{p}: {e}") from None


def _read_toml(path: Path, entry: str) -> dict[str, Any]:
    try:
        text = file_text(path)
    except FileProblem as e:
        raise _err(f"scenarios: {entry}", f"{path}: {e}") from None
    return _toml(text, f"scenarios: {entry}: {path}: ")


def sources(spec: Spec) -> list[tuple[str, dict[str, Any], str | None]]:
    """(source, scenario mapping, folder) for every entry of ``scenarios``, in order;
    a glob gives its files in sorted order."""
    out: list[tuple[str, dict[str, Any], str | None]] = []
    for entry in spec.scenarios:
        p = spec.folder / entry
        if glob.has_magic(entry):
            files = sorted(Path(f) for f in glob.glob(str(p)) if Path(f).is_file())
            if not files:
                raise _err("scenarios", f"{entry!r} matches no file (in {spec.folder})")
            for f in files:
                out.append((_shown(f, spec.folder), _read_toml(f, entry), str(f.parent)))
        elif p.is_file():
            out.append((entry, _read_toml(p, entry), str(p.parent)))
        elif entry in scenarios.names():
            bp = scenarios.path(entry)
            out.append((entry, _read_toml(bp, entry), str(bp.parent)))
        else:
            raise _err("scenarios", f"{entry!r} is neither a file (in {spec.folder}) nor a "
                       f"built-in scenario (built-ins: {', '.join(scenarios.names())})")
    return out


def _shown(f: Path, folder: Path) -> str:
    try:
        return str(f.resolve().relative_to(folder))
    except ValueError:
        return str(f)


def apply_grid(data: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of a scenario mapping with each dotted key set to its value."""
    out = copy.deepcopy(dict(data))
    for key, v in values.items():
        bad = set_dotted(out, key, v)
        if bad is not None:
            raise _err(f"grid.{key}", f"{bad} is not a table in scenario "
                       f"{out.get('name', '?')!r}")
    return out


def _digest(*parts: object) -> str:
    blob = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()[:16]


def expand(spec: Spec) -> list[RunSpec]:
    """Every run of the campaign, in order: each scenario source (``scenarios`` in
    order, then each ``[generate]`` scene by index), under every grid combination (the
    grid keys in spec order, the last varying fastest)."""
    base: list[tuple[str, dict[str, Any], str | None, str | None, int | None, int | None]] = [
        (src, data, folder, None, None, None) for src, data, folder in sources(spec)]
    for g in spec.generate:
        from graspcert.campaigns import families

        for i in range(g.count):
            data = families.generate(g.family, g.seed, i, g.params)
            base.append((f"family:{g.family}", data, None, g.family, g.seed, i))
    keys = spec.grid_keys
    combos = list(itertools.product(*(vals for _, vals in spec.grid)))
    width = max(5, len(str(len(base) * len(combos) - 1)))
    runs: list[RunSpec] = []
    for src, data, folder, fam, seed, idx in base:
        for combo in combos:
            values = dict(zip(keys, combo, strict=True))
            applied = apply_grid(data, values)
            n = len(runs)
            key = _digest(applied, spec.omniscient, spec.breadth_first, spec.timeout,
                          spec.producer)
            runs.append(RunSpec(f"{n:0{width}d}", key, applied, folder, src, fam, seed, idx,
                                values, spec.omniscient, spec.breadth_first, spec.timeout,
                                spec.producer))
    return runs
