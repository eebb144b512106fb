"""A system from its equations: ``f``, ``W`` and the equilibrium written as expressions.

A YAML file like this (``conf/system/<name>.yaml``, or any path given to ``load_system``)::

    _target_: zubov_exp.systems.ExpressionSystem
    states: [x1, x2]
    params: {mu: 3.0}
    f: ["-x2", "x1 - mu*(1 - x1**2)*x2"]
    equilibrium: [0.0, 0.0]
    region: {low: [-3.0, -6.0], high: [3.0, 6.0]}
    W: quadratic        # |x - x_e|^2; or an expression in the states

builds an :class:`ExpressionSystem`. Optional keys: ``name`` (default: the file's stem, or the
Hydra choice of ``system``), ``source`` (where the equations come from).

Expressions are never ``eval``'d. Each string is parsed by Python's :mod:`ast` (parsing
builds a tree, it runs nothing), and the tree is accepted only if every node is a number, a
declared state or parameter, the constants ``pi`` and ``E``, ``+ - * / **`` (unary minus
included) or a call of a whitelisted function (:data:`FUNCTIONS`) with positional
arguments. Anything else (attribute access, subscripts, strings, lambdas, comprehensions,
keywords, ``__import__``) is refused with a ``ValueError`` naming it. The accepted tree is
translated node by node into sympy; decimal literals become exact rationals (``0.1`` is
``1/10``), so the exact sympy form is what the user wrote.

From the sympy expressions the system compiles, once: the batched ``f`` and ``W`` for numpy
arrays and torch tensors (a closure per node over the operations both have, subtrees without
states folded to one float), the Jacobian (sympy) and :attr:`ExpressionSystem.symbolic`, the
exact data from which :mod:`zubov_exp.certify` builds the interval extension and the
quadratic Lyapunov region of the formal certificate (2-D). On first use by the compiled
Algorithm 1 kernel (:mod:`zubov_exp.solvers.kernel`, the default path on the CPU) it also
emits ``f`` and ``W`` of one state as numba source (:meth:`ExpressionSystem.numba_rhs`).
"""

from __future__ import annotations

import ast
import keyword
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from zubov_exp.systems.base import Box, NumbaRhs, System, xp_of

#: largest accepted magnitude of a numeric exponent (``x**2000`` is refused: no such model
#: needs it, and ``9**9**9`` must not make sympy build a huge integer)
MAX_EXPONENT = 1000
#: longest accepted expression string
MAX_LENGTH = 10_000
#: |f(x_e)| above this: not an equilibrium
EQUILIBRIUM_TOL = 1e-8


def _sympy_functions() -> dict:
    import sympy as sp

    return {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "log": sp.log,
            "sqrt": sp.sqrt, "tanh": sp.tanh, "sinh": sp.sinh, "cosh": sp.cosh, "abs": sp.Abs,
            "atan": sp.atan, "asin": sp.asin, "acos": sp.acos}


#: the function names an expression may call (one argument each)
FUNCTIONS = ("sin", "cos", "tan", "exp", "log", "sqrt", "tanh", "sinh", "cosh", "abs", "atan",
             "asin", "acos")
#: named constants an expression may use
CONSTANTS = ("pi", "E")

_OPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_REFUSED_OPS = {ast.BitXor: "'^' (use ** for powers)", ast.FloorDiv: "'//'", ast.Mod: "'%'",
                ast.MatMult: "'@'", ast.BitAnd: "'&'", ast.BitOr: "'|'", ast.LShift: "'<<'",
                ast.RShift: "'>>'"}
_NODE_WORDS = {ast.Attribute: "attribute access", ast.Subscript: "a subscript",
               ast.Lambda: "a lambda", ast.ListComp: "a comprehension",
               ast.SetComp: "a comprehension", ast.DictComp: "a comprehension",
               ast.GeneratorExp: "a comprehension", ast.Compare: "a comparison",
               ast.BoolOp: "'and'/'or'", ast.IfExp: "'if ... else'", ast.List: "a list",
               ast.Tuple: "a tuple", ast.Dict: "a dict", ast.Set: "a set",
               ast.Starred: "'*' unpacking", ast.NamedExpr: "':='", ast.JoinedStr: "a string",
               ast.Await: "'await'", ast.Yield: "'yield'", ast.Slice: "a slice"}


