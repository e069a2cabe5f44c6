"""Write a scenario mapping back as TOML (the standard library only reads TOML).

Used where a campaign hands a scenario to another program (``[producer]``): the
scenario as run (with the grid's values applied) is written to a file that any TOML
reader gives back equal (tests/campaigns/test_spec.py checks the round trip).  Only
what scenarios hold: tables, arrays of tables, inline tables, arrays, strings,
integers, floats and booleans.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from typing import Any

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


class TomlWriteError(ValueError):
    """A value that TOML cannot hold (None, an object, a key that is not a string)."""


def _key(k: object) -> str:
    if not isinstance(k, str):
        raise TomlWriteError(f"a TOML key must be a string, got {k!r}")
    return k if _BARE.match(k) else _string(k)


def _string(s: str) -> str:
    """A TOML basic string: JSON's escapes are TOML's; DEL must be escaped too."""
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        r = repr(v)
        return r if any(c in r for c in ".en") else r + ".0"
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TomlWriteError(f"TOML cannot hold {type(v).__name__} value {v!r}")


def _is_table_array(v: object) -> bool:
    return isinstance(v, list | tuple) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _table(out: list[str], path: list[str], t: Mapping[str, Any]) -> None:
    """Scalars and arrays of this table first, then its sub-tables and table arrays."""
    later: list[tuple[str, Any]] = []
    for k, v in t.items():
        if isinstance(v, Mapping) or _is_table_array(v):
            later.append((k, v))
        else:
            out.append(f"{_key(k)} = {_value(v)}")
    for k, v in later:
        sub = [*path, _key(k)]
        if isinstance(v, Mapping):
            out.append("")
            out.append(f"[{'.'.join(sub)}]")
            _table(out, sub, v)
        else:
            for item in v:
                out.append("")
                out.append(f"[[{'.'.join(sub)}]]")
                _table(out, sub, item)


def dumps(data: Mapping[str, Any]) -> str:
    """The TOML text of ``data``; ``tomllib.loads(dumps(data)) == data``."""
    out: list[str] = []
    _table(out, [], data)
    return "\n".join(out).lstrip("\n") + "\n"
