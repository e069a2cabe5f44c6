"""Exact trigonometric sums with reciprocal roots: the verifier's numbers for the
rational step of the urdf world (docs/spatial.md, "Deciding exactly", step 3).

A pose built from exact decimals has entries in the real span of

    cos β · ρ_M   and   sin β · ρ_M      (β > 0 rational; cos 0 = 1 included),

where ρ_M is the product of m^(-1/2) over a finite set M of squared axis lengths
that are not squares of rationals.  :class:`TrigSum` stores the coefficients (real
Fractions) of that span: ``{("c" | "s", β, M): coefficient}``, no zeros stored.
Products follow the product-to-sum formulas and ρ_m · ρ_m = 1/m.

Why "constant" means "rational": 1, cos β and sin β for distinct positive rationals
β are linearly independent over the algebraic numbers (the Lindemann–Weierstrass
theorem, real form), so a number has one expansion in this basis whatever
expression built it, and it is rational iff that expansion is a single rational
constant.  Products of different roots (m and 4m, say) are not recognised as
rational: such a number counts as not rational (docs/spatial.md says so for both
sides), and neither is a number whose expansion would need more than MAX_PRODUCTS
term products in one multiplication (a pose of many non-zero angles).  Nothing is
approximated; :meth:`TrigSum.value` answers or raises
:class:`NotRational`.
"""

from __future__ import annotations

import math
from fractions import Fraction

Base = tuple[str, Fraction, frozenset[Fraction]]
Scalar = Fraction | int

ONE_KEY: Base = ("c", Fraction(0), frozenset())
MAX_PRODUCTS = 1 << 16  # term products one multiplication may form before giving up


class NotRational(Exception):
    """A number of the exact step is not (seen to be) rational."""


def _put(out: dict[Base, Fraction], key: Base, coef: Fraction) -> None:
    """Add ``coef`` times a basis element, normalising the angle's sign (cos is even,
    sin odd, sin 0 = 0)."""
    kind, beta, roots = key
    if beta < 0:
        beta = -beta
        if kind == "s":
            coef = -coef
    if kind == "s" and beta == 0:
        return
    key = (kind, beta, roots)
    total = out.get(key, Fraction(0)) + coef
    if total:
        out[key] = total
    else:
        out.pop(key, None)


class TrigSum:
    """A real number in the span of the module docstring."""

    __slots__ = ("parts",)

    def __init__(self, parts: dict[Base, Fraction]) -> None:
        self.parts = parts

    @classmethod
    def const(cls, q: Scalar) -> TrigSum:
        return cls({ONE_KEY: Fraction(q)} if q else {})

    @classmethod
    def cos_sin(cls, theta: Fraction) -> tuple[TrigSum, TrigSum]:
        cos: dict[Base, Fraction] = {}
        sin: dict[Base, Fraction] = {}
        _put(cos, ("c", theta, frozenset()), Fraction(1))
        _put(sin, ("s", theta, frozenset()), Fraction(1))
        return cls(cos), cls(sin)

    @classmethod
    def inv_root(cls, m: Fraction) -> Fraction | TrigSum:
        """m^(-1/2) for m > 0: a Fraction when m is a rational square."""
        a, b = math.isqrt(m.numerator), math.isqrt(m.denominator)
        if a * a == m.numerator and b * b == m.denominator:
            return Fraction(b, a)
        return cls({("c", Fraction(0), frozenset((m,))): Fraction(1)})

    def _other(self, x: TrigSum | Scalar) -> TrigSum:
        return x if isinstance(x, TrigSum) else TrigSum.const(x)

    def __add__(self, x: TrigSum | Scalar) -> TrigSum:
        out = dict(self.parts)
        for key, coef in self._other(x).parts.items():
            _put(out, key, coef)
        return TrigSum(out)

    __radd__ = __add__

    def __neg__(self) -> TrigSum:
        return TrigSum({k: -c for k, c in self.parts.items()})

    def __sub__(self, x: TrigSum | Scalar) -> TrigSum:
        return self + -self._other(x)

    def __rsub__(self, x: TrigSum | Scalar) -> TrigSum:
        return self._other(x) + -self

    def __mul__(self, x: TrigSum | Scalar) -> TrigSum:
        if not isinstance(x, TrigSum):
            return TrigSum({k: c * x for k, c in self.parts.items()} if x else {})
        if len(self.parts) * len(x.parts) > MAX_PRODUCTS:
            # many non-zero angles: the expansion grows as 2^angles; past this bound
            # the number is not seen to be rational (the test stays undecided)
            raise NotRational
        out: dict[Base, Fraction] = {}
        for (k1, a, r1), c1 in self.parts.items():
            for (k2, b, r2), c2 in x.parts.items():
                coef = c1 * c2 / 2
                for m in r1 & r2:
                    coef /= m
                roots = r1 ^ r2
                if k1 == k2:  # cc: ½[c(a−b) + c(a+b)]; ss: ½[c(a−b) − c(a+b)]
                    _put(out, ("c", a - b, roots), coef)
                    _put(out, ("c", a + b, roots), coef if k1 == "c" else -coef)
                elif k1 == "s":  # sc: ½[s(a+b) + s(a−b)]
                    _put(out, ("s", a + b, roots), coef)
                    _put(out, ("s", a - b, roots), coef)
                else:  # cs: ½[s(a+b) − s(a−b)]
                    _put(out, ("s", a + b, roots), coef)
                    _put(out, ("s", a - b, roots), -coef)
        return TrigSum(out)

    __rmul__ = __mul__

    def value(self) -> Fraction:
        """The rational this stands for, or :class:`NotRational`."""
        if not self.parts:
            return Fraction(0)
        if len(self.parts) == 1 and ONE_KEY in self.parts:
            return self.parts[ONE_KEY]
        raise NotRational