def _describe_node(node: ast.AST) -> str:
    if isinstance(node, ast.Constant):
        return f"the constant {node.value!r} ({type(node.value).__name__}; only numbers are allowed)"
    if isinstance(node, ast.Attribute):
        return f"attribute access '.{node.attr}'"
    if isinstance(node, ast.UnaryOp):
        return {ast.Not: "'not'", ast.Invert: "'~'"}.get(type(node.op), type(node.op).__name__)
    return _NODE_WORDS.get(type(node), type(node).__name__)


def _allowed_words(symbols: Mapping[str, Any]) -> str:
    names = ", ".join(symbols) or "none"
    return (f"numbers, the names [{names}], the constants [{', '.join(CONSTANTS)}], "
            f"+ - * / ** and the functions [{', '.join(FUNCTIONS)}]")


def parse_expression(text: Any, symbols: Mapping[str, Any], what: str,
                     hint: Mapping[str, str] | None = None):
    """The sympy expression of ``text`` over ``symbols`` (name -> sympy Symbol); never evaluated.

    ``what`` names the expression in errors (``"f[1]"``); ``hint`` maps a kind of name to
    the names of that kind (``{"state": "[x1, x2]", "parameter": "[mu]"}``) for the message
    about an unknown name. Raises ``ValueError`` (one line) for anything that is not an
    expression of the accepted form.
    """
    import sympy as sp

    text = _expression_text(text, what)
    src = text.strip()
    try:
        tree = ast.parse(src, mode="eval")
    except SyntaxError as err:
        col = f" at column {err.offset}" if err.offset else ""
        raise ValueError(f"{what} = {text!r} does not parse: {err.msg}{col}") from None
    except (ValueError, RecursionError, MemoryError) as err:  # null bytes, deep nesting
        raise ValueError(f"{what} = {text!r} does not parse: {err}") from None
    try:
        expr = sp.sympify(_ToSympy(text, src, what, symbols, hint).conv(tree))
    except RecursionError:
        raise ValueError(f"{what} = {text!r} is nested too deeply") from None
    if expr.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        raise ValueError(f"{what} = {text!r} is infinite or undefined somewhere by its form "
                         f"(sympy: {expr}); e.g. a division by zero")
    if expr.has(sp.I):
        raise ValueError(f"{what} = {text!r} is complex-valued (sympy: {expr}); expected a real "
                         "expression")
    return expr


def _expression_text(text: Any, what: str) -> str:
    """``text`` as the string to parse: a string of at most ``MAX_LENGTH`` characters, not
    blank, or a finite number (as its repr); a one-line ``ValueError`` otherwise."""
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        kind = type(text).__name__
        raise ValueError(f"{what} must be an expression (a string), got a {kind}: {text!r}")
    if not isinstance(text, str):
        if not math.isfinite(float(text)):
            raise ValueError(f"{what} must be a finite number or an expression, got {text!r}")
        text = repr(text)
    if len(text) > MAX_LENGTH:
        raise ValueError(f"{what} is {len(text)} characters long; at most {MAX_LENGTH} are accepted")
    if not text.strip():
        raise ValueError(f"{what} is empty; expected an expression")
    return text


