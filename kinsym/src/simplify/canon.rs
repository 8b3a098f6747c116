//! The trigonometric normal form: expressions as reduced polynomials in sines and cosines.
//!
//! An expression is mapped to a [`Poly`] whose variables are symbols, `sin a` and `cos a` of
//! *base angles* `a`, and opaque atoms (`exp(…)`, `ln(…)`, `abs(…)`, `√(…)` and inverses of
//! polynomials that are not monomials), each atom with a canonical argument. Sines and cosines
//! of sums and integer multiples are expanded by the addition formulas, and every monomial is
//! reduced modulo `sin²a + cos²a = 1` by rewriting `cos²a → 1 − sin²a`, which leaves a unique
//! representative: two trigonometric polynomials are equal exactly when their normal forms are.
//!
//! A base angle is a monomial of the arguments (a symbol, a product such as `q1 q2`, or the
//! constant 1) divided by the least common denominator of its coefficients in all
//! trigonometric arguments of the expression (so `sin q` and `sin(q/2)` together use `q/2`, and
//! `sin 1` and `sin ½` use `½`). Integer multiples of `π/2` are evaluated exactly. Rational functions are represented with atoms `1/P` for primitive, sign-normalised
//! polynomials `P`; that makes the form canonical for polynomials and deterministic and
//! idempotent for quotients, but it does not cancel common factors of numerator and
//! denominator, which is the job of the rational-function layer.

use rustc_hash::FxHashMap;

use super::SimplifyError;
use crate::expr::{ExprId, Func, Graph, Node, SymbolId};
use crate::number::Rational;
use crate::poly::{Monomial, Poly};

/// What a polynomial variable stands for.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum Var {
    /// A symbol used as a polynomial variable.
    Sym(SymbolId),
    /// `sin a` of a base angle `a`.
    Sin(ExprId),
    /// `cos a` of a base angle `a`.
    Cos(ExprId),
    /// An opaque canonical expression (`exp(…)`, `ln(…)`, `abs(…)`, `sign(…)`).
    Atom(ExprId),
    /// `1/P` for a primitive, sign-normalised polynomial `P` given as its canonical expression.
    Inv(ExprId),
    /// `√u` for a canonical `u`.
    Sqrt(ExprId),
}

/// Multiples of an angle beyond this are not expanded (the expansion has ~k² terms).
const MAX_MULTIPLE: i64 = 64;

/// The largest |exponent| in `p` (0 for a constant), widened so that sums cannot overflow.
fn max_exponent(p: &Poly) -> i64 {
    p.terms()
        .iter()
        .flat_map(|(m, _)| m.pairs().iter().map(|&(_, e)| i64::from(e).abs()))
        .max()
        .unwrap_or(0)
}

/// The most variables in one monomial of `p`.
fn max_width(p: &Poly) -> usize {
    p.terms().iter().map(|(m, _)| m.pairs().len()).max().unwrap_or(0)
}

/// The largest coefficient, in bits, that a product or power may produce: `√0.46^5555501`
/// asked for 0.46^2777750 exactly, 10⁷ bits, which took minutes (fuzz: `simplify_parse`).
const MAX_POWER_BITS: u64 = 1 << 16;

/// The bits of the largest coefficient of `p` ([`Rational::bits`]: ±1 counts 0, so that its
/// powers never grow).
fn max_coefficient_bits(p: &Poly) -> u64 {
    p.terms().iter().map(|(_, c)| c.bits()).max().unwrap_or(0)
}

/// One normal-form computation over a graph.
pub(crate) struct Canon<'g> {
    pub(crate) graph: &'g mut Graph,
    vars: Vec<Var>,
    index: FxHashMap<Var, u32>,
    /// For `Inv` and `Sqrt` variables, the polynomial of `P` or `u`.
    aux: FxHashMap<u32, Poly>,
    /// Denominators of the base angles, keyed by the monomial they divide (absent means 1).
    denominators: FxHashMap<ExprId, i64>,
    /// Set when a denominator grew, so that the pass must start again.
    restart: bool,
    term_limit: usize,
    /// Term operations left (products of terms, rewrites, terms added) before the computation
    /// gives up with [`SimplifyError::TooLarge`]: a bound on time, where `term_limit` bounds
    /// size. Counted, not timed, so that whether a normal form is computed does not depend
    /// on the machine.
    pub(crate) work_left: u64,
}

