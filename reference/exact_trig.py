"""Exact trigonometric sums and their signs: the planar arm decided exactly.

A planar-arm configuration has rational joint values (the scenario's decimals and the
exact lattice steps), so its absolute link angles θ_i are rational and every joint
position is a finite sum ``base + Σ l_j e^{iθ_j}`` with rational coefficients.  Every
quantity the arm's geometry compares with a threshold (orientations, dot products,
coordinate differences, squared distances) is a polynomial in such positions, hence a
finite exponential sum

    q = Σ_β c_β e^{iβ},   β rational, c_β a Gaussian rational (a + b i).

:class:`ExpSum` keeps such a sum exactly: a mapping from frequency β to c_β, with no
zero coefficients stored.  Products use e^{iα}·e^{iβ} = e^{i(α+β)} (the complex form of
the product-to-sum formulas); real parts and imaginary parts use the conjugate, whose
frequencies are negated.  A real quantity has c_{−β} = conj(c_β), so its value is
Σ_β (Re c_β cos β − Im c_β sin β).

**Zero is decided symbolically.**  By the Lindemann–Weierstrass theorem, e^{α_1}, …,
e^{α_k} are linearly independent over the algebraic numbers for distinct algebraic
α_j; with α_j = iβ_j for distinct rationals β_j, this says 1 and the e^{iβ}, β ≠ 0, are
independent over the Gaussian rationals.  So q = 0 exactly iff every coefficient c_β
is 0, i.e. iff the (normalised) mapping is empty.  Equivalently, in real form: 1 and
cos β, sin β for distinct positive rationals β are linearly independent over the
algebraic numbers.

**A non-zero sign is found by ball arithmetic** (python-flint's ``arb``): the value is
enclosed in a ball at 128 bits, and the precision is doubled until the ball excludes
0.  This terminates for a non-zero real; a cap (16384 bits) guards against a value so
tiny that the run could not afford it, and reaching it raises :class:`UndecidedSign`.
Balls are built from exact rationals (``arb(p) / arb(q)``), never from floats.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from fractions import Fraction

from flint import arb, ctx

START_PRECISION = 128  # bits
MAX_PRECISION = 16384  # bits; beyond this a sign is reported undecided

Gauss = tuple[Fraction, Fraction]  # a + b i with rational a, b
_ZERO = Fraction(0)


class UndecidedSign(ArithmeticError):
    """A non-zero quantity whose sign MAX_PRECISION bits could not settle."""


def _gmul(a: Gauss, b: Gauss) -> Gauss:
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


class ExpSum:
    """An exact finite sum Σ c_β e^{iβ} (frequency β -> Gaussian rational c_β)."""

    __slots__ = ("sign_cache", "terms")

    def __init__(self, terms: Mapping[Fraction, Gauss] | None = None) -> None:
        self.terms: dict[Fraction, Gauss] = {
            b: c for b, c in (terms or {}).items() if c[0] or c[1]
        }
        self.sign_cache: int | None = None  # filled in by whoever decides the sign

    @staticmethod
    def const(re: Fraction, im: Fraction = _ZERO) -> ExpSum:
        return ExpSum({_ZERO: (re, im)})

    @staticmethod
    def polar(radius: Fraction, angle: Fraction) -> ExpSum:
        """radius · e^{i·angle}: a link of length ``radius`` at absolute ``angle``."""
        return ExpSum({angle: (radius, _ZERO)})

    @staticmethod
    def _collect(pairs: Iterable[tuple[Fraction, Gauss]]) -> ExpSum:
        out: dict[Fraction, Gauss] = {}
        for b, c in pairs:
            old = out.get(b)
            out[b] = c if old is None else (old[0] + c[0], old[1] + c[1])
        return ExpSum(out)

    def __bool__(self) -> bool:
        """False exactly when the sum is 0 (Lindemann–Weierstrass, module docstring)."""
        return bool(self.terms)

    def __add__(self, other: ExpSum) -> ExpSum:
        return ExpSum._collect([*self.terms.items(), *other.terms.items()])

    def __neg__(self) -> ExpSum:
        return ExpSum({b: (-c[0], -c[1]) for b, c in self.terms.items()})

    def __sub__(self, other: ExpSum) -> ExpSum:
        return self + (-other)

    def __mul__(self, other: ExpSum) -> ExpSum:
        return ExpSum._collect(
            (a + b, _gmul(ca, cb))
            for a, ca in self.terms.items()
            for b, cb in other.terms.items()
        )

    def conj(self) -> ExpSum:
        return ExpSum({-b: (c[0], -c[1]) for b, c in self.terms.items()})

    def re(self) -> ExpSum:
        """(z + conj z) / 2."""
        half = Fraction(1, 2)
        s = self + self.conj()
        return ExpSum({b: (c[0] * half, c[1] * half) for b, c in s.terms.items()})

    def im(self) -> ExpSum:
        """(z − conj z) / 2i."""
        d = self - self.conj()
        # w / (2i) = (a + b i)(−i/2) = b/2 − (a/2) i
        return ExpSum({b: (c[1] / 2, -c[0] / 2) for b, c in d.terms.items()})

    def ball(self, prec: int) -> arb:
        """A ball holding the real part of the sum, at ``prec`` bits."""
        with ctx.workprec(prec):
            total = arb(0)
            for b, (cr, ci) in self.terms.items():
                if b == 0:
                    total += _arb(cr)
                    continue
                s, c = _arb(b).sin_cos()
                if cr:
                    total += _arb(cr) * c
                if ci:
                    total -= _arb(ci) * s
            return total


def _arb(x: Fraction) -> arb:
    return arb(x.numerator) / arb(x.denominator)


def sign(q: ExpSum) -> int:
    """The exact sign of a real exponential sum: −1, 0 or 1.

    0 iff no coefficient is left (exact, by Lindemann–Weierstrass); otherwise the ball
    is refined from START_PRECISION bits, doubling, until it excludes 0.
    """
    if not q:
        return 0
    prec = START_PRECISION
    while prec <= MAX_PRECISION:
        v = q.ball(prec)
        if v > 0:
            return 1
        if v < 0:
            return -1
        prec *= 2
    raise UndecidedSign(
        f"a non-zero quantity with {len(q.terms)} terms kept its sign hidden at "
        f"{MAX_PRECISION} bits"
    )