class _ToSympy:
    """The walk from a parsed expression (``ast``) to sympy: the accepted nodes are built,
    any other one is refused with a one-line ``ValueError`` that names it."""

    def __init__(self, text: str, src: str, what: str, symbols: Mapping[str, Any],
                 hint: Mapping[str, str] | None):
        import sympy as sp

        self.text, self.src, self.what = text, src, what
        self.symbols, self.hint = symbols, hint
        self.functions = _sympy_functions()
        self.constants = {"pi": sp.pi, "E": sp.E}

    def refuse(self, node, why: str | None = None):
        raise ValueError(f"{self.what} = {self.text!r}: {why or _describe_node(node)} is not "
                         f"allowed; an expression may use only {_allowed_words(self.symbols)}")

    def conv(self, node):
        if isinstance(node, ast.Expression):
            return self.conv(node.body)
        if isinstance(node, ast.Constant):
            return self.number(node)
        if isinstance(node, ast.Name):
            return self.name(node)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                return -self.conv(node.operand)
            if isinstance(node.op, ast.UAdd):
                return self.conv(node.operand)
            self.refuse(node)
        if isinstance(node, ast.BinOp):
            return self.binop(node)
        if isinstance(node, ast.Call):
            return self.call(node)
        self.refuse(node)

    def number(self, node: ast.Constant):
        import sympy as sp

        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.refuse(node)
        if isinstance(v, int):
            return sp.Integer(v)
        if not math.isfinite(v):
            self.refuse(node, f"the number {v!r}")
        seg = ast.get_source_segment(self.src, node) or repr(v)
        try:  # the decimal as written, exactly: 0.1 is 1/10
            return sp.Rational(Fraction(seg.replace("_", "")))
        except (ValueError, ZeroDivisionError):
            return sp.Rational(Fraction(v))

    def name(self, node: ast.Name):
        if node.id in self.symbols:
            return self.symbols[node.id]
        if node.id in self.constants:
            return self.constants[node.id]
        if node.id in self.functions:
            self.refuse(node, f"the function {node.id!r} without a call")
        kinds = "; ".join(f"{k}s {v}" for k, v in (self.hint or {}).items())
        raise ValueError(f"{self.what} = {self.text!r}: unknown symbol {node.id!r}; expected one "
                         f"of {kinds + '; ' if kinds else ''}constants [{', '.join(CONSTANTS)}]"
                         f" (a parameter must be given a value under params)")

    def binop(self, node: ast.BinOp):
        if type(node.op) in _REFUSED_OPS:
            self.refuse(node, _REFUSED_OPS[type(node.op)])
        if type(node.op) not in _OPS:
            self.refuse(node, type(node.op).__name__)
        a, b = self.conv(node.left), self.conv(node.right)
        if isinstance(node.op, ast.Add):
            return a + b
        if isinstance(node.op, ast.Sub):
            return a - b
        if isinstance(node.op, ast.Mult):
            return a * b
        if isinstance(node.op, ast.Div):
            return a / b
        if b.is_Number and abs(b) > MAX_EXPONENT:
            self.refuse(node, f"the exponent {b} (|exponent| > {MAX_EXPONENT})")
        if a.is_Number and b.is_Number and abs(b) * max(1.0, math.log2(abs(float(a)) + 1.0)) > 1e5:
            self.refuse(node, f"the power {a}**{b} (too large)")
        return a ** b

    def call(self, node: ast.Call):
        fn = node.func
        if not isinstance(fn, ast.Name):
            self.refuse(fn)
        if fn.id not in self.functions:
            self.refuse(node, f"the function {fn.id!r}")
        if node.keywords:
            self.refuse(node, f"a keyword argument in {fn.id}()")
        if len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
            self.refuse(node, f"{fn.id}() with {len(node.args)} arguments (it takes one)")
        return self.functions[fn.id](self.conv(node.args[0]))


# ---- numeric evaluation: one closure per node, for numpy and torch alike -----------------

def _fn_tables():
    import torch

    np_fns = {"sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log,
              "tanh": np.tanh, "sinh": np.sinh, "cosh": np.cosh, "Abs": np.abs,
              "atan": np.arctan, "asin": np.arcsin, "acos": np.arccos, "sign": np.sign}
    torch_fns = {"sin": torch.sin, "cos": torch.cos, "tan": torch.tan, "exp": torch.exp,
                 "log": torch.log, "tanh": torch.tanh, "sinh": torch.sinh, "cosh": torch.cosh,
                 "Abs": torch.abs, "atan": torch.atan, "asin": torch.asin, "acos": torch.acos,
                 "sign": torch.sign}
    return np_fns, torch_fns


_TABLES: tuple | None = None


def _tables():
    global _TABLES
    if _TABLES is None:
        _TABLES = _fn_tables()
    return _TABLES


def compile_numeric(expr, states: Sequence, params: Mapping) -> Callable:
    """``fn(cols, xp)``: ``expr`` on the state columns ``cols`` (arrays of one namespace).

    ``states``: the state Symbols in column order; ``params``: Symbol -> float. Subtrees
    without states are evaluated once here (float64) and become a float.
    """
    import sympy as sp

    return _NumericBuilder(states, params).build(sp.sympify(expr))


