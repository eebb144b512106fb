"""Rigorous evaluation of a system's sympy expressions: float64 intervals and Arb balls.

A system from equations (:class:`zubov_exp.systems.ExpressionSystem`) carries its exact
expressions (:attr:`~zubov_exp.systems.expression.ExpressionSystem.symbolic`). Here they become

- :func:`interval_function`: ``F(X) -> (lo, hi)``, the natural interval extension over many
  boxes at once, in the outward-rounded float64 arithmetic of :mod:`.interval` (the branch and
  bound's enclosure of ``f``);
- :func:`arb_function`: the same expression on python-flint ``arb`` balls (rigorous; the Arb
  re-check and the quadratic region's algebra).

Numbers are exact in sympy (the user's decimals as rationals, ``pi``, ``sqrt(3)/2``): a rational
that is not a float64 becomes a two-ulp interval around its nearest float, ``pi`` an interval
around ``float(pi)``, in Arb a ball. Nodes that have no enclosure here (``DiracDelta`` from
differentiating ``abs`` twice, say) raise ``ValueError`` naming them.
"""

from __future__ import annotations

from typing import Callable, Mapping, Sequence

import numpy as np

from zubov_exp.certify import interval as ia

_IA_FUNCS = {"sin": ia.sin, "cos": ia.cos, "tan": ia.tan, "exp": ia.exp, "log": ia.log,
             "tanh": ia.tanh, "sinh": ia.sinh, "cosh": ia.cosh, "Abs": ia.absolute,
             "atan": ia.atan, "asin": ia.asin, "acos": ia.acos, "sign": ia.sign}


def _number_interval(e) -> ia.Interval:
    """An outward enclosure of the exact real number ``e`` (sympy, no free symbols)."""
    import sympy as sp

    if e.is_Integer and abs(int(e)) <= 2 ** 53:
        return ia.point(float(int(e)))
    if e.is_Rational:
        p, q = int(e.p), int(e.q)
        v = p / q  # correctly rounded
        if q & (q - 1) == 0 and abs(p) <= 2 ** 53:  # a dyadic fraction: exact
            return ia.point(v)
        return ia.down(np.array(v)), ia.up(np.array(v))
    if isinstance(e, (sp.Float,)):
        v = float(e)
        return ia.down(np.array(v)), ia.up(np.array(v))
    if isinstance(e, sp.NumberSymbol):  # pi, E: float(pi) is within half an ulp of pi
        v = float(e)
        return ia.down(np.array(v)), ia.up(np.array(v))
    raise ValueError(f"no interval enclosure for the number {e}")


def _walk(expr, states: Sequence, params: Mapping, ops) -> Callable:
    """The one tree walker: ``expr`` (sympy) to ``F(X)`` in the arithmetic of ``ops``
    (:class:`_IntervalOps` or :class:`_ArbOps`), ``X`` one value per state, ``params``
    Symbol -> exact number; a node ``ops`` has no rule for raises ``ValueError`` naming it."""
    import sympy as sp

    index = {s: i for i, s in enumerate(states)}
    consts = {s: ops.const(sp.Rational(v)) for s, v in params.items()}

    def build(e):
        if e.is_Symbol:
            if e in index:
                i = index[e]
                return lambda X: X[i]
            if e in consts:
                c = consts[e]
                return lambda X: c
            raise ValueError(f"symbol {e} has no value")
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            c = ops.const(e)
            return lambda X: c
        if e.is_Add or e.is_Mul:
            op = ops.add if e.is_Add else ops.mul
            negate = ops.neg is not None and e.is_Mul and e.args[0] == -1  # a sign: exact
            kids = [build(k) for k in (e.args[1:] if negate else e.args)]

            def fold(X):
                acc = kids[0](X)
                for g in kids[1:]:
                    acc = op(acc, g(X))
                return ops.neg(acc) if negate else acc
            return fold
        if e.is_Pow:
            base, ex = e.args
            return ops.power(build(base), ex, build)
        name = type(e).__name__
        fn = ops.funcs.get(name) if len(e.args) == 1 else None
        if fn is None:
            raise ValueError(f"no {ops.what} for {name} (in {e})")
        a = build(e.args[0])
        return lambda X: fn(a(X))

    return build(sp.sympify(expr))


