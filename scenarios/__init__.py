"""The built-in scenarios: TOML files shipped with the package (docs/scenarios.md)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

DEFAULT = "two-link-detour"


def names() -> list[str]:
    """Built-in scenario names, sorted."""
    return sorted(
        p.name[: -len(".toml")]
        for p in resources.files(__package__ or "graspcert.scenarios").iterdir()
        if p.name.endswith(".toml")
    )


def path(name: str) -> Path:
    """The file of a built-in scenario (KeyError if there is none of that name)."""
    if name not in names():
        raise KeyError(name)
    return Path(str(resources.files(__package__ or "graspcert.scenarios").joinpath(f"{name}.toml")))