class _NumericBuilder:
    """Builds the closure of each node of a sympy expression (see :func:`compile_numeric`);
    with ``fold``, a subtree without states becomes the float it evaluates to."""

    def __init__(self, states: Sequence, params: Mapping):
        self.index = {s: i for i, s in enumerate(states)}
        self.state_set = set(states)
        self.params = params

    def const(self, e) -> float:
        v = self.build(e, fold=False)([], np)
        return float(v)

    def build(self, e, fold: bool = True):
        import sympy as sp

        if fold and not (e.free_symbols & self.state_set):
            c = self.const(e)
            return lambda cols, xp: c
        if e.is_Symbol:
            if e in self.index:
                i = self.index[e]
                return lambda cols, xp: cols[i]
            if e in self.params:
                c = float(self.params[e])
                return lambda cols, xp: c
            raise ValueError(f"symbol {e} has no value")
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            c = float(e)
            return lambda cols, xp: c
        if e.is_Add or e.is_Mul:
            return self.sum_or_product(e, fold)
        if e.is_Pow:
            return self.power(e, fold)
        name = type(e).__name__
        np_fns, torch_fns = _tables()
        if name in np_fns and len(e.args) == 1:
            a = self.build(e.args[0], fold)
            npf, tf = np_fns[name], torch_fns[name]
            return lambda cols, xp: (npf if xp is np else tf)(a(cols, xp))
        raise ValueError(f"no numeric form for {name} in {e}")

    def sum_or_product(self, e, fold: bool):
        """An Add or Mul: its terms with states left to right, the constant ones folded into
        one float added (multiplied) last."""
        kids = list(e.args)
        cst = [k for k in kids if not (k.free_symbols & self.state_set)] if fold else []
        var = ([self.build(k, fold) for k in kids if k not in cst] if fold
               else [self.build(k, fold) for k in kids])
        if e.is_Add:
            c = sum((self.const(k) for k in cst), 0.0)

            def add(cols, xp, var=var, c=c):
                acc = var[0](cols, xp)
                for g in var[1:]:
                    acc = acc + g(cols, xp)
                return acc + c if c != 0.0 else acc
            return add
        c = 1.0
        for k in cst:
            c *= self.const(k)

        def mul(cols, xp, var=var, c=c):
            acc = var[0](cols, xp)
            for g in var[1:]:
                acc = acc * g(cols, xp)
            if c == 1.0:
                return acc
            return -acc if c == -1.0 else c * acc
        return mul

    def power(self, e, fold: bool):
        """A Pow: small integer powers as products, square roots as ``xp.sqrt``."""
        import sympy as sp

        base, ex = e.args
        b = self.build(base, fold)
        if ex.is_Integer:
            n = int(ex)
            if n == 2:
                return lambda cols, xp: (lambda v: v * v)(b(cols, xp))
            if n == 3:
                return lambda cols, xp: (lambda v: v * v * v)(b(cols, xp))
            if n == -1:
                return lambda cols, xp: 1.0 / b(cols, xp)
            if n == -2:
                return lambda cols, xp: (lambda v: 1.0 / (v * v))(b(cols, xp))
            return lambda cols, xp: b(cols, xp) ** n
        if ex == sp.Rational(1, 2):
            return lambda cols, xp: xp.sqrt(b(cols, xp))
        if ex == sp.Rational(-1, 2):
            return lambda cols, xp: 1.0 / xp.sqrt(b(cols, xp))
        x = self.build(ex, fold)
        return lambda cols, xp: b(cols, xp) ** x(cols, xp)


def _full(value, like, xp):
    """``value`` as an array shaped like ``like`` (a constant expression's column)."""
    if isinstance(value, (int, float)):
        return xp.full_like(like, float(value))
    return value


@dataclass(frozen=True)
class SymbolicSystem:
    """The exact data of an :class:`ExpressionSystem`, for rigorous (interval, Arb) arithmetic.

    ``f`` keeps the parameters as symbols; ``params`` holds their exact values (the YAML's
    numbers as decimals: ``0.1`` is ``1/10``); ``equilibrium`` is exact (numbers as written,
    or the equilibrium's expressions).
    """

    states: tuple
    params: dict
    f: tuple
    equilibrium: tuple
    jacobian: Any  # sympy Matrix, d f_i / d x_j, parameters as symbols


def _exact(v: float):
    """A YAML number as the decimal it was written as (its shortest repr), exactly."""
    import sympy as sp

    return sp.Rational(Fraction(repr(float(v))))


def _rebuild(spec: dict) -> "ExpressionSystem":
    return ExpressionSystem(**spec)


