"""Hypothesis strategies over the one scene generator, :mod:`graspcert.campaigns.scenes`.

The builders there take a source of draws; :class:`Drawn` is hypothesis's, so that
hypothesis picks (and shrinks) every number a scene is made of:

* :data:`honest_scenes`: a seed, drawn and shrunk as an integer, mapped to its honest
  scene (``scenes.honest_scene``);
* :func:`cspace_scenarios`, :func:`arm_scenarios`: the honest sweep's builders on the
  small lattices of ``scenes.SMALL`` (the omniscient oracle's and networkx's scenes);
  every scene they give loads (``scenes.first_accepted`` draws again while the loader
  refuses);
* :func:`spatial_chains`: a random URDF chain and its scenario (``chains.spatial_chain``),
  which the loader may refuse: loading it needs the files, so a test loads it with
  :func:`written` and ``assume``\\ s the refusals away.
"""

from __future__ import annotations

import dataclasses
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from hypothesis import strategies as st

from graspcert.campaigns import chains, scenes

T = TypeVar("T")


class Drawn:
    """A :class:`graspcert.campaigns.scenes.Source` over hypothesis's ``draw``: whole
    numbers from ``st.integers``, choices from ``st.sampled_from``, a fair coin from
    ``st.booleans`` (so that a chain drawn before this class existed, under a
    ``derandomize`` setting, is drawn the same), other chances and numbers from
    ``st.floats``."""

    def __init__(self, draw: Any) -> None:
        self._draw = draw

    def integer(self, lo: int, hi: int) -> int:
        out: int = self._draw(st.integers(lo, hi))
        return out

    def unit(self) -> float:
        out: float = self._draw(st.floats(0.0, 1.0, exclude_max=True))
        return out

    def choice(self, seq: Sequence[T]) -> T:
        out: T = self._draw(st.sampled_from(seq))
        return out

    def chance(self, p: float) -> bool:
        if p == 0.5:
            out: bool = self._draw(st.booleans())
            return out
        return self.unit() < p

    def uniform(self, a: float, b: float) -> float:
        out: float = self._draw(st.floats(a, b))
        return out


honest_scenes: st.SearchStrategy[scenes.Spec] = st.integers(0, 2**31).map(scenes.honest_scene)
"""A seed, drawn and shrunk as an integer, mapped to its honest scene."""


@st.composite
def cspace_scenarios(draw: Any, dims: tuple[int, int] = (2, 4)) -> dict[str, Any]:
    """A small configuration space of ``dims`` joints (scenes.SMALL) that loads."""
    src, sizes = Drawn(draw), dataclasses.replace(scenes.SMALL, joints=dims)
    return scenes.first_accepted(lambda: scenes.cspace_scene(src, "random-cspace", sizes))


@st.composite
def arm_scenarios(draw: Any) -> dict[str, Any]:
    """A small planar arm of 2 or 3 links (scenes.SMALL) that loads."""
    src = Drawn(draw)
    return scenes.first_accepted(lambda: scenes.arm_scene(src, "random-arm", scenes.SMALL))


@st.composite
def spatial_chains(draw: Any, joints: tuple[int, int] = (3, 4),
                   meshes: float = 0.0) -> dict[str, Any]:
    """{"urdf": text, "scenario": mapping with robot.urdf = "arm.urdf", "files": mesh
    files} (chains.spatial_chain; ``meshes``: the chance of a mesh element)."""
    return chains.spatial_chain(Drawn(draw), joints, meshes)


@contextmanager
def written(chain: dict[str, Any]) -> Iterator[Path]:
    """The chain's URDF and scenario written to a temporary folder; yields the TOML path."""
    with tempfile.TemporaryDirectory() as d:
        yield chains.write_chain(chain, Path(d))
