"""Breadth-first distances on a small lattice, a whole layer at a time (docs/model.md "PI").

``adaptive``'s plans on lattices of at most :data:`BITS_LIMIT` points
(``reference/planner_adaptive.py``): a set of lattice points is one Python integer,
bit ``n`` for the flat index ``n`` (``Lattice.strides``, row-major), so one
breadth-first layer is a few shifts and masks of a single integer, in C, whatever
the number of points in it.  A move of +1 along joint j is a shift by the joint's
stride, after masking out the points where joint j is at its last value (so nothing
wraps into the next row); -1 likewise.  The full moves ``{-1, 0, 1}^n \\ {0}``
(L-infinity) are the axis ones composed: the neighbourhood of a set is dilated
joint by joint, 2n shifts instead of 3^n - 1.

:class:`BitLattice` answers PI's questions exactly (no heuristic): the layers of
points within b moves of q^T avoiding the known forbidden points, d(q^n, q^T), and
the component of a point (the closed sets of a certificate).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from graspcert.reference.lattice import IntArray, Lattice

BITS_LIMIT = 1 << 16  # lattices with at most this many points are searched by layers
LAYER_BITS = 1 << 28  # at most this many bits of layers (32 MB) per search, else None


def bits_of(flat: Iterable[int] | IntArray, size: int) -> int:
    """The set of flat indices ``flat`` (each in [0, size)) as an integer."""
    arr = np.fromiter(flat, np.int64) if not isinstance(flat, np.ndarray) else flat
    on = np.zeros(size, dtype=bool)
    on[arr] = True
    return int.from_bytes(np.packbits(on, bitorder="little").tobytes(), "little")


def members(bits: int, size: int) -> IntArray:
    """The flat indices of the set ``bits``, ascending."""
    raw = np.frombuffer(bits.to_bytes((size + 7) // 8, "little"), dtype=np.uint8)
    out: IntArray = np.flatnonzero(np.unpackbits(raw, bitorder="little")[:size])
    return out.astype(np.int64)


class BitLattice:
    """A lattice's points as bits, with the masks of its moves.

    ``up[j]`` (``down[j]``) is the set of points whose joint j can step +1 (-1)
    and stay in X; ``strides[j]`` is the flat delta of that step.
    """

    def __init__(self, lattice: Lattice) -> None:
        self.size = n = lattice.size
        self.full = lattice.adjacency != "axis"
        self.strides = lattice.strides.tolist()
        self.up, self.down = [], []
        for s, p in zip(self.strides, lattice.points, strict=True):
            # row-major: joint j's value is (flat // s) % p, so the points form blocks
            # of s * p bits, repeated n // (s * p) times: in each, value v is bits
            # [v s, (v + 1) s)
            block = s * p
            every = ((1 << n) - 1) // ((1 << block) - 1)  # bit 0 of every block
            self.up.append(every * ((1 << (block - s)) - 1))  # values 0 .. p - 2
            self.down.append(every * (((1 << block) - 1) ^ ((1 << s) - 1)))  # 1 .. p - 1
        self.all = (1 << n) - 1

    def spread(self, front: int) -> int:
        """Every point one move from ``front`` (and, for full moves, ``front`` itself)."""
        parts = zip(self.strides, self.up, self.down, strict=True)
        if self.full:  # {-1, 0, 1}^n: the axis steps composed, joint by joint
            x = front
            for s, up, down in parts:
                x |= ((x & up) << s) | ((x & down) >> s)
            return x
        out = 0
        for s, up, down in parts:
            out |= ((front & up) << s) | ((front & down) >> s)
        return out

    def layers(self, root: int, free: int, stop: int = -1) -> list[int] | None:
        """Breadth-first from ``root`` over the points of ``free``: element b is the set
        of points within b moves of ``root``.  Stops at the first layer holding
        ``stop``; otherwise when a layer adds nothing (the last element is then the
        component of ``root``).  None after ``LAYER_BITS / size`` layers (a long
        maze: the layers' memory grows with the lattice times the path)."""
        seen = front = 1 << root
        out = [seen]
        most = max(2, LAYER_BITS // self.size)
        while not (stop >= 0 and seen >> stop & 1):
            front = self.spread(front) & free & ~seen
            if not front:
                break
            if len(out) >= most:
                return None
            seen |= front
            out.append(seen)
        return out
