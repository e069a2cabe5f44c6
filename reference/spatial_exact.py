"""Exact poses for the rational step of the urdf world (docs/spatial.md, "Deciding
exactly", step 3).

A pose built from the decimals of a URDF and a lattice point involves cosines and
sines of rational angles and the reciprocal square roots of the axes' squared
lengths.  :class:`ExpRoot` holds such a number exactly, as a finite sum

    x = Σ c_{β,M} · e^{iβ} · Π_{m ∈ M} m^(-1/2),

β a rational frequency, M a set of positive rationals that are not squares of
rationals (one symbol per squared axis length, with (m^(-1/2))² = 1/m), c a Gaussian
rational kept as a pair (re, im); no zero coefficient is stored.  cos θ and sin θ are
(e^{iθ} ± e^{-iθ})/2 (divided by i for the sine); products add frequencies.

By the Lindemann–Weierstrass theorem, 1 and the e^{iβ} for distinct non-zero
rationals β are linearly independent over the algebraic numbers, so this form is
unique for the number it stands for, whatever formula built it: a quantity is taken
to be rational (:meth:`ExpRoot.rational`) exactly when its only term is
(β = 0, M = ∅).  The one relation the form does not see is between different roots
(m^(-1/2)·(4m)^(-1/2) = 1/(2m)); such a product counts as irrational, on both sides
of the trace alike (docs/spatial.md).

Only the poses and the cores are built in this type; a test whose cores all come out
rational is then decided in plain Fractions (``reference/spatial_geometry.py``), and
one that does not is undecided.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Union

from graspcert.reference.spatial_geometry import NotRational

MAX_PRODUCTS = 1 << 16  # term products one multiplication may form before giving up

Key = tuple[Fraction, frozenset[Fraction]]
Gauss = tuple[Fraction, Fraction]
Exact = Union[Fraction, "ExpRoot"]
_ZERO = Fraction(0)


def _accumulate(out: dict[Key, Gauss], key: Key, re: Fraction, im: Fraction) -> None:
    """out[key] += re + i·im, dropping a coefficient that becomes zero."""
    a, b = out.get(key, (_ZERO, _ZERO))
    a, b = a + re, b + im
    if a or b:
        out[key] = (a, b)
    else:
        out.pop(key, None)


class ExpRoot:
    """A finite sum of frequencies and reciprocal roots (module docstring)."""

    __slots__ = ("terms",)

    def __init__(self, terms: dict[Key, Gauss]) -> None:
        self.terms = terms

    @staticmethod
    def of(x: ExpRoot | Fraction | int) -> ExpRoot:
        if isinstance(x, ExpRoot):
            return x
        q = Fraction(x)
        return ExpRoot({(_ZERO, frozenset()): (q, _ZERO)} if q else {})

    def __add__(self, other: ExpRoot | Fraction | int) -> ExpRoot:
        out = dict(self.terms)
        for k, (re, im) in ExpRoot.of(other).terms.items():
            _accumulate(out, k, re, im)
        return ExpRoot(out)

    __radd__ = __add__

    def __neg__(self) -> ExpRoot:
        return ExpRoot({k: (-re, -im) for k, (re, im) in self.terms.items()})

    def __sub__(self, other: ExpRoot | Fraction | int) -> ExpRoot:
        return self + (-ExpRoot.of(other))

    def __rsub__(self, other: ExpRoot | Fraction | int) -> ExpRoot:
        return ExpRoot.of(other) + (-self)

    def __mul__(self, other: ExpRoot | Fraction | int) -> ExpRoot:
        if not isinstance(other, ExpRoot):
            q = Fraction(other)
            if not q:
                return ExpRoot({})
            return ExpRoot({k: (re * q, im * q) for k, (re, im) in self.terms.items()})
        if len(self.terms) * len(other.terms) > MAX_PRODUCTS:
            # a chain of many non-zero angles: the expansion grows as 2^angles; past
            # this bound the number is not seen to be rational (the test is undecided)
            raise NotRational("the exact expansion of a pose is too large")
        out: dict[Key, Gauss] = {}
        for (b1, m1), (r1, i1) in self.terms.items():
            for (b2, m2), (r2, i2) in other.terms.items():
                shared = m1 & m2
                k = (b1 + b2, m1 ^ m2)
                re, im = r1 * r2 - i1 * i2, r1 * i2 + i1 * r2
                for m in shared:  # (m^(-1/2))² = 1/m
                    re, im = re / m, im / m
                _accumulate(out, k, re, im)
        return ExpRoot(out)

    __rmul__ = __mul__

    def rational(self) -> Fraction:
        """The number as a Fraction; :class:`NotRational` unless it is one."""
        if not self.terms:
            return _ZERO
        if len(self.terms) == 1:
            (beta, roots), (re, im) = next(iter(self.terms.items()))
            if not beta and not roots and not im:
                return re
        raise NotRational("a core coordinate is not rational")


def rational(x: Exact) -> Fraction:
    """A Fraction, or an :class:`ExpRoot` that must stand for one."""
    return x if isinstance(x, Fraction) else x.rational()


class ExactField:
    """What ``reference.spatial_poses.Poses`` needs to build poses in :class:`ExpRoot`:
    rationals stay Fractions, ``cos_sin`` of a non-zero angle and ``inv_sqrt`` of a
    squared length that is not a rational square are symbolic."""

    rational = True
    zero = Fraction(0)
    one = Fraction(1)

    def num(self, q: Fraction) -> Fraction:
        return q

    def cos_sin(self, q: Fraction) -> tuple[Exact, Exact]:
        if q == 0:
            return self.one, self.zero
        half = Fraction(1, 2)
        cos = ExpRoot({(q, frozenset()): (half, _ZERO), (-q, frozenset()): (half, _ZERO)})
        sin = ExpRoot({(q, frozenset()): (_ZERO, -half), (-q, frozenset()): (_ZERO, half)})
        return cos, sin

    def inv_sqrt(self, x: Exact) -> Exact:
        q = rational(x)
        if q <= 0:
            raise NotRational("the root of a non-positive length")
        num, den = math.isqrt(q.numerator), math.isqrt(q.denominator)
        if num * num == q.numerator and den * den == q.denominator:
            return Fraction(den, num)
        return ExpRoot({(_ZERO, frozenset((q,))): (Fraction(1), _ZERO)})
