#!/usr/bin/env python3
"""Independent high-precision cross-check of `kinsym eval` and `kinsym derive` against SymPy.

Not part of CI (CI has only the Rust toolchain). Needs Python 3 with sympy and mpmath:

    pip install sympy mpmath
    cargo build --release -p kinsym --bin kinsym
    python3 scripts/crosscheck_sympy.py [--kinsym PATH] [--cases NAME,...] [--verbose]

The kinsym binary is taken from --kinsym, else $KINSYM, else <repo>/target/release/kinsym.

What is independent of kinsym: the robots are rebuilt here from their definitions (the preset
tables of kinsym/src/kinematics/presets.rs: planar chains Rz(q)·Tx(l), standard DH rows
Rz(q)·Tz(d)·Tx(a)·Rx(α), with exact rational parameters), multiplied out in SymPy. The tasks
follow kinsym/src/kinematics/model.rs: planar tasks f = (x, y[, φ = Σq]), J = ∂f/∂q; `position`
f = p, J = ∂p/∂q; `orientation`/`pose` have no f and use the geometric Jacobian in base
coordinates, linear rows first. Here its angular rows are derived from the rotation matrix itself,
ω_j = vee(∂R/∂q_j · Rᵀ) (the spatial angular velocity), not from joint axes, and its linear rows
are ∂p/∂q.

Every other quantity is derived from its definition:
  n_J  (r = 1)  component i (1-based) = (−1)^(i+1) det(J without column i)    [derivation.rs]
  Z    (r > 1)  column k = the same generalised cross product over the columns {1..m, m+k},
                scattered into those rows; over the first m-subset whose minor does not
                vanish identically instead of {1..m} when that one does          [derivation.rs]
  g             sin_sq: Σ sin²q_i; manipulability2: det(J Jᵀ) (not Cauchy–Binet);
                manipulability: its square root; joint_centering: −Σ (q_i − mid_i)², mid from the
                limits (0 without limits); or a user expression
  ∇g, G = Zᵀ∇g (not halved), ∂G/∂q, J_e = [J; ∂G/∂q], det J_e, det JJᵀ, q̇ = J_e⁻¹ [ẋ; 0].

Two engines, both at 60 significant digits (mpmath):
  * "sym": everything symbolic in SymPy (Matrix.jacobian, det by the Leibniz formula, diff), evaluated by a
    small exact tree evaluator (rationals stay exact until mpmath), q̇ by mpmath's LU solve
    (partial pivoting) at 60 digits. Used for robots with up to 4 joints.
  * "jet": f, p, R and J symbolic in SymPy as above, evaluated on second-order truncated Taylor
    jets (exact forward-mode differentiation: value, gradient, Hessian) at 60 digits; minors,
    det JJᵀ and det J_e by Gaussian elimination on jets / mpmath. Used for every case (for the
    7-joint arms only this one: a fully symbolic n_J of iiwa7 is 8.4 million operations).
  Where both run, their disagreement is reported as a self-check (it should be ~1e-55).

Relative error of a quantity = max_i |kinsym_i − ref_i| / max_i |ref_i| (normwise, ∞-norm).

`kinsym derive --format json` for planar3r sin_sq(2,3) (and planar:r1,r2,r3) is checked too: each
printed closed form is parsed with sympy.sympify and compared with the SymPy derivation, both by
expand_trig/trigsimp of the difference and numerically at 20 random points at 60 digits.
"""

import argparse
import json
import os
import random
import subprocess
import sys
import time

import mpmath
import sympy as sp
from mpmath import mp, mpf

DPS = 60
mp.dps = DPS
sys.setrecursionlimit(100000)

# --------------------------------------------------------------------------------------------
# Robots (from kinsym/src/kinematics/presets.rs; exact parameters)

PI = sp.pi


def R(text):
    """A preset parameter as an exact SymPy number or expression ('0.4318' -> 2159/5000)."""
    return sp.sympify(text, rational=True)


# (d, a, alpha, limits in degrees or None): standard DH, theta = q.
WRIST4 = [("0", "0", "pi/2", None), ("0", "0", "-pi/2", None), ("0", "0", "pi/2", None),
          ("0", "0", "0", None)]
PUMA7 = [("0", "0.5", "0", None), ("0", "0", "pi/2", (-160, 160)),
         ("0", "0.4318", "0", (-45, 225)), ("0.15005", "0.0203", "-pi/2", (-225, 45)),
         ("0.4318", "0", "pi/2", (-110, 170)), ("0", "0", "-pi/2", (-100, 100)),
         ("0", "0", "0", (-266, 266))]
IIWA7 = [("0.36", "0", "-pi/2", (-170, 170)), ("0", "0", "pi/2", (-120, 120)),
         ("0.42", "0", "pi/2", (-170, 170)), ("0", "0", "-pi/2", (-120, 120)),
         ("0.40", "0", "-pi/2", (-170, 170)), ("0", "0", "pi/2", (-120, 120)),
         ("0.126", "0", "0", (-175, 175))]