class _IntervalOps:
    """Outward-rounded float64 intervals of arrays (:mod:`.interval`)."""

    what = "interval enclosure"
    const = staticmethod(_number_interval)
    add, mul, neg = staticmethod(ia.add), staticmethod(ia.mul), staticmethod(ia.neg)
    funcs = _IA_FUNCS

    @staticmethod
    def power(b, ex, build):
        import sympy as sp

        if ex.is_Integer:
            n = int(ex)
            return lambda X: ia.power_int(b(X), n)
        if ex == sp.Rational(1, 2):
            return lambda X: ia.sqrt(b(X))
        if ex == sp.Rational(-1, 2):
            return lambda X: ia.reciprocal(ia.sqrt(b(X)))
        if ex.is_Rational and not ex.free_symbols:
            # x ** (p/q) = exp((p/q) log x): monotone on x > 0; the rational exponent's
            # rounding is covered by evaluating at both of its enclosure's ends
            elo, ehi = _number_interval(ex)

            def rpow(X):
                a = b(X)
                u, v = ia.power(a, float(elo)), ia.power(a, float(ehi))
                return np.minimum(u[0], v[0]), np.maximum(u[1], v[1])
            return rpow
        x = build(ex)
        return lambda X: ia.exp(ia.mul(x(X), ia.log(b(X))))  # a ** x = exp(x log a), a > 0


def interval_function(expr, states: Sequence, params: Mapping) -> Callable:
    """``F(X)``: enclosure of ``expr`` on the boxes ``X = [(lo_i, hi_i) per state]``.

    ``params``: Symbol -> exact sympy number (substituted as enclosures). Returns an interval
    of arrays shaped like the states' ends.
    """
    built = _walk(expr, states, params, _IntervalOps)

    def F(X):
        lo, hi = built(X)
        shape = np.shape(X[0][0]) if len(X) else np.shape(lo)
        return np.broadcast_to(lo, shape).copy(), np.broadcast_to(hi, shape).copy()

    return F


def arb_number(e):
    """The exact real number ``e`` (sympy, no free symbols) as an Arb ball."""
    return arb_function(e, [], {})([])


def _arb_atom(e, flint):
    import sympy as sp

    if e.is_Integer:
        return flint.arb(int(e))
    if e.is_Rational:
        return flint.arb(int(e.p)) / int(e.q)
    if isinstance(e, sp.Float):
        v = float(e)
        return flint.arb(v, abs(v) * 2.0 ** -51)
    if e == sp.pi:
        return flint.arb.pi()
    if e == sp.E:
        return flint.arb(1).exp()
    raise ValueError(f"no Arb ball for the number {e}")


def _arb_sign(v):
    import flint

    if v > 0:
        return flint.arb(1)
    if v < 0:
        return flint.arb(-1)
    return flint.arb(0, 1)


def _arb_method(name: str):
    return lambda v: getattr(v, name)()


class _ArbOps:
    """python-flint ``arb`` balls (the Arb re-check and the quadratic region's algebra)."""

    what = "Arb enclosure"
    funcs = {**{n: _arb_method(n) for n in ("sin", "cos", "tan", "exp", "log", "tanh", "sinh",
                                            "cosh", "atan", "asin", "acos")},
             "Abs": abs, "sign": _arb_sign}

    @staticmethod
    def const(e):
        import flint

        return _arb_atom(e, flint)

    add = staticmethod(lambda a, b: a + b)
    mul = staticmethod(lambda a, b: a * b)
    neg = None  # a product's sign stays the factor -1, exact in Arb

    @staticmethod
    def power(b, ex, build):
        import sympy as sp

        if ex.is_Integer:
            n = int(ex)
            return lambda X: b(X) ** n
        if ex == sp.Rational(1, 2):
            return lambda X: b(X).sqrt()
        x = build(ex)
        return lambda X: b(X) ** x(X)


def arb_function(expr, states: Sequence, params: Mapping) -> Callable:
    """``F(X)``: ``expr`` on Arb balls ``X`` (one per state), ``params`` as exact numbers."""
    return _walk(expr, states, params, _ArbOps)