class ExpressionSystem(System):
    """An ODE ``x' = f(x)`` given by expressions over its states and parameters.

    Parameters
    ----------
    states : list of str
        State names, in column order.
    f : list of str
        One expression per state (``x_i' = f[i]``).
    equilibrium : list of float or str
        The equilibrium ``x_e`` (numbers, or expressions in the constants and parameters such as
        ``"pi/3"``); ``|f(x_e)|`` must be at most 1e-8.
    region : dict with ``low`` and ``high``
        The sampling box, which must contain ``x_e``.
    params : dict, optional
        Parameter name -> number; expressions may use them.
    W : ``"quadratic"`` or str
        Zubov's weight: ``|x - x_e|^2`` or an expression in the states and parameters, with
        ``W(x_e) = 0`` and ``W >= 0``.
    name, source : str, optional
        The system's name (default ``"expression"``) and where its equations come from.
    """

    def __init__(self, states: Sequence[str], f: Sequence[Any], equilibrium: Sequence[Any],
                 region: Any, params: Mapping[str, Any] | None = None, W: Any = "quadratic",
                 name: str | None = None, source: str | None = None):
        import sympy as sp

        self.name = "expression" if name is None else str(name)
        who = f"system {self.name!r}"
        self.source = source or "equations (ExpressionSystem)"
        states = _names(states, "states", who)
        pvals = _parameters(params, states, who)
        if isinstance(f, (str, bytes)) or not isinstance(f, Sequence):
            raise ValueError(f"{who}: f must be a list of {len(states)} expressions (one per state "
                             f"{list(states)}), got {f!r}")
        if len(f) != len(states):
            raise ValueError(f"{who}: f has {len(f)} expression(s) but there are {len(states)} "
                             f"states {list(states)}; give one expression per state")
        self._spec = {"states": list(states), "f": list(f), "equilibrium": list(equilibrium)
                      if isinstance(equilibrium, Sequence) and not isinstance(equilibrium, str)
                      else equilibrium, "region": _plain_region(region), "params": dict(pvals),
                      "W": W, "name": name, "source": source}

        syms = {s: sp.Symbol(s, real=True) for s in states}
        psyms = {k: sp.Symbol(k, real=True) for k in pvals}
        hint = {"state": f"[{', '.join(states)}]", "parameter": f"[{', '.join(pvals)}]"}
        scope = {**syms, **psyms}
        exprs = tuple(parse_expression(t, scope, f"{who}: f[{i}]", hint) for i, t in enumerate(f))
        if isinstance(W, str) and W.strip() == "quadratic":
            w_expr = None
        else:
            w_expr = parse_expression(W, scope, f"{who}: W", hint)
        x_e_exact, x_e = _equilibrium(equilibrium, len(states), psyms, pvals, who)
        box = _region(region, len(states), who)
        super().__init__(states, x_e, box)

        self.params = pvals
        self.expressions = exprs
        self.W_expression = w_expr
        self._compile([syms[s] for s in states], psyms, x_e_exact)
        self._check_equilibrium(who, box)
        if self._w is not None:
            self._check_W(who)

    def _compile(self, sym_list: list, psyms: dict, x_e_exact) -> None:
        """The numeric closures of f, W and the Jacobian, and the exact data
        (:class:`SymbolicSystem`), from the parsed expressions."""
        import sympy as sp

        pvals, exprs = self.params, self.expressions
        pmap = {psyms[k]: v for k, v in pvals.items()}
        self._f = [compile_numeric(e, sym_list, pmap) for e in exprs]
        self._w = (None if self.W_expression is None
                   else compile_numeric(self.W_expression, sym_list, pmap))
        self._numba: NumbaRhs | None = None
        jac = sp.Matrix(exprs).jacobian(sym_list)
        self._jac = [[compile_numeric(jac[i, j], sym_list, pmap) for j in range(self.dim)]
                     for i in range(self.dim)]
        self.symbolic = SymbolicSystem(
            states=tuple(sym_list), params={psyms[k]: _exact(v) for k, v in pvals.items()},
            f=exprs, equilibrium=tuple(x_e_exact), jacobian=jac)

    def _check_equilibrium(self, who: str, box: Box) -> None:
        """``|f(x_e)| <= EQUILIBRIUM_TOL`` and ``x_e`` in the region; a one-line error otherwise."""
        with np.errstate(all="ignore"):
            f0 = np.asarray(self.f(self.equilibrium[None, :]))[0]
        if not np.all(np.isfinite(f0)) or np.abs(f0).max() > EQUILIBRIUM_TOL:
            raise ValueError(
                f"{who}: equilibrium {self.equilibrium.tolist()} is not an equilibrium: "
                f"|f(x_e)| = {np.abs(f0).max():.3g} > {EQUILIBRIUM_TOL:g} (f(x_e) = {f0.tolist()})")
        if not box.contains(self.equilibrium[None, :])[0]:
            i = int(np.nonzero((self.equilibrium < box.low) | (self.equilibrium > box.high))[0][0])
            raise ValueError(
                f"{who}: region low={box.low.tolist()} high={box.high.tolist()} does not contain "
                f"the equilibrium {self.equilibrium.tolist()} (coordinate {i}: "
                f"{self.equilibrium[i]:g} not in [{box.low[i]:g}, {box.high[i]:g}])")

    def _check_W(self, who: str) -> None:
        with np.errstate(all="ignore"):
            w0 = float(np.asarray(self.W(self.equilibrium[None, :]))[0])
            rng = np.random.default_rng(0)
            pts = rng.uniform(self.region.low, self.region.high, size=(1000, self.dim))
            w = np.asarray(self.W(pts))
        if not math.isfinite(w0) or abs(w0) > EQUILIBRIUM_TOL:
            raise ValueError(f"{who}: W = {self._spec['W']!r} must vanish at the equilibrium; "
                             f"W(x_e) = {w0:.3g}")
        bad = np.nonzero(~(w >= 0))[0]
        if bad.size:
            j = int(bad[0])
            raise ValueError(f"{who}: W = {self._spec['W']!r} must be >= 0 on the region; "
                             f"W = {w[j]:.3g} at x = {pts[j].tolist()}")

    # ---- the System contract ---------------------------------------------------------------
    def f(self, x):
        xp = xp_of(x)
        cols = [x[..., i] for i in range(self.dim)]
        out = [_full(g(cols, xp), cols[0], xp) for g in self._f]
        return xp.stack(out, -1)

    def W(self, x):
        if self._w is None:
            return super().W(x)
        xp = xp_of(x)
        cols = [x[..., i] for i in range(self.dim)]
        return _full(self._w(cols, xp), cols[0], xp)

    def jacobian(self, x):
        """``df/dx`` at each row: ``(N, dim) -> (N, dim, dim)`` (numpy or torch, from sympy)."""
        xp = xp_of(x)
        cols = [x[..., i] for i in range(self.dim)]
        rows = [xp.stack([_full(g(cols, xp), cols[0], xp) for g in row], -1) for row in self._jac]
        return xp.stack(rows, -2)

    @property
    def A(self) -> np.ndarray:
        """The Jacobian at the equilibrium, ``(dim, dim)`` float64."""
        return np.asarray(self.jacobian(self.equilibrium[None, :]))[0]

    def numba_rhs(self) -> NumbaRhs:
        """``f`` and ``W`` of one state for the compiled Algorithm 1 kernel, from the equations.

        The sympy expressions are printed (common subexpressions shared) as the source of one
        njit function ``rhs(y, params, out, work)`` over scalars ``y[i]``; the parameters'
        values and the equilibrium are read from ``params`` at run time, so the source, and
        the compiled code, depend only on the form of the equations. The source goes to a file
        named by its hash (:func:`numba_rhs_source`, :func:`_rhs_module`) so that numba can
        cache it and the kernel's fingerprint (its code and file) is stable across processes;
        a second system with the same equations reuses the same function.
        """
        if self._numba is None:
            src, params = numba_rhs_source(self)
            self._numba = NumbaRhs(fn=_rhs_module(src).rhs, params=params)
        return self._numba

    def describe(self) -> dict:
        out = super().describe()
        out.update({"f": [str(e) for e in self.expressions], "params": dict(self.params),
                    "W": "quadratic" if self.W_expression is None else str(self.W_expression)})
        return out

    def __reduce__(self):  # the compiled closures do not pickle; rebuild from the equations
        return (_rebuild, (dict(self._spec),))