def rot_z(t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def rot_x(t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def trans(x, y, z):
    return sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


class Robot:
    def __init__(self, name, n, T, planar, default_task, limits, params):
        self.name, self.n, self.T, self.planar = name, n, T, planar
        self.default_task, self.limits, self.params = default_task, limits, params
        self.q = sp.symbols(f"q1:{n + 1}")


def build_robot(name):
    if name in ("planar3r", "planar4r") or name.startswith("planar:"):
        lengths = (["1"] * int(name[6])) if name in ("planar3r", "planar4r") \
            else name.split(":", 1)[1].split(",")
        lengths = [R(s.strip()) for s in lengths]
        n = len(lengths)
        q = sp.symbols(f"q1:{n + 1}")
        T = sp.eye(4)
        for qi, l in zip(q, lengths):
            T = T * rot_z(qi) * trans(l, 0, 0)
        params = sorted({str(s) for l in lengths for s in l.free_symbols})
        return Robot(name, n, T, True, "planar-position", [None] * n, params)
    table = {"wrist4": (WRIST4, "orientation"), "puma7": (PUMA7, "pose"),
             "iiwa7": (IIWA7, "pose")}[name]
    rows, task = table
    n = len(rows)
    q = sp.symbols(f"q1:{n + 1}")
    T = sp.eye(4)
    limits = []
    for qi, (d, a, alpha, lim) in zip(q, rows):
        T = T * rot_z(qi) * trans(0, 0, R(d)) * trans(R(a), 0, 0) * rot_x(R(alpha))
        limits.append(None if lim is None else (sp.Integer(lim[0]) * PI / 180,
                                                sp.Integer(lim[1]) * PI / 180))
    return Robot(name, n, T, False, task, limits, [])


def task_model(robot, task):
    """(f or None, J) as SymPy matrices, per kinsym/src/kinematics/model.rs."""
    q = sp.Matrix(robot.q)
    p = robot.T[:3, 3]
    Rm = robot.T[:3, :3]
    if task in ("planar-position", "planar-pose"):
        assert robot.planar, "planar task on a non-planar robot"
        f = sp.Matrix([p[0], p[1]] + ([sum(robot.q)] if task == "planar-pose" else []))
        return f, f.jacobian(q)
    if task == "position":
        return sp.Matrix(p), sp.Matrix(p).jacobian(q)
    # Spatial angular velocity: dR/dq_j · Rᵀ = [ω_j]×.
    omega = []
    for qj in robot.q:
        S = Rm.diff(qj) * Rm.T
        omega.append([S[2, 1], S[0, 2], S[1, 0]])
    Jw = sp.Matrix(omega).T
    if task == "orientation":
        return None, Jw
    return None, sp.Matrix(p).jacobian(q).col_join(Jw)


def objective_expr(robot, J, text):
    """g as a SymPy expression, or the marker 'manipulability2'/'manipulability'."""
    body = text.strip()
    for prefix in ("max:", "min:"):
        if body.startswith(prefix):
            body = body[len(prefix):].strip()
    q = robot.q
    if body.startswith("sin_sq"):
        idx = [int(s) for s in body[body.index("(") + 1:body.rindex(")")].split(",")]
        return sum(sp.sin(q[i - 1]) ** 2 for i in idx)
    if body in ("manipulability2", "manipulability"):
        return body
    if body == "joint_centering":
        mids = [0 if l is None else (l[0] + l[1]) / 2 for l in robot.limits]
        return -sum((qi - mid) ** 2 for qi, mid in zip(q, mids))
    names = {str(s): s for s in q}
    names.update({p: sp.Symbol(p) for p in robot.params})
    return sp.sympify(body.replace("^", "**"), locals=names)


# --------------------------------------------------------------------------------------------
# Exact evaluation of SymPy trees over mpf or jets

class Jet:
    """Second-order truncated Taylor jet: value, gradient, Hessian (h None = first order only)."""
    __slots__ = ("v", "g", "h")

    def __init__(self, v, g, h):
        self.v, self.g, self.h = v, g, h

    @staticmethod
    def var(value, i, n):
        g = [mpf(0)] * n
        g[i] = mpf(1)
        return Jet(mpf(value), g, [[mpf(0)] * n for _ in range(n)])

    def order1(self):
        return Jet(self.v, self.g, None)

    def __add__(a, b):
        if isinstance(b, Jet):
            h = None if a.h is None or b.h is None else \
                [[x + y for x, y in zip(ra, rb)] for ra, rb in zip(a.h, b.h)]
            return Jet(a.v + b.v, [x + y for x, y in zip(a.g, b.g)], h)
        return Jet(a.v + b, a.g, a.h)

    __radd__ = __add__

    def __neg__(a):
        return Jet(-a.v, [-x for x in a.g], None if a.h is None else [[-x for x in r] for r in a.h])

    def __sub__(a, b):
        return a + (-b)

    def __rsub__(a, b):
        return (-a) + b

    def __mul__(a, b):
        if not isinstance(b, Jet):
            return Jet(a.v * b, [x * b for x in a.g],
                       None if a.h is None else [[x * b for x in r] for r in a.h])
        g = [a.v * y + b.v * x for x, y in zip(a.g, b.g)]
        h = None
        if a.h is not None and b.h is not None:
            n = len(a.g)
            h = [[a.v * b.h[i][j] + b.v * a.h[i][j] + a.g[i] * b.g[j] + a.g[j] * b.g[i]
                  for j in range(n)] for i in range(n)]
        return Jet(a.v * b.v, g, h)

    __rmul__ = __mul__

    def unary(a, f0, f1, f2):
        n = len(a.g)
        h = None if a.h is None else \
            [[f1 * a.h[i][j] + f2 * a.g[i] * a.g[j] for j in range(n)] for i in range(n)]
        return Jet(f0, [f1 * x for x in a.g], h)

    def recip(a):
        return a.unary(1 / a.v, -1 / a.v ** 2, 2 / a.v ** 3)

    def __truediv__(a, b):
        return a * b.recip() if isinstance(b, Jet) else a * (1 / mpf(b))

    def __rtruediv__(a, b):
        return a.recip() * b

    def __pow__(a, k):
        if isinstance(k, int):
            if k < 0:
                return (a ** (-k)).recip()
            result, base = None, a
            while k:
                if k & 1:
                    result = base if result is None else result * base
                k >>= 1
                if k:
                    base = base * base
            return result if result is not None else 1
        k = mpf(k)
        return a.unary(a.v ** k, k * a.v ** (k - 1), k * (k - 1) * a.v ** (k - 2))


def j_sin(x):
    return x.unary(mpmath.sin(x.v), mpmath.cos(x.v), -mpmath.sin(x.v)) if isinstance(x, Jet) \
        else mpmath.sin(x)


def j_cos(x):
    return x.unary(mpmath.cos(x.v), -mpmath.sin(x.v), -mpmath.cos(x.v)) if isinstance(x, Jet) \
        else mpmath.cos(x)


def j_sqrt(x):
    if isinstance(x, Jet):
        s = mpmath.sqrt(x.v)
        return x.unary(s, 1 / (2 * s), -1 / (4 * s ** 3))
    return mpmath.sqrt(x)


def j_exp(x):
    if isinstance(x, Jet):
        e = mpmath.exp(x.v)
        return x.unary(e, e, e)
    return mpmath.exp(x)


def j_log(x):
    return x.unary(mpmath.log(x.v), 1 / x.v, -1 / x.v ** 2) if isinstance(x, Jet) \
        else mpmath.log(x)


def j_tan(x):
    return j_sin(x) / j_cos(x)


FUNCS = {sp.sin: j_sin, sp.cos: j_cos, sp.exp: j_exp, sp.log: j_log, sp.tan: j_tan}


def evaluate(expr, env, cache):
    """Evaluates a SymPy tree; numbers stay exact until they meet mpmath."""
    hit = cache.get(expr)
    if hit is not None:
        return hit
    if expr.is_Symbol:
        r = env[expr]
    elif expr.is_Integer:
        r = mpf(int(expr))
    elif expr.is_Rational:
        r = mpf(expr.p) / expr.q
    elif expr is sp.pi:
        r = +mp.pi
    elif expr.is_Float:
        raise ValueError(f"inexact float in reference expression: {expr}")
    elif expr.is_Add:
        args = [evaluate(a, env, cache) for a in expr.args]
        args.sort(key=lambda x: not isinstance(x, Jet))  # jets first, so Jet.__add__ runs
        r = args[0]
        for a in args[1:]:
            r = r + a
    elif expr.is_Mul:
        args = [evaluate(a, env, cache) for a in expr.args]
        args.sort(key=lambda x: not isinstance(x, Jet))
        r = args[0]
        for a in args[1:]:
            r = r * a
    elif expr.is_Pow:
        base = evaluate(expr.base, env, cache)
        e = expr.exp
        if e.is_Integer:
            k = int(e)
            r = base ** k if isinstance(base, Jet) else mpmath.power(base, k)
        elif e == sp.Rational(1, 2):
            r = j_sqrt(base)
        elif e == sp.Rational(-1, 2):
            r = 1 / j_sqrt(base)
        else:
            ev = evaluate(e, env, cache)
            if isinstance(ev, Jet):
                r = j_exp(ev * j_log(base))
            else:
                r = base ** ev if isinstance(base, Jet) else mpmath.power(base, ev)
    elif expr.func in FUNCS:
        r = FUNCS[expr.func](evaluate(expr.args[0], env, cache))
    else:
        raise ValueError(f"cannot evaluate {expr.func}")
    cache[expr] = r
    return r


# --------------------------------------------------------------------------------------------
# Linear algebra on mpf / jets (Gaussian elimination with partial pivoting on the values)

def value(x):
    return x.v if isinstance(x, Jet) else x


def det_generic(rows):
    a = [list(r) for r in rows]
    n = len(a)
    if n == 0:
        return mpf(1)
    det = None
    sign = 1
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(value(a[i][k])))
        if value(a[p][k]) == 0:
            return a[0][0] * 0
        if p != k:
            a[k], a[p] = a[p], a[k]
            sign = -sign
        piv = a[k][k]
        det = piv if det is None else det * piv
        inv = 1 / piv
        for i in range(k + 1, n):
            factor = a[i][k] * inv
            for j in range(k + 1, n):
                a[i][j] = a[i][j] - factor * a[k][j]
    return det * sign


def cross_cols(J, cols):
    """Component i (0-based) = (−1)^i det(J[:, cols without cols[i]])."""
    out = []
    for i in range(len(cols)):
        rest = [c for j, c in enumerate(cols) if j != i]
        d = det_generic([[row[c] for c in rest] for row in J])
        out.append(d if i % 2 == 0 else -d)
    return out


def pick_basis(Jv, n, m):
    """The m columns Z is built on (derivation.rs): the first m unless their minor vanishes
    identically, else the first m-subset in lexicographic order whose minor does not. Decided
    here at 60 digits at the (random) configuration itself: a minor that vanishes identically
    is at rounding level (~1e-60 relative to its Hadamard bound), any other one is not."""
    import itertools
    for cols in itertools.combinations(range(n), m):
        sub = mpmath.matrix([[row[c] for c in cols] for row in Jv])
        bound = mpmath.fprod(mpmath.norm(mpmath.matrix([row[c] for c in cols]), 2) for row in Jv)
        if bound != 0 and abs(mpmath.det(sub)) > mpmath.mpf(10) ** -40 * bound:
            return list(cols)
    return list(range(m))


def null_columns(J, n, m, basis=None):
    """n_J (one column) or Z (r columns, the cross products of the basis columns with each other
    column in turn), kinsym's documented convention."""
    zero = J[0][0] * 0
    if n - m == 1:
        return [cross_cols(J, list(range(n)))]
    basis = list(range(m)) if basis is None else basis
    others = [c for c in range(n) if c not in basis]
    cols_out = []
    for other in others:
        cols = sorted(basis + [other])
        c = cross_cols(J, cols)
        col = [zero] * n
        for idx, v in zip(cols, c):
            col[idx] = v
        cols_out.append(col)
    return cols_out


def mp_solve(A, b):
    return [x for x in mpmath.lu_solve(mpmath.matrix(A), mpmath.matrix(b))]


# --------------------------------------------------------------------------------------------
# Reference engines. Each returns a dict of plain mpf values keyed like kinsym's JSON.

def jet_engine(robot, f, J, gexpr, q0, params):
    n, m = robot.n, J.rows
    env = {s: Jet.var(v, i, n) for i, (s, v) in enumerate(zip(robot.q, q0))}
    env.update({sp.Symbol(k): v for k, v in params.items()})
    cache = {}
    Jj = [[evaluate(J[i, j], env, cache) for j in range(n)] for i in range(m)]
    basis = pick_basis([[value(x) for x in r] for r in Jj], n, m)
    Z = null_columns(Jj, n, m, basis)
    if isinstance(gexpr, str):
        JJt = [[sum((Jj[i][k] * Jj[l][k] for k in range(n)), 0 * Jj[0][0]) for l in range(m)]
               for i in range(m)]
        g = det_generic(JJt)
        if gexpr == "manipulability":
            g = j_sqrt(g)
    else:
        g = evaluate(gexpr, env, cache)
        if not isinstance(g, Jet):
            g = Jet(g, [mpf(0)] * n, [[mpf(0)] * n for _ in range(n)])
    grad = [Jet(g.g[i], list(g.h[i]), None) for i in range(n)]  # ∇g to first order
    G = []
    for col in Z:
        acc = None
        for gi, zi in zip(grad, col):
            zi1 = zi.order1() if isinstance(zi, Jet) else zi
            t = gi * zi1
            acc = t if acc is None else acc + t
        G.append(acc)
    out = {
        "basis": basis,
        "J": [[value(x) for x in r] for r in Jj],
        "Z": [[col[i].v if isinstance(col[i], Jet) else col[i] for col in Z] for i in range(n)],
        "g": g.v,
        "grad_g": [x.v for x in grad],
        "G": [x.v for x in G],
        "dG": [list(x.g) for x in G],
    }
    if f is not None:
        out["f"] = [value(evaluate(f[i], env, cache)) for i in range(f.rows)]
    Jv = out["J"]
    out["det_JJt"] = mpmath.det(mpmath.matrix(Jv) * mpmath.matrix(Jv).T)
    out["Je"] = Jv + out["dG"]
    out["det_Je"] = mpmath.det(mpmath.matrix(out["Je"]))
    return out


def det_leibniz(M):
    """det M = Σ_σ sgn σ Π M[i, σ(i)], unexpanded (SymPy's own det simplifies, which takes
    minutes on J_e's entries)."""
    import itertools
    n = M.rows
    terms = []
    for perm in itertools.permutations(range(n)):
        inversions = sum(1 for i in range(n) for j in range(i + 1, n) if perm[i] > perm[j])
        term = sp.Mul(*[M[i, perm[i]] for i in range(n)])
        terms.append(-term if inversions % 2 else term)
    return sp.Add(*terms)


class SymbolicDerivation:
    """Everything in SymPy (robots of up to 4 joints)."""

    def __init__(self, robot, f, J, gexpr):
        n, m = robot.n, J.rows
        q = robot.q
        self.f, self.J = f, J
        if n - m == 1:
            Zc = [[(-1) ** i * det_leibniz(J[:, [c for c in range(n) if c != i]])
                   for i in range(n)]]
        else:
            Zc = []
            for k in range(n - m):
                cols = list(range(m)) + [m + k]
                col = [sp.Integer(0)] * n
                for i, c in enumerate(cols):
                    rest = [cc for j, cc in enumerate(cols) if j != i]
                    col[c] = (-1) ** i * det_leibniz(J[:, rest])
                Zc.append(col)
        self.Z = sp.Matrix(Zc).T  # n×r
        if isinstance(gexpr, str):
            g = det_leibniz(J * J.T)
            if gexpr == "manipulability":
                g = sp.sqrt(g)
        else:
            g = sp.sympify(gexpr)
        self.g = g
        self.grad = sp.Matrix([g.diff(qi) for qi in q])
        self.G = self.Z.T * self.grad  # r×1
        self.dG = self.G.jacobian(sp.Matrix(q))
        self.Je = J.col_join(self.dG)
        self.det_Je = det_leibniz(self.Je)
        self.det_JJt = det_leibniz(J * J.T)

    def values(self, robot, q0, params):
        env = dict(zip(robot.q, q0))
        env.update({sp.Symbol(k): v for k, v in params.items()})
        cache = {}
        ev = lambda M: [[evaluate(M[i, j], env, cache) for j in range(M.cols)]
                        for i in range(M.rows)]
        out = {"J": ev(self.J), "Z": ev(self.Z), "g": evaluate(self.g, env, cache),
               "grad_g": [r[0] for r in ev(self.grad)], "G": [r[0] for r in ev(self.G)],
               "dG": ev(self.dG), "Je": ev(self.Je), "det_Je": evaluate(self.det_Je, env, cache),
               "det_JJt": evaluate(self.det_JJt, env, cache)}
        if self.f is not None:
            out["f"] = [r[0] for r in ev(self.f)]
        return out


def singular_ratios(ref):
    """The reference's Hadamard ratio |det J_e| / Π‖row‖ and σ_min/σ_max of n_J or Z."""
    rows = ref["Je"]
    bound = mpf(1)
    for row in rows:
        bound *= mpmath.sqrt(sum(x * x for x in row))
    hadamard = abs(ref["det_Je"]) / bound if bound else mpf(0)
    s = mpmath.svd_r(mpmath.matrix(ref["Z"]), compute_uv=False)
    sv = [abs(s[i]) for i in range(len(s))]
    return hadamard, (min(sv) / max(sv) if max(sv) else mpf(0))


def add_qdot(ref, xdot, n):
    """q̇ = J_e⁻¹ [ẋ; 0] by mpmath's LU solve with partial pivoting at 60 digits. (SymPy's
    Matrix.LUsolve takes the first pivot that is not exactly zero, so a 1e-62 rounding residue
    of an exact zero entry of J becomes a pivot and the solution is garbage, e.g. for wrist4.)"""
    if ref["det_Je"] == 0:
        ref["qdot"] = None
        return
    b = list(xdot) + [mpf(0)] * (n - len(xdot))
    ref["qdot"] = mp_solve(ref["Je"], b)


# --------------------------------------------------------------------------------------------
# kinsym

def run_kinsym(binary, args):
    p = subprocess.run([binary] + args, capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr.strip()
    return json.loads(p.stdout), None


def fmt(x):
    return repr(float(x))


def rel_err(a, b):
    """max|a − b| / max|b| over flattened values; a (kinsym) may contain None."""
    fa, fb = flatten(a), flatten(b)
    if len(fa) != len(fb):
        return float("inf")
    if any(x is None for x in fa):
        return float("nan")
    num = max((abs(mpf(x) - y) for x, y in zip(fa, fb)), default=mpf(0))
    den = max((abs(y) for y in fb), default=mpf(0))
    if den == 0:
        return float(num)
    return float(num / den)


def flatten(x):
    if isinstance(x, (list, tuple)):
        return [y for e in x for y in flatten(e)]
    return [x]


# --------------------------------------------------------------------------------------------
# Cases

CASES = [
    # name, robot, objective, task override, params, extra configurations
    ("planar3r/sin_sq(2,3)", "planar3r", "sin_sq(2,3)", None, {}, [[0.3, 0.7, -0.4]]),
    ("planar3r/manipulability", "planar3r", "manipulability", None, {}, []),
    ("planar:1,0.8,0.5/manip2", "planar:1,0.8,0.5", "manipulability2", None, {}, []),
    ("planar:r1,r2,r3/sin_sq", "planar:r1,r2,r3", "sin_sq(2,3)", None,
     {"r1": 1.3, "r2": 0.7, "r3": 0.4}, []),
    ("planar4r/sin_sq(2,3)", "planar4r", "sin_sq(2,3)", None, {}, []),
    ("planar4r/expr", "planar4r", "sin(q2)^2*cos(q3) + q4^2", None, {}, []),
    ("planar4r/pose/sin_sq", "planar4r", "sin_sq(2,3)", "planar-pose", {}, []),
    ("wrist4/joint_centering", "wrist4", "joint_centering", None, {}, []),
    ("wrist4/manip2", "wrist4", "manipulability2", None, {}, []),
    ("puma7/joint_centering", "puma7", "joint_centering", None, {}, []),
    ("puma7/manip2", "puma7", "manipulability2", None, {}, []),
    ("iiwa7/joint_centering", "iiwa7", "joint_centering", None, {}, []),
    ("iiwa7/manip2", "iiwa7", "manipulability2", None, {}, []),
    ("iiwa7/position/jc (r=4)", "iiwa7", "joint_centering", "position", {}, []),
]

# Near singularities: (label, case name, q). The q2 = q3 point is where the branch q2 = q3 of
# G = 0 meets the degree-8 branch P (README: q2 = ±0.6637), found below by findroot.
SINGULAR = [
    ("planar3r q2≈q3≈0 (kinematic)", "planar3r/sin_sq(2,3)", [0.3, 1e-7, -2e-7]),
    ("planar3r q2=q3=0 exactly", "planar3r/sin_sq(2,3)", [0.3, 0.0, 0.0]),
    ("planar3r q2=q3=0.6637… (algorithmic)", "planar3r/sin_sq(2,3)", "crossing"),
    ("wrist4 q=0 (kinematic)", "wrist4/manip2", [0.0, 0.0, 0.0, 0.0]),
    ("iiwa7 q=0 (kinematic)", "iiwa7/joint_centering", [0.0] * 7),
]

QUANTITIES = ["f", "J", "nJ/Z", "g", "grad_g", "G", "dG", "Je", "det_Je", "det_JJt",
              "qdot_ext", "qdot_gi"]


def adjugate_basis(J, m, n):
    """(−1)^m [−adj(J_a)·J_b ; det(J_a)·I_r] with J_a the first m columns of J."""
    Ja = mpmath.matrix([row[:m] for row in J])
    Jb = mpmath.matrix([row[m:] for row in J])
    d = mpmath.det(Ja)
    # adj(J_a) by cofactors (not det·inverse, which is meaningless where det J_a ≈ 0).
    adj = mpmath.matrix(m, m)
    for i in range(m):
        for j in range(m):
            minor = [[Ja[a, b] for b in range(m) if b != i] for a in range(m) if a != j]
            adj[i, j] = (-1) ** (i + j) * (mpmath.det(mpmath.matrix(minor)) if minor else 1)
    top = -adj * Jb
    sign = -1 if m % 2 else 1
    return [[sign * top[i, k] for k in range(n - m)] for i in range(m)] + \
           [[sign * d * (1 if i == k else 0) for k in range(n - m)] for i in range(n - m)]


def compare(ks, ref, r):
    """Per-quantity relative errors of kinsym's JSON `ks` against `ref`."""
    errs = {}
    if "f" in ref:
        errs["f"] = rel_err(ks.get("f"), ref["f"]) if "f" in ks else float("inf")
    elif "f" in ks:
        errs["f"] = float("inf")
    errs["J"] = rel_err(ks["J"], ref["J"])
    if r == 1:
        errs["nJ/Z"] = rel_err(ks["nJ"], [row[0] for row in ref["Z"]])
        errs["G"] = rel_err(ks["G"], ref["G"][0])
        errs["dG"] = rel_err(ks["dG"], ref["dG"][0])
    else:
        errs["nJ/Z"] = rel_err(ks["Z"], ref["Z"])
        # derivation.rs: Z = (−1)^m [−adj(J_a)·J_b ; det(J_a)·I_r], J_a the first m columns
        # (when Z is built on other columns the signs interleave and this form does not apply).
        m, n = len(ref["J"]), len(ref["J"][0])
        if ref.get("basis", list(range(m))) == list(range(m)):
            errs["Z=adj (doc)"] = rel_err(ks["Z"], adjugate_basis(ref["J"], m, n))
        errs["G"] = rel_err(ks["G"], ref["G"])
        errs["dG"] = rel_err(ks["dG"], ref["dG"])
    for k in ("g", "grad_g", "Je", "det_Je", "det_JJt"):
        errs[k] = rel_err(ks[k], ref[k])
    for key, law in (("qdot_ext", "extended_jacobian"), ("qdot_gi", "generalized_inverse")):
        got = ks["qdot"].get(law)
        if ref.get("qdot") is None or got is None:
            errs[key] = None
        else:
            errs[key] = rel_err(got, ref["qdot"])
    return errs


def self_check(ks, n, m):
    """Convention-free checks on kinsym's own numbers: J·Z = 0, J q̇ = ẋ, ∂G q̇ = 0."""
    J = mpmath.matrix(ks["J"])
    Z = mpmath.matrix(ks["nJ"]) if "nJ" in ks else mpmath.matrix(ks["Z"])
    jz = mpmath.norm(J * Z, mpmath.inf) / (mpmath.norm(J, mpmath.inf) * mpmath.norm(Z, mpmath.inf))
    res = None
    q = ks["qdot"].get("extended_jacobian")
    if q is not None:
        Je = mpmath.matrix(ks["Je"])
        rhs = mpmath.matrix(list(ks["xdot"]) + [0] * (n - m))
        res = mpmath.norm(Je * mpmath.matrix(q) - rhs, mpmath.inf) / (
            mpmath.norm(Je, mpmath.inf) * mpmath.norm(mpmath.matrix(q), mpmath.inf))
    return float(jz), (None if res is None else float(res))


def configs_for(n, seed, count=4):
    rng = random.Random(seed)
    return [[round(rng.uniform(-1.4, 1.4), 6) for _ in range(n)] for _ in range(count)]


def prepare(case):
    name, robot_name, obj, task, params, extra = case
    robot = build_robot(robot_name)
    task = task or robot.default_task
    f, J = task_model(robot, task)
    gexpr = objective_expr(robot, J, obj)
    sym = SymbolicDerivation(robot, f, J, gexpr) if robot.n <= 4 else None
    return robot, task, f, J, gexpr, sym


def kinsym_args(case, q, xdot):
    name, robot_name, obj, task, params, extra = case
    args = ["eval", "--robot", robot_name, "--objective", obj, "--at", ",".join(map(fmt, q)),
            "--xdot", ",".join(map(fmt, xdot)), "--format", "json"]
    if task:
        args += ["--task", task]
    if params:
        args += ["--param", ",".join(f"{k}={v!r}" for k, v in params.items())]
    return args


def reference(robot, f, J, gexpr, sym, q, xdot, params):
    q0 = [mpf(x) for x in q]  # the exact binary values kinsym evaluates at
    pv = {k: mpf(v) for k, v in params.items()}
    ref = jet_engine(robot, f, J, gexpr, q0, pv)
    agree = None
    if sym is not None:
        sref = sym.values(robot, q0, pv)
        agree = max(rel_err(sref[k], ref[k]) for k in ref if k != "basis")
        ref = sref
    add_qdot(ref, [mpf(x) for x in xdot], robot.n)
    return ref, agree


def run_eval_cases(binary, selected, verbose):
    table = {}
    notes = []
    prepared = {}
    for case in CASES:
        name = case[0]
        if selected and name not in selected:
            continue
        t0 = time.time()
        robot, task, f, J, gexpr, sym = prepare(case)
        prepared[name] = (case, robot, task, f, J, gexpr, sym)
        m = J.rows
        r = robot.n - m
        rng = random.Random(sum(map(ord, name)))  # stable across runs (str hash is salted)
        xdot = [round(rng.uniform(-0.5, 0.5), 3) for _ in range(m)]
        worst = {}
        agree_max = 0.0
        for q in case[5] + configs_for(robot.n, 17 + robot.n):
            ks, err = run_kinsym(binary, kinsym_args(case, q, xdot))
            if ks is None:
                notes.append(f"{name} at {q}: kinsym failed: {err}")
                continue
            ref, agree = reference(robot, f, J, gexpr, sym, q, xdot, case[4])
            if agree is not None:
                agree_max = max(agree_max, agree)
            errs = compare(ks, ref, r)
            jz, res = self_check(ks, robot.n, m)
            errs["J·nJ (self)"] = jz
            if res is not None:
                errs["Je·q̇−[ẋ;0] (self)"] = res
            hadamard, zrank = singular_ratios(ref)
            if hadamard < mpf(10) ** -30:
                got = [law for law, v in ks["qdot"].items() if v is not None]
                notes.append(f"{name} at q={q}: reference J_e is singular (Hadamard ratio "
                             f"{mpmath.nstr(hadamard, 3)}, kinsym det_Je {ks['det_Je']:.2e}); "
                             f"kinsym still returns q̇ for {got or 'no law'}")
            if zrank < mpf(10) ** -30:
                notes.append(f"{name} at q={q}: reference n_J/Z is rank deficient "
                             f"(σ_min/σ_max {mpmath.nstr(zrank, 3)}) although J has full rank")
            if "qdot_errors" in ks:
                notes.append(f"{name} at {q}: qdot_errors {ks['qdot_errors']}")
            for k, v in errs.items():
                if v is None:
                    continue
                worst[k] = max(worst.get(k, 0.0), v) if v == v else float("nan")
                if v > 1e-10 and not k.endswith("(self)"):
                    notes.append(f"{name} at q={q}: {k} rel err {v:.2e}")
            if verbose:
                print(name, q, {k: f"{v:.1e}" for k, v in errs.items() if v is not None}, flush=True)
        worst["engines agree"] = agree_max if sym is not None else None
        table[name] = (robot.n, m, task, worst, time.time() - t0)
    return table, notes, prepared


def run_singular(binary, prepared):
    lines = []
    for label, cname, q in SINGULAR:
        if cname not in prepared:
            continue
        case, robot, task, f, J, gexpr, sym = prepared[cname]
        if q == "crossing":
            # det J_e on q2 = q3 near 0.6637, by findroot on the symbolic det at 60 digits.
            d = sym.det_Je.subs({robot.q[0]: sp.Rational(3, 10), robot.q[2]: robot.q[1]})
            fd = sp.lambdify(robot.q[1], d, modules="mpmath")
            root = mpmath.findroot(fd, mpf("0.66"))
            q = [0.3, float(root), float(root)]
        xdot = [0.1, -0.2, 0.3][:J.rows] + [0.0] * max(0, J.rows - 3)
        ks, err = run_kinsym(binary, kinsym_args(case, q, xdot))
        if ks is None:
            lines.append(f"{label}: kinsym error: {err}")
            continue
        ref, _ = reference(robot, f, J, gexpr, sym, q, xdot, case[4])
        errs = compare(ks, ref, robot.n - J.rows)
        r_is_1 = robot.n - J.rows == 1
        big = {}
        for k, v in errs.items():
            if v is not None and v > 1e-12:
                key = {"nJ/Z": "nJ", "qdot_ext": None, "qdot_gi": None}.get(k, k)
                if key in ks and key in ref:
                    kv = flatten(ks[key])
                    rv = flatten(ref[key][0] if key in ("G", "dG") and r_is_1 else
                                 ([row[0] for row in ref["Z"]] if key == "nJ" else ref[key]))
                    absolute = float(max(abs(mpf(a) - b) for a, b in zip(kv, rv)))
                    scale = float(max(abs(b) for b in rv))
                    big[k] = f"rel {v:.1e} (abs {absolute:.1e}, |ref| {scale:.1e})"
                else:
                    big[k] = f"rel {v:.1e}"
        ext_err = (ks.get("qdot_errors") or {}).get("extended_jacobian", "")
        if ref["det_JJt"] < mpf(10) ** -40 and ext_err.startswith("algorithmic"):
            lines.append(f"{label}: MISLABEL: J is rank deficient (det JJᵀ = 0) but the "
                         f"extended_jacobian law reports '{ext_err}' (SolveError::Algorithmic is "
                         "documented as 'J has full rank but J_e is singular')")
        lines.append(f"{label}: q={q} det_Je ref {mpmath.nstr(ref['det_Je'], 4)} kinsym "
                     f"{ks['det_Je']:.4g}; det_JJt ref {mpmath.nstr(ref['det_JJt'], 4)} kinsym "
                     f"{ks['det_JJt']:.4g}; qdot_errors={ks.get('qdot_errors')}; "
                     f"errors > 1e-12: {big or 'none'}")
    return lines


# --------------------------------------------------------------------------------------------
# `kinsym derive` closed forms

SUBSCRIPT = str.maketrans("₀₁₂₃₄₅₆₇₈₉", "0123456789")


def run_derive(binary, robot_name, obj, params):
    ks, err = run_kinsym(binary, ["derive", "--robot", robot_name, "--objective", obj,
                                  "--format", "json"])
    if ks is None:
        return [f"derive {robot_name} {obj}: kinsym error {err}"]
    case = ("derive", robot_name, obj, None, params, [])
    robot, task, f, J, gexpr, sym = prepare(case)
    names = {str(s): s for s in robot.q}
    names.update({p: sp.Symbol(p) for p in robot.params})
    n = robot.n
    ours = {}
    for i in range(f.rows):
        ours[f"f{i + 1}"] = f[i]
    for i in range(J.rows):
        for j in range(n):
            ours[f"J{i + 1}{j + 1}"] = J[i, j]
    for i in range(n):
        ours[f"n_J{i + 1}"] = sym.Z[i, 0]
        ours[f"∂g/∂q{i + 1}"] = sym.grad[i]
        ours[f"∂G/∂q{i + 1}"] = sym.dG[0, i]
    ours.update({"g": sym.g, "G": sym.G[0], "det J_e": sym.det_Je, "det JJᵀ": sym.det_JJt})
    rng = random.Random(5)
    lines = []
    worst = 0.0
    checked = 0
    for item in ks["quantities"]:
        key = item["name"].translate(SUBSCRIPT)
        if key not in ours:
            lines.append(f"  unmatched derive entry {item['name']!r}")
            continue
        theirs = sp.sympify(item["expr"].replace("^", "**"), locals=names)
        diff = sp.expand(sp.expand_trig(theirs - ours[key]))
        exact = diff == 0 or sp.trigsimp(diff) == 0
        num = 0.0
        free = sorted(diff.free_symbols, key=str)
        for _ in range(20):
            env = {s: mpf(rng.uniform(-3, 3)) for s in free}
            env_all = dict(env)
            for s in list(robot.q) + [sp.Symbol(p) for p in robot.params]:
                env_all.setdefault(s, mpf(rng.uniform(0.2, 2)))
            a = evaluate(theirs, env_all, {})
            b = evaluate(ours[key], env_all, {})
            num = max(num, float(abs(a - b) / max(abs(b), mpf(1))))
        worst = max(worst, num)
        checked += 1
        if not exact or num > 1e-50:
            lines.append(f"  MISMATCH {item['name']}: symbolic-zero={exact} numeric={num:.1e}")
    lines.insert(0, f"derive {robot_name} {obj}: {checked} closed forms checked (incl. G and "
                    f"det J_e); all symbolic differences 0: "
                    f"{not any('MISMATCH' in l for l in lines)}; max numeric rel diff "
                    f"{worst:.1e} (20 points, 60 digits)")
    return lines


# --------------------------------------------------------------------------------------------

def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.environ.get("KINSYM") or os.path.join(here, "..", "target", "release", "kinsym")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinsym", default=default, help="path of the kinsym binary")
    ap.add_argument("--cases", default="", help="semicolon-separated case names (default: all)")
    ap.add_argument("--verbose", action="store_true", help="print every configuration")
    args = ap.parse_args()
    if not os.path.exists(args.kinsym):
        sys.exit(f"kinsym binary not found at {args.kinsym}; build it with "
                 "`cargo build --release -p kinsym --bin kinsym` or pass --kinsym")
    selected = {s.strip() for s in args.cases.split(";") if s.strip()} or None
    table, notes, prepared = run_eval_cases(args.kinsym, selected, args.verbose)
    cols = QUANTITIES + ["Z=adj (doc)", "J·nJ (self)", "Je·q̇−[ẋ;0] (self)", "engines agree"]
    print(f"max relative error of kinsym eval vs a {DPS}-digit SymPy/mpmath reference "
          "(∞-norm, over 5 configurations per case; '-' = not applicable)")
    print(f"{'case':28s} {'n':>2s} {'m':>2s} " + " ".join(f"{c[:9]:>9s}" for c in cols))
    for name, (n, m, task, worst, dt) in table.items():
        cells = []
        for c in cols:
            v = worst.get(c)
            cells.append(f"{'-':>9s}" if v is None else f"{v:9.1e}")
        print(f"{name:28s} {n:2d} {m:2d} " + " ".join(cells) + f"  ({dt:.0f}s)")
    print()
    print("near singularities:")
    for line in run_singular(args.kinsym, prepared):
        print("  " + line)
    print()
    for robot_name, obj, params in (("planar3r", "sin_sq(2,3)", {}),
                                    ("planar:r1,r2,r3", "sin_sq(2,3)", {})):
        for line in run_derive(args.kinsym, robot_name, obj, params):
            print(line)
    print()
    print("notes (relative errors above 1e-10, kinsym failures, qdot errors):")
    for line in notes or ["  none"]:
        print("  " + line)
    bad = [l for l in notes if "rel err" in l or "failed" in l or "still returns" in l]
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
