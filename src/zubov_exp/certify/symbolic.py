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


def interval_function(expr, states: Sequence, params: Mapping) -> Callable:
    """``F(X)``: enclosure of ``expr`` on the boxes ``X = [(lo_i, hi_i) per state]``.

    ``params``: Symbol -> exact sympy number (substituted as enclosures). Returns an interval
    of arrays shaped like the states' ends.
    """
    import sympy as sp

    index = {s: i for i, s in enumerate(states)}

    def build(e):
        if e.is_Symbol:
            if e in index:
                i = index[e]
                return lambda X: X[i]
            if e in params:
                c = _number_interval(sp.Rational(params[e]))
                return lambda X: c
            raise ValueError(f"symbol {e} has no value")
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            c = _number_interval(e)
            return lambda X: c
        if e.is_Add or e.is_Mul:
            kids = [build(k) for k in e.args]
            op = ia.add if e.is_Add else ia.mul
            if e.is_Mul and e.args[0] == -1:  # a sign: exact
                rest = kids[1:]

                def neg(X):
                    acc = rest[0](X)
                    for g in rest[1:]:
                        acc = ia.mul(acc, g(X))
                    return ia.neg(acc)
                return neg

            def fold(X):
                acc = kids[0](X)
                for g in kids[1:]:
                    acc = op(acc, g(X))
                return acc
            return fold
        if e.is_Pow:
            base, ex = e.args
            b = build(base)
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

            def gpow(X):  # a ** x = exp(x log a), a > 0
                return ia.exp(ia.mul(x(X), ia.log(b(X))))
            return gpow
        name = type(e).__name__
        if name in _IA_FUNCS and len(e.args) == 1:
            fn, a = _IA_FUNCS[name], build(e.args[0])
            return lambda X: fn(a(X))
        raise ValueError(f"no interval enclosure for {name} (in {e})")

    built = build(sp.sympify(expr))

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


_ARB_FUNCS = {"sin": "sin", "cos": "cos", "tan": "tan", "exp": "exp", "log": "log",
              "tanh": "tanh", "sinh": "sinh", "cosh": "cosh", "atan": "atan", "asin": "asin",
              "acos": "acos"}


def arb_function(expr, states: Sequence, params: Mapping) -> Callable:
    """``F(X)``: ``expr`` on Arb balls ``X`` (one per state), ``params`` as exact numbers."""
    import flint
    import sympy as sp

    index = {s: i for i, s in enumerate(states)}
    pballs = {s: _arb_atom(sp.Rational(v), flint) for s, v in params.items()}

    def build(e):
        if e.is_Symbol:
            if e in index:
                i = index[e]
                return lambda X: X[i]
            if e in pballs:
                c = pballs[e]
                return lambda X: c
            raise ValueError(f"symbol {e} has no value")
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            c = _arb_atom(e, flint)
            return lambda X: c
        if e.is_Add or e.is_Mul:
            kids = [build(k) for k in e.args]
            add = e.is_Add

            def fold(X):
                acc = kids[0](X)
                for g in kids[1:]:
                    acc = acc + g(X) if add else acc * g(X)
                return acc
            return fold
        if e.is_Pow:
            base, ex = e.args
            b = build(base)
            if ex.is_Integer:
                n = int(ex)
                return lambda X: b(X) ** n
            if ex == sp.Rational(1, 2):
                return lambda X: b(X).sqrt()
            x = build(ex)
            return lambda X: b(X) ** x(X)
        name = type(e).__name__
        if name == "Abs" and len(e.args) == 1:
            a = build(e.args[0])
            return lambda X: abs(a(X))
        if name == "sign" and len(e.args) == 1:
            a = build(e.args[0])

            def sgn(X):
                v = a(X)
                if v > 0:
                    return flint.arb(1)
                if v < 0:
                    return flint.arb(-1)
                return flint.arb(0, 1)
            return sgn
        if name in _ARB_FUNCS and len(e.args) == 1:
            meth, a = _ARB_FUNCS[name], build(e.args[0])
            return lambda X: getattr(a(X), meth)()
        raise ValueError(f"no Arb enclosure for {name} (in {e})")

    return build(sp.sympify(expr))