# ---- the compiled kernel's right-hand side: generated numba source ------------------------

#: where the generated right-hand sides are written (one file per distinct source);
#: ``ZUBOV_EXP_CACHE`` overrides the folder above ``expression_rhs``
RHS_DIR_ENV = "ZUBOV_EXP_CACHE"


def numba_rhs_source(system: "ExpressionSystem") -> tuple[str, tuple]:
    """``(source, params)`` of the njit right-hand side of ``system`` (see
    :meth:`ExpressionSystem.numba_rhs`).

    States become ``y_i = y[i]``, parameters ``p_k = params[k]`` (in the order of
    ``system.params``) and the equilibrium ``e_i = params[n_params + i]`` (the quadratic
    ``W``); ``sympy.cse`` shares the subexpressions of ``f`` and ``W``, and sympy's Python
    printer writes each with the ``math`` module (``abs`` for ``Abs``). Division by zero gives
    inf/nan as in numpy (``error_model="numpy"``) instead of raising inside the kernel.
    """
    import sympy as sp
    from sympy.printing.pycode import PythonCodePrinter

    sym = system.symbolic
    d = system.dim
    ys = [sp.Symbol(f"y_{i}", real=True) for i in range(d)]
    names = list(system.params)
    ps = [sp.Symbol(f"p_{k}", real=True) for k in range(len(names))]
    es = [sp.Symbol(f"e_{i}", real=True) for i in range(d)]
    sub = dict(zip(sym.states, ys))
    sub.update({sp.Symbol(k, real=True): ps[j] for j, k in enumerate(names)})
    exprs = [sp.sympify(e).xreplace(sub) for e in system.expressions]
    if system.W_expression is None:
        w = sp.Add(*[(ys[i] - es[i]) ** 2 for i in range(d)])
    else:
        w = sp.sympify(system.W_expression).xreplace(sub)
    repl, reduced = sp.cse(exprs + [w], symbols=sp.numbered_symbols("t_"), order="none")
    pr = PythonCodePrinter({"standard": "python3", "fully_qualified_modules": True})
    lines = ["import math", "", "", "def rhs(y, params, out, work):"]
    lines += [f"    p_{k} = params[{k}]" for k in range(len(names))]
    if system.W_expression is None:
        lines += [f"    e_{i} = params[{len(names) + i}]" for i in range(d)]
    lines += [f"    y_{i} = y[{i}]" for i in range(d)]
    lines += [f"    {pr.doprint(t)} = {pr.doprint(e)}" for t, e in repl]
    lines += [f"    out[{i}] = {pr.doprint(e)}" for i, e in enumerate(reduced)]
    src = "\n".join(lines) + "\n"
    if "math." not in src:
        src = src.replace("import math\n", "", 1)
    params = tuple(float(system.params[k]) for k in names)
    if system.W_expression is None:
        params += tuple(float(v) for v in system.equilibrium)
    return src, params or (0.0,)