impl<'g> Canon<'g> {
    pub(crate) fn new(graph: &'g mut Graph, term_limit: usize) -> Canon<'g> {
        Canon {
            graph,
            vars: Vec::new(),
            index: FxHashMap::default(),
            aux: FxHashMap::default(),
            denominators: FxHashMap::default(),
            restart: false,
            term_limit,
            work_left: u64::MAX,
        }
    }

    /// Spends `amount` term operations of the work budget.
    fn spend(&mut self, amount: usize, terms: usize) -> Result<(), SimplifyError> {
        let amount = amount as u64;
        if amount > self.work_left {
            self.work_left = 0;
            return Err(SimplifyError::TooLarge { terms });
        }
        self.work_left -= amount;
        Ok(())
    }

    /// The normal form of `root` as a polynomial.
    pub(crate) fn poly_of(&mut self, root: ExprId) -> Result<Poly, SimplifyError> {
        // Each restart strictly grows a denominator; the number of symbols bounds the rounds
        // that can matter, and the cap guards against pathological inputs.
        for _ in 0..64 {
            self.restart = false;
            let p = self.pass(root)?;
            if !self.restart {
                return Ok(p);
            }
        }
        Err(SimplifyError::TooLarge { terms: 0 })
    }

    /// The normal form of `root` as an expression.
    pub(crate) fn canonical(&mut self, root: ExprId) -> Result<ExprId, SimplifyError> {
        let p = self.poly_of(root)?;
        self.expr_of(&p)
    }

    fn var(&mut self, v: Var) -> u32 {
        if let Some(&i) = self.index.get(&v) {
            return i;
        }
        let i = self.vars.len() as u32;
        self.vars.push(v);
        self.index.insert(v, i);
        i
    }

    /// The variables `(sin a, cos a)` of a base angle.
    fn trig_pair(&mut self, angle: ExprId) -> (u32, u32) {
        (self.var(Var::Sin(angle)), self.var(Var::Cos(angle)))
    }

    fn pass(&mut self, root: ExprId) -> Result<Poly, SimplifyError> {
        let order = self.graph.reachable(&[root]);
        let mut polys: FxHashMap<ExprId, Poly> = FxHashMap::default();
        for id in order {
            let node = self.graph.node(id).clone();
            let p = match node {
                Node::Const(c) => Poly::constant(c),
                Node::Sym(s) => Poly::var(self.var(Var::Sym(s))),
                Node::Add(terms) => {
                    let mut acc = Poly::zero();
                    for t in terms.iter() {
                        // A merge costs both lengths.
                        self.spend(acc.len() + polys[t].len(), acc.len())?;
                        acc = acc.add(&polys[t]);
                    }
                    acc
                }
                Node::Mul(factors) => {
                    let mut acc = Poly::one();
                    for f in factors.iter() {
                        acc = self.mul(&acc, &polys[f])?;
                    }
                    acc
                }
                Node::Pow(base, n) => {
                    let b = if n < 0 {
                        self.invert(&polys[&base], base)?
                    } else {
                        polys[&base].clone()
                    };
                    self.pow(&b, n.unsigned_abs())?
                }
                Node::Func(Func::Sin, arg) => self.trig(&polys[&arg])?.0,
                Node::Func(Func::Cos, arg) => self.trig(&polys[&arg])?.1,
                Node::Func(Func::Sqrt, arg) => self.sqrt(&polys[&arg])?,
                Node::Func(f, arg) => {
                    let a = self.expr_of(&polys[&arg])?;
                    let e = self.graph.func(f, a);
                    match self.graph.as_const(e) {
                        Some(c) => Poly::constant(c.clone()),
                        None => Poly::var(self.var(Var::Atom(e))),
                    }
                }
            };
            if p.len() > self.term_limit {
                return Err(SimplifyError::TooLarge { terms: p.len() });
            }
            polys.insert(id, p);
        }
        Ok(polys.remove(&root).unwrap_or_default())
    }

    fn mul(&mut self, a: &Poly, b: &Poly) -> Result<Poly, SimplifyError> {
        if a.len().saturating_mul(b.len()) > self.term_limit.saturating_mul(4) {
            return Err(SimplifyError::TooLarge { terms: a.len() * b.len() });
        }
        // Exponents are i32: a product whose exponents could leave that range is too large, as
        // is one whose coefficients would pass the bound on their size.
        if max_exponent(a) + max_exponent(b) > i64::from(i32::MAX)
            || max_coefficient_bits(a) + max_coefficient_bits(b) > MAX_POWER_BITS
        {
            return Err(SimplifyError::TooLarge { terms: a.len().max(b.len()) });
        }
        // Each product of terms multiplies two coefficients (in 64-bit words) and merges two
        // monomials (in variables).
        let words = 1 + (max_coefficient_bits(a) + max_coefficient_bits(b)) / 64;
        let width = 1 + (max_width(a) + max_width(b)) / 4;
        let cost = (a.len() * b.len()).saturating_mul(words as usize).saturating_mul(width);
        self.spend(cost, a.len().max(b.len()))?;
        self.reduce(&a.mul(b))
    }

    /// `base^n` by repeated squaring, each product reduced and bounded like [`Canon::mul`]
    /// (the normal form of a product does not depend on how it is grouped). A loop of n
    /// multiplications took minutes for `r^666951939` (fuzz: `simplify_parse`).
    fn pow(&mut self, base: &Poly, n: u32) -> Result<Poly, SimplifyError> {
        if max_exponent(base).saturating_mul(i64::from(n)) > i64::from(i32::MAX)
            || max_coefficient_bits(base).saturating_mul(u64::from(n)) > MAX_POWER_BITS
        {
            return Err(SimplifyError::TooLarge { terms: base.len() });
        }
        let mut result = Poly::one();
        let mut square = base.clone();
        let mut e = n;
        while e > 0 {
            if e & 1 == 1 {
                result = self.mul(&result, &square)?;
            }
            e >>= 1;
            if e > 0 {
                square = self.mul(&square, &square)?;
            }
        }
        Ok(result)
    }

    /// Rewrites every reducible monomial until none is left.
    pub(crate) fn reduce(&mut self, p: &Poly) -> Result<Poly, SimplifyError> {
        if p.terms().iter().all(|(m, _)| !self.is_reducible(m)) {
            return Ok(p.clone());
        }
        let mut done: Vec<(Monomial, Rational)> = Vec::with_capacity(p.len());
        let mut work: Vec<(Monomial, Rational)> = p.terms().to_vec();
        while let Some((m, c)) = work.pop() {
            self.spend(1, work.len())?;
            match self.rewrite(&m)? {
                None => done.push((m, c)),
                Some(replacement) => {
                    self.spend(replacement.len(), work.len())?;
                    work.extend(replacement.scale(&c).terms().iter().cloned());
                    if work.len() > self.term_limit.saturating_mul(4) {
                        return Err(SimplifyError::TooLarge { terms: work.len() });
                    }
                }
            }
        }
        Ok(Poly::from_terms(done))
    }

    fn is_reducible(&self, m: &Monomial) -> bool {
        m.pairs().iter().any(|&(v, e)| match self.vars[v as usize] {
            Var::Cos(_) => e >= 2,
            Var::Sqrt(_) => !(-1..=1).contains(&e),
            Var::Inv(_) => e < 0,
            _ => false,
        })
    }

    /// One rewriting step of a reducible monomial; `None` when it is already reduced.
    fn rewrite(&mut self, m: &Monomial) -> Result<Option<Poly>, SimplifyError> {
        for &(v, e) in m.pairs() {
            match self.vars[v as usize] {
                Var::Cos(angle) if e >= 2 => {
                    // cos^e a = cos^(e mod 2) a · (1 − sin² a)^(e div 2)
                    let (s, _) = self.trig_pair(angle);
                    let rest = m.without(v).mul(&Monomial::var(v, e % 2));
                    let one_minus_s2 =
                        Poly::one().sub(&Poly::term(Monomial::var(s, 2), Rational::ONE));
                    let one_minus_s2 = self.pow(&one_minus_s2, (e / 2) as u32)?;
                    return Ok(Some(one_minus_s2.mul_term(&rest, &Rational::ONE)));
                }
                Var::Sqrt(u_expr) if !(-1..=1).contains(&e) => {
                    // √u^e = √u^(e mod 2) · u^(e div 2), with u^k for k < 0 through 1/u.
                    let u = self.aux[&v].clone();
                    let k = e / 2;
                    let base = if k < 0 { self.invert(&u, u_expr)? } else { u };
                    let rest = m.without(v).mul(&Monomial::var(v, e % 2));
                    let power = self.pow(&base, k.unsigned_abs())?;
                    return Ok(Some(power.mul_term(&rest, &Rational::ONE)));
                }
                Var::Inv(_) if e < 0 => {
                    // (1/P)^e for e < 0 is P^|e|.
                    let p = self.aux[&v].clone();
                    let power = self.pow(&p, e.unsigned_abs())?;
                    return Ok(Some(power.mul_term(&m.without(v), &Rational::ONE)));
                }
                _ => {}
            }
        }
        Ok(None)
    }

    /// `1 / p` in normal form; `at` is the expression of `p`, named in the error when `p` is 0.
    fn invert(&mut self, p: &Poly, at: ExprId) -> Result<Poly, SimplifyError> {
        if p.is_zero() {
            return Err(SimplifyError::DivisionByZero { denominator: at });
        }
        if let Some((m, c)) = p.as_term() {
            let inv = Poly::term(m.inverse(), c.recip().unwrap_or(Rational::ONE));
            return self.reduce(&inv);
        }
        // p = content · m · q with q primitive and sign-normalised, so 1/p = m⁻¹ · (1/q) / content.
        let m = p.monomial_gcd();
        let mut content = p.content();
        let mut q =
            self.reduce(&p.mul_term(&m.inverse(), &content.recip().unwrap_or(Rational::ONE)))?;
        if self.leading_is_negative(&q)? {
            q = q.neg();
            content = content.neg();
        }
        let q_expr = self.expr_of(&q)?;
        let v = self.var(Var::Inv(q_expr));
        self.aux.insert(v, q);
        let inv = Poly::term(
            m.inverse().mul(&Monomial::var(v, 1)),
            content.recip().unwrap_or(Rational::ONE),
        );
        self.reduce(&inv)
    }

    fn sqrt(&mut self, u: &Poly) -> Result<Poly, SimplifyError> {
        if let Some(c) = u.as_constant() {
            if let Some(root) = c.sqrt_exact() {
                return Ok(Poly::constant(root));
            }
        }
        let u_expr = self.expr_of(u)?;
        let v = self.var(Var::Sqrt(u_expr));
        self.aux.insert(v, u.clone());
        Ok(Poly::var(v))
    }

    /// Whether the structurally first term of `p` has a negative coefficient; this fixes the
    /// sign of atoms independently of the order in which variables were met.
    fn leading_is_negative(&mut self, p: &Poly) -> Result<bool, SimplifyError> {
        let mut monomials = Vec::with_capacity(p.len());
        for (m, _) in p.terms() {
            monomials.push(self.expr_of(&Poly::term(m.clone(), Rational::ONE))?);
        }
        // One comparison for all terms, so that long products are sorted once, not once per
        // pair (fuzz: `simplify_parse`, tan of long products took 38 s).
        let first = self.graph.first_structurally(&monomials);
        Ok(first.is_some_and(|i| p.terms()[i].1.is_negative()))
    }

    /// `(sin A, cos A)` in normal form for an argument `A` given in normal form.
    ///
    /// Each monomial `c·m` of `A` (the constant term included, as `m = 1`) contributes an
    /// integer multiple `c·d` of the base angle `m/d`, where `d` is the least common denominator
    /// of the coefficients of `m` over all trigonometric arguments seen; the addition formulas
    /// then combine the parts. Sharing base angles this way keeps the form canonical when
    /// angles are later combined (`sin 1 cos ½ + cos 1 sin ½ = sin(3/2)`).
    fn trig(&mut self, arg: &Poly) -> Result<(Poly, Poly), SimplifyError> {
        let mut parts: Vec<(ExprId, i64)> = Vec::new();
        let mut rest = Poly::zero();
        let mut quarter_turns: i64 = 0;
        for (m, c) in arg.terms() {
            let is_pi =
                matches!(m.pairs(), [(v, 1)] if self.vars[*v as usize] == Var::Sym(SymbolId::PI));
            if is_pi {
                // c·π is a whole number of quarter turns when 2c is an integer.
                if let Some(n) = c.mul(&Rational::int(2)).to_i64() {
                    quarter_turns += n.rem_euclid(4);
                    continue;
                }
            }
            let key = self.expr_of(&Poly::term(m.clone(), Rational::ONE))?;
            let mut d = self.denominators.get(&key).copied().unwrap_or(1);
            let mut k = c.mul(&Rational::int(d));
            if !k.is_integer() {
                let extra = i64::try_from(k.denom()).unwrap_or(i64::MAX);
                d = d.saturating_mul(extra);
                self.denominators.insert(key, d);
                self.restart = true;
                k = c.mul(&Rational::int(d));
            }
            match k.to_i64() {
                Some(n) if n.abs() <= MAX_MULTIPLE => {
                    let angle = self.base_angle(key, d);
                    parts.push((angle, n));
                }
                _ => rest = rest.add(&Poly::term(m.clone(), c.clone())),
            }
        }
        if !rest.is_zero() {
            // Multiples too large to expand stay one opaque angle, with a canonical sign.
            let negative = self.leading_is_negative(&rest)?;
            let angle = self.expr_of(&if negative { rest.neg() } else { rest })?;
            parts.push((angle, if negative { -1 } else { 1 }));
        }
        let (mut s, mut c) = (Poly::zero(), Poly::one());
        for (angle, n) in parts {
            let (sn, cn) = self.multiple(angle, n)?;
            let s_new = self.mul(&s, &cn)?.add(&self.mul(&c, &sn)?);
            let c_new = self.mul(&c, &cn)?.sub(&self.mul(&s, &sn)?);
            (s, c) = (s_new, c_new);
        }
        Ok(match quarter_turns.rem_euclid(4) {
            0 => (s, c),
            1 => (c, s.neg()),
            2 => (s.neg(), c.neg()),
            _ => (c.neg(), s),
        })
    }

    /// The base angle `m / d` for a monomial expression `m`.
    fn base_angle(&mut self, m: ExprId, d: i64) -> ExprId {
        if d == 1 {
            m
        } else {
            let inv = Rational::new(1, d).unwrap_or(Rational::ONE);
            self.graph.scale_by(inv, m)
        }
    }

    /// `(sin n·a, cos n·a)` for a base angle `a`.
    fn multiple(&mut self, angle: ExprId, n: i64) -> Result<(Poly, Poly), SimplifyError> {
        let (sv, cv) = self.trig_pair(angle);
        let (s1, c1) = (Poly::var(sv), Poly::var(cv));
        let (mut s, mut c) = (Poly::zero(), Poly::one());
        for _ in 0..n.unsigned_abs() {
            let s_new = self.mul(&s, &c1)?.add(&self.mul(&c, &s1)?);
            let c_new = self.mul(&c, &c1)?.sub(&self.mul(&s, &s1)?);
            (s, c) = (s_new, c_new);
        }
        Ok(if n < 0 { (s.neg(), c) } else { (s, c) })
    }

    /// The expression of a polynomial in normal form.
    pub(crate) fn expr_of(&mut self, p: &Poly) -> Result<ExprId, SimplifyError> {
        let mut terms = Vec::with_capacity(p.len());
        for (m, c) in p.terms() {
            let mut factors = Vec::with_capacity(m.pairs().len() + 1);
            factors.push(self.graph.constant(c.clone()));
            for &(v, e) in m.pairs() {
                let (base, exp) = match self.vars[v as usize] {
                    Var::Sym(s) => (self.graph.sym(s), e),
                    Var::Sin(a) => (self.graph.sin(a), e),
                    Var::Cos(a) => (self.graph.cos(a), e),
                    Var::Atom(x) => (x, e),
                    Var::Inv(q) => (q, -e),
                    Var::Sqrt(u) => (self.graph.sqrt(u), e),
                };
                factors.push(
                    self.graph
                        .pow(base, exp)
                        .map_err(|_| SimplifyError::DivisionByZero { denominator: base })?,
                );
            }
            terms.push(self.graph.mul(&factors));
        }
        Ok(self.graph.add(&terms))
    }
}
