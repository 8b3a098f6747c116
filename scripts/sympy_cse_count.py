"""Operation count of SymPy's cse for the planar 3R extended-Jacobian q̇ (Example 4.3).

kinsym does not depend on SymPy; this script was run once by hand to get the comparison
number recorded in BENCHMARKS.md. It builds the same function kinsym generates — q̇ solving
[J; ∂G/∂q] q̇ = [ẋ; 0] for the unit-link planar 3R with g = sin²q2 + sin²q3, G = ∇g·n_J —
the way a SymPy user would, and counts the operations of the cse'd result with count_ops,
for three common formulations, reporting each (the smallest is the fair comparison).

Run: python3 scripts/sympy_cse_count.py
"""
import sympy as sp

q1, q2, q3, x1, x2 = sp.symbols("q1 q2 q3 xdot1 xdot2")
q = [q1, q2, q3]
f = sp.Matrix([
    sp.cos(q1) + sp.cos(q1 + q2) + sp.cos(q1 + q2 + q3),
    sp.sin(q1) + sp.sin(q1 + q2) + sp.sin(q1 + q2 + q3),
])
J = f.jacobian(q)
nJ = sp.Matrix([
    J[0, 1] * J[1, 2] - J[0, 2] * J[1, 1],
    -(J[0, 0] * J[1, 2] - J[0, 2] * J[1, 0]),
    J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0],
])
g = sp.sin(q2) ** 2 + sp.sin(q3) ** 2
grad = sp.Matrix([sp.diff(g, v) for v in q])
G = (grad.T * nJ)[0]
dG = sp.Matrix([[sp.diff(G, v) for v in q]])
Je = J.col_join(dG)
b = sp.Matrix([x1, x2, 0])


def cost(exprs):
    """(arithmetic operations, sin/cos calls, subexpressions) after cse."""
    replacements, reduced = sp.cse(exprs)
    visual = sum(sp.count_ops(e, visual=True) for _, e in replacements)
    visual += sum(sp.count_ops(e, visual=True) for e in reduced)
    counts = {str(s): int(visual.coeff(s)) for s in visual.free_symbols}
    trig = counts.pop("SIN", 0) + counts.pop("COS", 0)
    return sum(counts.values()), trig, len(replacements), counts


variants = {
    "LUsolve": list(Je.LUsolve(b)) + [Je.det()],
    "Cramer (adjugate / det)": list(Je.adjugate() * b / Je.det()) + [Je.det()],
    "LUsolve after trigsimp of J_e": None,
}
Je_s = Je.applyfunc(sp.trigsimp)
variants["LUsolve after trigsimp of J_e"] = list(Je_s.LUsolve(b)) + [Je_s.det()]
for name, exprs in variants.items():
    ops, trig, n_repl, counts = cost(exprs)
    print(f"{name}: {ops} arithmetic operations and {trig} sin/cos calls after cse "
          f"({n_repl} subexpressions; {counts}), sympy {sp.__version__}")