_RHS_MODULES: dict = {}


def _rhs_dir():
    import os
    import tempfile
    from pathlib import Path

    base = os.environ.get(RHS_DIR_ENV)
    if base is None:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "zubov_exp"
    for d in (Path(base) / "expression_rhs", Path(tempfile.gettempdir()) / "zubov_exp_rhs"):
        try:
            d.mkdir(parents=True, exist_ok=True)
            if os.access(d, os.W_OK):
                return d
        except OSError:
            continue
    raise OSError(f"no writable folder for the generated right-hand sides (tried {base!s} and "
                  f"{tempfile.gettempdir()}); set {RHS_DIR_ENV} to one")


def _rhs_module(src: str):
    """The module of ``src`` written to ``<cache>/expression_rhs/rhs_<sha1>.py`` (left as it is
    when there already: numba's cache keys on the file's time stamp) and imported, its
    ``rhs`` wrapped in ``njit(cache=True, error_model="numpy")``; once per process. The module
    is registered in ``sys.modules`` under ``zubov_exp_rhs_<sha1>``: numba's cache stores the
    module's name and imports it when it loads the machine code."""
    import hashlib
    import importlib.util
    import os
    import sys

    from numba import njit

    tag = hashlib.sha1(src.encode()).hexdigest()[:20]
    if tag not in _RHS_MODULES:
        path = _rhs_dir() / f"rhs_{tag}.py"
        if not path.exists() or path.read_text() != src:
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmp.write_text(src)
            os.replace(tmp, path)
        spec = importlib.util.spec_from_file_location(f"zubov_exp_rhs_{tag}", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod  # numba's cache records the module by name
        spec.loader.exec_module(mod)
        mod.rhs = njit(cache=True, error_model="numpy")(mod.rhs)
        _RHS_MODULES[tag] = mod
    return _RHS_MODULES[tag]


def _parameters(params: Any, states: list[str], who: str) -> dict[str, float]:
    """``params`` (name -> number, or None) as ``{name: float}``; a one-line error for a
    name that is no identifier, a keyword, a function, constant or state name, or a value
    that is no finite number."""
    params = {} if params is None else params
    if not isinstance(params, Mapping):
        raise ValueError(f"{who}: params must be a mapping name -> number, got {params!r}")
    reserved = set(FUNCTIONS) | set(CONSTANTS)
    for s in states:
        if s in reserved:
            raise ValueError(f"{who}: state name {s!r} is a function or constant name")
    pvals: dict[str, float] = {}
    for k, v in params.items():
        k = str(k)
        if not k.isidentifier() or keyword.iskeyword(k) or k in reserved:
            raise ValueError(f"{who}: parameter name {k!r} is not a usable name")
        if k in states:
            raise ValueError(f"{who}: parameter {k!r} has the name of a state")
        if v is None:
            raise ValueError(f"{who}: parameter {k!r} has no value; give it a number")
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(v)):
            raise ValueError(f"{who}: parameter {k!r} must be a finite number, got {v!r}")
        pvals[k] = float(v)
    return pvals


def _names(states: Any, what: str, who: str) -> list[str]:
    if isinstance(states, (str, bytes)) or not isinstance(states, Sequence) or not states:
        raise ValueError(f"{who}: {what} must be a non-empty list of names, got {states!r}")
    out = []
    for s in states:
        if not isinstance(s, str) or not s.isidentifier() or keyword.iskeyword(s):
            raise ValueError(f"{who}: {what} entry {s!r} is not a name (letters, digits, _)")
        if s in out:
            raise ValueError(f"{who}: {what} name {s!r} appears twice")
        out.append(s)
    return out


def _plain_region(region: Any) -> Any:
    if isinstance(region, Box):
        return {"low": region.low.tolist(), "high": region.high.tolist()}
    if isinstance(region, Mapping):
        return {k: (list(v) if isinstance(v, Sequence) and not isinstance(v, str) else v)
                for k, v in region.items()}
    return region


def _region(region: Any, dim: int, who: str) -> Box:
    if isinstance(region, Box):
        box = region
    else:
        if not isinstance(region, Mapping) or set(region) != {"low", "high"}:
            raise ValueError(f"{who}: region must be {{low: [...], high: [...]}} with {dim} "
                             f"numbers each, got {region!r}")
        try:
            low = np.asarray(region["low"], dtype=np.float64)
            high = np.asarray(region["high"], dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{who}: region low/high must be lists of numbers, got {region!r}") from None
        if low.shape != (dim,) or high.shape != (dim,):
            raise ValueError(f"{who}: region low and high need {dim} numbers each (one per "
                             f"state), got low={region['low']!r}, high={region['high']!r}")
        try:
            box = Box(low, high)
        except ValueError as err:
            raise ValueError(f"{who}: region: {err}") from None
    if box.dim != dim:
        raise ValueError(f"{who}: region has dimension {box.dim}, expected {dim}")
    return box


def _equilibrium(equilibrium: Any, dim: int, psyms: dict, pvals: dict, who: str):
    """The exact equilibrium (sympy numbers) and its float64 value."""
    import sympy as sp

    if isinstance(equilibrium, (str, bytes)) or not isinstance(equilibrium, Sequence):
        raise ValueError(f"{who}: equilibrium must be a list of {dim} numbers, got {equilibrium!r}")
    if len(equilibrium) != dim:
        raise ValueError(f"{who}: equilibrium has {len(equilibrium)} entries but there are {dim} "
                         "states")
    subs = {psyms[k]: _exact(v) for k, v in pvals.items()}
    exact, values = [], []
    for i, v in enumerate(equilibrium):
        if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool):
            if not math.isfinite(float(v)):
                raise ValueError(f"{who}: equilibrium[{i}] = {v!r} is not finite")
            e = _exact(float(v)) if not isinstance(v, (int, np.integer)) else sp.Integer(int(v))
        else:
            e = parse_expression(v, psyms, f"{who}: equilibrium[{i}]",
                                 {"parameter": f"[{', '.join(pvals)}]"}).subs(subs)
        try:
            val = float(sp.N(e, 30))
        except TypeError:
            raise ValueError(f"{who}: equilibrium[{i}] = {v!r} is not a real number") from None
        if not math.isfinite(val):
            raise ValueError(f"{who}: equilibrium[{i}] = {v!r} is not finite")
        exact.append(e)
        values.append(val)
    return exact, np.asarray(values, dtype=np.float64)
