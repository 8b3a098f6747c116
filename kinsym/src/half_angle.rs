//! Rational functions of joint angles in half-angle tangents, where "lowest terms" is defined.
//!
//! A trigonometric polynomial in the angles `qᵢ` becomes, under the tangent half-angle
//! substitution `tᵢ = tan(qᵢ/2)`, `sin qᵢ = 2tᵢ/(1+tᵢ²)`, `cos qᵢ = (1−tᵢ²)/(1+tᵢ²)`, a
//! polynomial in the `tᵢ` divided by powers of `1 + tᵢ²`: an element of the field `Q(t)`, where
//! numerator and denominator have a gcd and irreducible factors. [`HalfAngleFn`] is that value:
//! `num / (den · Π (1+tᵢ²)^circleᵢ)`. The factors `1 + tᵢ²` never vanish for real angles (they
//! are units on the real torus) and are kept apart as exponents.
//!
//! The substitution hides the point `qᵢ = π` at `tᵢ = ∞`. Its order is the degree drop: a
//! value of the form above behaves like `cos(qᵢ/2)^(2·circleᵢ + deg den − deg num)` near
//! `qᵢ = π` ([`HalfAngleFn::order_at_pi`]). Geometrically, a polynomial `p(t)` of degree `eᵢ` in
//! `tᵢ` is the dehomogenisation of the form `p_h = Π cos(qᵢ/2)^eᵢ · p(t)`, homogeneous in
//! `(sin(qᵢ/2), cos(qᵢ/2))`; [`Form`] is that view. It gives every factor a readable trigonometric
//! form ([`Form::trig_expr`]: full angles when the degree is even, `1 + 2 cos q2`; half angles
//! otherwise, `sin((q2−q3)/2)`) and restricts cleanly to linear relations between angles
//! ([`Relation`]): `e^{i q_j/2}` is a product of `(cos(qᵢ/2) + i sin(qᵢ/2))^{kᵢ}`.
//!
//! [`Converter`] maps expressions of the DAG to [`HalfAngleFn`]s: sums, products, integer
//! powers, and `sin`/`cos` of integer combinations of angles plus multiples of π/2; robot
//! parameters (link lengths as symbols) become further polynomial variables. Anything else
//! (`sqrt`, `exp`, an angle outside a trigonometric function) is reported, not approximated.

use rustc_hash::FxHashMap;

use crate::expr::{ExprId, Func, Graph, Node, SymbolId};
use crate::number::Rational;
use crate::poly::{gcd, Monomial, Poly};

/// Why an expression is not a rational function of half-angle tangents.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RationalError {
    /// A joint angle occurs outside `sin`/`cos` (so the expression is not trigonometric in it).
    #[error("the angle {0} occurs outside sin/cos, so the expression is not a rational function of tan({0}/2)")]
    NotTrigonometric(String),
    /// A construct the half-angle substitution does not cover.
    #[error("unsupported in the rational-function analysis: {0}")]
    Unsupported(String),
    /// A division by an expression that is identically zero.
    #[error("division by an expression that is identically zero")]
    DivisionByZero,
    /// An intermediate polynomial grew beyond the term limit.
    #[error("the half-angle polynomials are too large ({terms} terms, limit {limit})")]
    TooLarge {
        /// Terms reached.
        terms: usize,
        /// The limit.
        limit: usize,
    },
}

/// The variables of the half-angle world: `tᵢ = tan(qᵢ/2)` for the angles, then parameters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HalfAngle {
    /// The angle symbols; variable `i` is `tan(angles[i]/2)`.
    pub angles: Vec<SymbolId>,
    /// Parameter symbols; variable `angles.len() + j` is `params[j]`.
    pub params: Vec<SymbolId>,
}

impl HalfAngle {
    /// Variables for these angles (parameters are added as the converter meets them).
    pub fn new(angles: &[SymbolId]) -> HalfAngle {
        HalfAngle { angles: angles.to_vec(), params: Vec::new() }
    }

    /// The number of angle variables.
    pub fn n_angles(&self) -> usize {
        self.angles.len()
    }

    /// The variable of an angle symbol.
    pub fn angle_var(&self, s: SymbolId) -> Option<u32> {
        self.angles.iter().position(|&a| a == s).map(|i| i as u32)
    }

    /// The symbol behind a variable.
    pub fn symbol_of(&self, var: u32) -> Option<SymbolId> {
        let v = var as usize;
        if v < self.angles.len() {
            Some(self.angles[v])
        } else {
            self.params.get(v - self.angles.len()).copied()
        }
    }

    /// Whether `var` is an angle variable.
    pub fn is_angle(&self, var: u32) -> bool {
        (var as usize) < self.angles.len()
    }

    fn param_var(&mut self, s: SymbolId) -> u32 {
        match self.params.iter().position(|&p| p == s) {
            Some(j) => (self.angles.len() + j) as u32,
            None => {
                self.params.push(s);
                (self.angles.len() + self.params.len() - 1) as u32
            }
        }
    }

    /// The printed name of a variable: `t2` for `tan(q2/2)`, a parameter's own name.
    pub fn var_name(&self, graph: &Graph, var: u32) -> String {
        match self.symbol_of(var) {
            Some(s) if self.is_angle(var) => {
                let name = graph.symbol_name(s);
                match name.strip_prefix('q') {
                    Some(rest) if !rest.is_empty() => format!("t{rest}"),
                    _ => format!("t_{name}"),
                }
            }
            Some(s) => graph.symbol_name(s).to_owned(),
            None => format!("x{var}"),
        }
    }

    /// A polynomial in these variables as an expression with symbols `t2`, `r1`, … (for printing).
    pub fn poly_expr(&self, graph: &mut Graph, p: &Poly) -> ExprId {
        let mut terms = Vec::with_capacity(p.len());
        for (m, c) in p.terms() {
            let mut factors = vec![graph.constant(c.clone())];
            for &(v, e) in m.pairs() {
                let name = self.var_name(graph, v);
                let s = graph.symbol(&name);
                factors.push(graph.pow(s, e).unwrap_or(s));
            }
            terms.push(graph.mul(&factors));
        }
        graph.add(&terms)
    }
}

/// `num / (den · Π (1+tᵢ²)^circle[i])` over the angle variables of a [`HalfAngle`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HalfAngleFn {
    /// The numerator.
    pub num: Poly,
    /// The denominator, apart from the powers of `1 + tᵢ²`.
    pub den: Poly,
    /// The exponents of `1 + tᵢ²` in the denominator (negative: in the numerator), one per angle.
    pub circle: Vec<i32>,
}

fn circle_poly(var: u32) -> Poly {
    Poly::one().add(&Poly::term(Monomial::var(var, 2), Rational::ONE))
}

impl HalfAngleFn {
    /// The constant `c`.
    pub fn constant(c: Rational, n_angles: usize) -> HalfAngleFn {
        HalfAngleFn { num: Poly::constant(c), den: Poly::one(), circle: vec![0; n_angles] }
    }

    /// A polynomial (no denominator).
    pub fn poly(p: Poly, n_angles: usize) -> HalfAngleFn {
        HalfAngleFn { num: p, den: Poly::one(), circle: vec![0; n_angles] }
    }

    /// Whether the value is zero.
    pub fn is_zero(&self) -> bool {
        self.num.is_zero()
    }

    fn n(&self) -> usize {
        self.circle.len()
    }

    /// `Π (1+tᵢ²)^kᵢ` for non-negative `kᵢ`.
    fn circles(k: &[i32]) -> Poly {
        k.iter()
            .enumerate()
            .filter(|(_, &e)| e > 0)
            .fold(Poly::one(), |acc, (i, &e)| acc.mul(&circle_poly(i as u32).pow(e as u32)))
    }

    /// `self + other`.
    pub fn add(&self, other: &HalfAngleFn) -> HalfAngleFn {
        if self.is_zero() {
            return other.clone();
        }
        if other.is_zero() {
            return self.clone();
        }
        let n = self.n();
        let c: Vec<i32> = (0..n).map(|i| self.circle[i].max(other.circle[i])).collect();
        let da: Vec<i32> = (0..n).map(|i| c[i] - self.circle[i]).collect();
        let db: Vec<i32> = (0..n).map(|i| c[i] - other.circle[i]).collect();
        let a = self.num.mul(&Self::circles(&da));
        let b = other.num.mul(&Self::circles(&db));
        if self.den == other.den {
            HalfAngleFn { num: a.add(&b), den: self.den.clone(), circle: c }
        } else {
            HalfAngleFn {
                num: a.mul(&other.den).add(&b.mul(&self.den)),
                den: self.den.mul(&other.den),
                circle: c,
            }
        }
    }

    /// `−self`.
    pub fn neg(&self) -> HalfAngleFn {
        HalfAngleFn { num: self.num.neg(), den: self.den.clone(), circle: self.circle.clone() }
    }

    /// `self − other`.
    pub fn sub(&self, other: &HalfAngleFn) -> HalfAngleFn {
        self.add(&other.neg())
    }

    /// `self · other`.
    pub fn mul(&self, other: &HalfAngleFn) -> HalfAngleFn {
        let circle = self.circle.iter().zip(&other.circle).map(|(a, b)| a + b).collect();
        let den = if other.den.as_constant().is_some_and(|c| c.is_one()) {
            self.den.clone()
        } else if self.den.as_constant().is_some_and(|c| c.is_one()) {
            other.den.clone()
        } else {
            self.den.mul(&other.den)
        };
        HalfAngleFn { num: self.num.mul(&other.num), den, circle }
    }

    /// `1 / self`; `None` for zero.
    pub fn recip(&self) -> Option<HalfAngleFn> {
        if self.is_zero() {
            return None;
        }
        Some(HalfAngleFn {
            num: self.den.clone(),
            den: self.num.clone(),
            circle: self.circle.iter().map(|c| -c).collect(),
        })
    }

    /// `self^n`; `None` for a negative power of zero.
    pub fn pow(&self, n: i32) -> Option<HalfAngleFn> {
        let base = if n < 0 { self.recip()? } else { self.clone() };
        let k = n.unsigned_abs();
        Some(HalfAngleFn {
            num: base.num.pow(k),
            den: base.den.pow(k),
            circle: base.circle.iter().map(|c| c * k as i32).collect(),
        })
    }

    /// The order of the pole at `q_var = π` (negative: a zero of that order), at a generic point
    /// of that hypersurface: `deg num − deg den − 2·circle` in `t_var`.
    pub fn order_at_pi(&self, var: u32) -> i64 {
        i64::from(self.num.degree_in(var))
            - i64::from(self.den.degree_in(var))
            - 2 * i64::from(self.circle[var as usize])
    }

    /// The same value in lowest terms: `1 + tᵢ²` factors moved into `circle`, numerator and
    /// denominator coprime, the denominator primitive with a positive leading coefficient and
    /// the constant in the numerator. Equal values give equal results.
    pub fn lowest_terms(&self) -> HalfAngleFn {
        if self.is_zero() {
            return HalfAngleFn::constant(Rational::ZERO, self.n());
        }
        let mut circle = self.circle.clone();
        let mut num = self.num.clone();
        let mut den = self.den.clone();
        for (i, exponent) in circle.iter_mut().enumerate() {
            let c = circle_poly(i as u32);
            let (k, rest) = num.multiplicity_of(&c, u32::MAX);
            num = rest;
            *exponent -= k as i32;
            let (k, rest) = den.multiplicity_of(&c, u32::MAX);
            den = rest;
            *exponent += k as i32;
        }
        let g = gcd(&num, &den);
        if g.as_constant().is_none() {
            num = num.div_exact(&g).unwrap_or(num);
            den = den.div_exact(&g).unwrap_or(den);
        }
        let (unit, den) = den.normalized();
        let num = num.scale(&unit.recip().unwrap_or(Rational::ONE));
        HalfAngleFn { num, den, circle }
    }

    /// The value at angles `q` (radians) and parameter values `params`, in floating point.
    pub fn eval(&self, q: &[f64], params: &[f64]) -> f64 {
        let mut vals: Vec<f64> = q.iter().map(|x| (x / 2.0).tan()).collect();
        vals.extend_from_slice(params);
        let mut circ = 1.0;
        for (i, &c) in self.circle.iter().enumerate() {
            circ *= (1.0 + vals[i] * vals[i]).powi(c);
        }
        self.num.eval(&vals) / (self.den.eval(&vals) * circ)
    }
}

/// A polynomial read as a form homogeneous of degree `degrees[i]` in
/// `(sin(qᵢ/2), cos(qᵢ/2))` for each angle variable `i` (see the module documentation).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Form {
    /// The dehomogenised polynomial (`cos(qᵢ/2) = 1`, `sin(qᵢ/2) = tᵢ`).
    pub poly: Poly,
    /// The homogeneous degree per angle variable (at least the degree of `poly` in it).
    pub degrees: Vec<u32>,
}

impl Form {
    /// The form of smallest degrees for a polynomial.
    pub fn of(poly: Poly, n_angles: usize) -> Form {
        let degrees = (0..n_angles).map(|i| poly.degree_in(i as u32)).collect();
        Form { poly, degrees }
    }

    /// How many factors `cos(q_var/2)` the form has (its zero order at `q_var = π`).
    pub fn order_at_pi(&self, var: u32) -> u32 {
        self.degrees[var as usize].saturating_sub(self.poly.degree_in(var))
    }

    /// `∂/∂ sin(q_var/2)` of the homogeneous form, as a form (degree one less in `var`).
    pub fn d_sin(&self, var: u32) -> Form {
        let mut degrees = self.degrees.clone();
        degrees[var as usize] = degrees[var as usize].saturating_sub(1);
        Form { poly: self.poly.derivative(var), degrees }
    }

    /// `∂/∂ cos(q_var/2)` of the homogeneous form: dehomogenised, `e·p − t·∂p/∂t`.
    pub fn d_cos(&self, var: u32) -> Form {
        let e = self.degrees[var as usize];
        let mut degrees = self.degrees.clone();
        degrees[var as usize] = e.saturating_sub(1);
        let t = Poly::var(var);
        let poly =
            self.poly.scale(&Rational::int(i64::from(e))).sub(&t.mul(&self.poly.derivative(var)));
        Form { poly, degrees }
    }

    /// The value at angles `q` (radians): `Π cos(qᵢ/2)^degreesᵢ · poly(tan(q/2), params)`,
    /// finite at `qᵢ = π` too.
    pub fn eval(&self, q: &[f64], params: &[f64]) -> f64 {
        // Evaluate term by term in sines and cosines of half angles, which has no pole.
        let half: Vec<(f64, f64)> = q.iter().map(|x| ((x / 2.0).sin(), (x / 2.0).cos())).collect();
        let n = self.degrees.len();
        self.poly
            .terms()
            .iter()
            .map(|(m, c)| {
                let mut v = c.to_f64();
                for (i, (&(sin, cos), &e)) in half.iter().zip(&self.degrees).enumerate() {
                    let a = m.exponent(i as u32);
                    v *= sin.powi(a) * cos.powi(e as i32 - a);
                }
                for &(var, e) in m.pairs() {
                    if var as usize >= n {
                        v *= params.get(var as usize - n).copied().unwrap_or(f64::NAN).powi(e);
                    }
                }
                v
            })
            .sum()
    }

    /// A readable trigonometric expression with the same zeros on the real torus (up to a
    /// constant factor): in full angles `cos qᵢ`, `sin qᵢ` where the degree in `qᵢ` is even, in
    /// half angles otherwise; angle sums are contracted when that is shorter.
    pub fn trig_expr(&self, graph: &mut Graph, vars: &HalfAngle) -> ExprId {
        self.trig_expr_scaled(graph, vars).0
    }

    /// [`Form::trig_expr`] and the exact constant `c` with expression = c · form.
    pub fn trig_expr_scaled(&self, graph: &mut Graph, vars: &HalfAngle) -> (ExprId, Rational) {
        let n = self.degrees.len();
        // Variables of the trigonometric polynomial: 2i → cos (full) or sin(q/2) (half),
        // 2i + 1 → sin (full) or cos(q/2) (half); parameters after 2n.
        let full: Vec<bool> = self.degrees.iter().map(|e| e % 2 == 0).collect();
        let half = Rational::new(1, 2).unwrap_or(Rational::ONE);
        let mut acc = Poly::zero();
        for (m, c) in self.poly.terms() {
            let mut t = Poly::constant(c.clone());
            for (i, (&e, &is_full)) in self.degrees.iter().zip(&full).enumerate() {
                let a = m.exponent(i as u32).max(0) as u32;
                let (x, y) = (Poly::var(2 * i as u32), Poly::var(2 * i as u32 + 1));
                let basis = if is_full {
                    // σ² = (1 − C)/2, γ² = (1 + C)/2, σγ = S/2.
                    let one_minus = Poly::one().sub(&x).scale(&half);
                    let one_plus = Poly::one().add(&x).scale(&half);
                    if a % 2 == 0 {
                        one_minus.pow(a / 2).mul(&one_plus.pow((e - a) / 2))
                    } else {
                        y.scale(&half)
                            .mul(&one_minus.pow((a - 1) / 2))
                            .mul(&one_plus.pow((e - a - 1) / 2))
                    }
                } else {
                    x.pow(a).mul(&y.pow(e - a))
                };
                t = t.mul(&basis);
            }
            for &(v, e) in m.pairs() {
                if v as usize >= n {
                    t = t.mul(&Poly::term(
                        Monomial::var(2 * n as u32 + (v - n as u32), e),
                        Rational::ONE,
                    ));
                }
            }
            acc = acc.add(&t);
        }
        // Full angles: reduce sin² = 1 − cos² so that each sin appears at most once.
        let mut reduced = Poly::zero();
        for (m, c) in acc.terms() {
            let mut t = Poly::constant(c.clone());
            for &(v, e) in m.pairs() {
                let i = (v / 2) as usize;
                let is_full_sin = i < n && full[i] && v % 2 == 1;
                if is_full_sin && e >= 2 {
                    let cos = Poly::var(v - 1);
                    let one_minus_c2 = Poly::one().sub(&cos.pow(2));
                    t = t.mul(&one_minus_c2.pow(e as u32 / 2)).mul(&Poly::var(v).pow(e as u32 % 2));
                } else {
                    t = t.mul(&Poly::term(Monomial::var(v, e), Rational::ONE));
                }
            }
            reduced = reduced.add(&t);
        }
        // Normalise: coprime integers, the constant term (or else the lowest term) positive.
        let (unit, mut prim) = reduced.normalized();
        let mut scale = unit.recip().unwrap_or(Rational::ONE);
        let lowest_negative = prim.terms().last().is_some_and(|(_, c)| c.is_negative());
        if lowest_negative {
            prim = prim.neg();
            scale = scale.neg();
        }
        let direct = trig_poly_expr(graph, vars, &prim, &full);
        // A contracted form (angle sums) when it prints shorter, with a positive coefficient.
        let chosen = match crate::simplify::display_with_limit(graph, direct, 2_000) {
            Ok(d)
                if crate::print::unicode(graph, d).chars().count()
                    < crate::print::unicode(graph, direct).chars().count() =>
            {
                d
            }
            _ => direct,
        };
        if graph.split_coefficient(chosen).0.is_negative() {
            (graph.neg(chosen), scale.neg())
        } else {
            (chosen, scale)
        }
    }
}

/// The expression of a polynomial in the trig variables of [`Form::trig_expr`].
fn trig_poly_expr(graph: &mut Graph, vars: &HalfAngle, p: &Poly, full: &[bool]) -> ExprId {
    let n = full.len();
    let half = Rational::new(1, 2).unwrap_or(Rational::ONE);
    let mut terms = Vec::with_capacity(p.len());
    for (m, c) in p.terms() {
        let mut factors = vec![graph.constant(c.clone())];
        for &(v, e) in m.pairs() {
            let base = if (v as usize) < 2 * n {
                let i = (v / 2) as usize;
                let q = graph.sym(vars.angles[i]);
                let angle = if full[i] { q } else { graph.scale_by(half.clone(), q) };
                match (full[i], v % 2) {
                    (true, 0) | (false, 1) => graph.cos(angle),
                    _ => graph.sin(angle),
                }
            } else {
                match vars.symbol_of(n as u32 + (v - 2 * n as u32)) {
                    Some(s) => graph.sym(s),
                    None => graph.int(1),
                }
            };
            factors.push(graph.pow(base, e).unwrap_or(base));
        }
        terms.push(graph.mul(&factors));
    }
    graph.add(&terms)
}

/// A linear relation `q_target = Σ kᵢ qᵢ + c·π` between angles, with integer `kᵢ`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Relation {
    /// The angle variable that is eliminated.
    pub target: u32,
    /// `(variable, kᵢ)` for the other angles, `kᵢ ≠ 0`.
    pub coeffs: Vec<(u32, i64)>,
    /// `c`, the multiple of π.
    pub pi: Rational,
}

impl Relation {
    /// `e^{i q_target/2}` up to a positive factor, as `(re, im)` of
    /// `i^c · Π (1 + i·sgn(kᵢ)·tᵢ)^|kᵢ|`; `None` when `c` is not an integer (a quarter-turn
    /// shift of the half angle is not rational in the tangents).
    fn half_angle_phasor(&self) -> Option<(Poly, Poly)> {
        let c = self.pi.to_i64()?;
        let (mut re, mut im) = (Poly::one(), Poly::zero());
        for &(v, k) in &self.coeffs {
            let s = Rational::int(k.signum());
            for _ in 0..k.unsigned_abs() {
                // (re + i im)(1 + i s t) = (re − s t im) + i (im + s t re)
                let st = Poly::var(v).scale(&s);
                let re2 = re.sub(&st.mul(&im));
                let im2 = im.add(&st.mul(&re));
                (re, im) = (re2, im2);
            }
        }
        for _ in 0..c.rem_euclid(4) {
            (re, im) = (im.neg(), re);
        }
        Some((re, im))
    }

    /// The form restricted to the relation: `sin(q_target/2)`, `cos(q_target/2)` replaced by
    /// their expressions in the other half angles. `None` when the relation's π multiple is
    /// not an integer.
    pub fn restrict(&self, form: &Form) -> Option<Form> {
        let (re, im) = self.half_angle_phasor()?;
        let j = self.target;
        let e = form.degrees[j as usize];
        let mut poly = Poly::zero();
        let im_pows: Vec<Poly> = (0..=e).map(|k| im.pow(k)).collect();
        let re_pows: Vec<Poly> = (0..=e).map(|k| re.pow(k)).collect();
        for (m, c) in form.poly.terms() {
            let a = m.exponent(j).max(0) as u32;
            let rest = Poly::term(m.without(j), c.clone());
            poly = poly.add(&rest.mul(&im_pows[a as usize]).mul(&re_pows[(e - a) as usize]));
        }
        let mut degrees = form.degrees.clone();
        degrees[j as usize] = 0;
        for &(v, k) in &self.coeffs {
            degrees[v as usize] += e * k.unsigned_abs() as u32;
        }
        Some(Form { poly, degrees })
    }

    /// The angles of a point on the relation: `q[target]` from the others.
    pub fn complete(&self, q: &mut [f64]) {
        let mut value = self.pi.to_f64() * std::f64::consts::PI;
        for &(v, k) in &self.coeffs {
            value += k as f64 * q[v as usize];
        }
        q[self.target as usize] = value;
    }
}

/// The argument `id` as `Σ coeff·angle + pi·π + constant`, or why it is not linear.
fn linear_form(graph: &Graph, vars: &HalfAngle, id: ExprId) -> Result<Linear, RationalError> {
    let unsupported = || {
        RationalError::Unsupported(format!(
            "the argument {} of sin/cos is not an integer combination of joint angles",
            crate::print::plain(graph, id)
        ))
    };
    Ok(match graph.node(id) {
        Node::Const(c) => Linear { constant: c.clone(), ..Linear::default() },
        Node::Sym(s) if *s == SymbolId::PI => Linear { pi: Rational::ONE, ..Linear::default() },
        Node::Sym(s) => match vars.angle_var(*s) {
            Some(v) => Linear { angles: vec![(v, Rational::ONE)], ..Linear::default() },
            None => return Err(unsupported()),
        },
        Node::Add(terms) => {
            let mut acc = Linear::default();
            for t in terms.iter() {
                acc = acc.add(linear_form(graph, vars, *t)?);
            }
            acc
        }
        Node::Mul(factors) => match (graph.node(factors[0]), factors.len()) {
            (Node::Const(k), 2) => linear_form(graph, vars, factors[1])?.scale(k),
            _ => return Err(unsupported()),
        },
        _ => return Err(unsupported()),
    })
}

impl Relation {
    /// The relation `q_target = value` when `value` is an integer combination of the other
    /// angles plus a multiple of π; `None` otherwise.
    pub fn from_expr(
        graph: &Graph,
        vars: &HalfAngle,
        target: u32,
        value: ExprId,
    ) -> Option<Relation> {
        let lin = linear_form(graph, vars, value).ok()?;
        if !lin.constant.is_zero() {
            return None;
        }
        let mut coeffs = Vec::new();
        for (v, k) in lin.angles {
            if v == target {
                return None;
            }
            coeffs.push((v, k.to_i64()?));
        }
        coeffs.sort_unstable();
        Some(Relation { target, coeffs, pi: lin.pi })
    }
}

/// Converts expressions of a graph to [`HalfAngleFn`]s, sharing the variables and a memo.
pub struct Converter<'g> {
    graph: &'g Graph,
    /// The variables; parameters are appended as they are met.
    pub vars: HalfAngle,
    memo: FxHashMap<ExprId, HalfAngleFn>,
    term_limit: usize,
}

/// An argument of `sin`/`cos`: `Σ coeff·angle + pi·π + constant`.
#[derive(Clone, Debug)]
struct Linear {
    angles: Vec<(u32, Rational)>,
    pi: Rational,
    constant: Rational,
}

impl Default for Linear {
    fn default() -> Linear {
        Linear { angles: Vec::new(), pi: Rational::ZERO, constant: Rational::ZERO }
    }
}

impl Linear {
    fn add(mut self, other: Linear) -> Linear {
        for (v, c) in other.angles {
            match self.angles.iter_mut().find(|(w, _)| *w == v) {
                Some(entry) => entry.1 = entry.1.add(&c),
                None => self.angles.push((v, c)),
            }
        }
        self.angles.retain(|(_, c)| !c.is_zero());
        self.pi = self.pi.add(&other.pi);
        self.constant = self.constant.add(&other.constant);
        self
    }
    fn scale(mut self, k: &Rational) -> Linear {
        for entry in self.angles.iter_mut() {
            entry.1 = entry.1.mul(k);
        }
        self.pi = self.pi.mul(k);
        self.constant = self.constant.mul(k);
        self
    }
}

impl<'g> Converter<'g> {
    /// A converter for expressions in the angles `angles` (other symbols are parameters).
    pub fn new(graph: &'g Graph, angles: &[SymbolId], term_limit: usize) -> Converter<'g> {
        Converter { graph, vars: HalfAngle::new(angles), memo: FxHashMap::default(), term_limit }
    }

    fn n(&self) -> usize {
        self.vars.n_angles()
    }

    /// The half-angle form of `root` (not reduced; see [`HalfAngleFn::lowest_terms`]).
    pub fn convert(&mut self, root: ExprId) -> Result<HalfAngleFn, RationalError> {
        if let Some(v) = self.memo.get(&root) {
            return Ok(v.clone());
        }
        // The nodes in value position: do not descend into trigonometric arguments.
        let mut order = Vec::new();
        let mut stack = vec![root];
        let mut seen: rustc_hash::FxHashSet<ExprId> = rustc_hash::FxHashSet::default();
        while let Some(id) = stack.pop() {
            if self.memo.contains_key(&id) || !seen.insert(id) {
                continue;
            }
            order.push(id);
            match self.graph.node(id) {
                Node::Func(Func::Sin | Func::Cos, _) => {}
                n => stack.extend(n.children()),
            }
        }
        order.sort_unstable();
        for id in order {
            let v = self.node_value(id)?;
            let size = v.num.len() + v.den.len();
            if size > self.term_limit {
                return Err(RationalError::TooLarge { terms: size, limit: self.term_limit });
            }
            self.memo.insert(id, v);
        }
        self.memo.get(&root).cloned().ok_or(RationalError::DivisionByZero)
    }

    fn node_value(&mut self, id: ExprId) -> Result<HalfAngleFn, RationalError> {
        let n = self.n();
        Ok(match self.graph.node(id).clone() {
            Node::Const(c) => HalfAngleFn::constant(c, n),
            Node::Sym(s) => {
                if s == SymbolId::PI {
                    return Err(RationalError::Unsupported("π outside sin/cos".into()));
                }
                if self.vars.angle_var(s).is_some() {
                    return Err(RationalError::NotTrigonometric(self.graph.symbol_name(s).into()));
                }
                let v = self.vars.param_var(s);
                HalfAngleFn::poly(Poly::var(v), n)
            }
            Node::Add(terms) => {
                let mut acc = HalfAngleFn::constant(Rational::ZERO, n);
                for t in terms.iter() {
                    acc = acc.add(&self.memo[t]);
                }
                acc
            }
            Node::Mul(factors) => {
                let mut acc = HalfAngleFn::constant(Rational::ONE, n);
                for f in factors.iter() {
                    acc = acc.mul(&self.memo[f]);
                }
                acc
            }
            Node::Pow(base, e) => self.memo[&base].pow(e).ok_or(RationalError::DivisionByZero)?,
            Node::Func(f @ (Func::Sin | Func::Cos), arg) => {
                let lin = linear_form(self.graph, &self.vars, arg)?;
                let (c, s) = self.cis(&lin)?;
                if f == Func::Sin {
                    s
                } else {
                    c
                }
            }
            Node::Func(f, _) => {
                return Err(RationalError::Unsupported(format!("the function {}", f.name())))
            }
        })
    }

    /// `(cos A, sin A)` for a linear argument: `e^{ikq} = (1 + it)^{2k} / (1+t²)^k`.
    fn cis(&mut self, lin: &Linear) -> Result<(HalfAngleFn, HalfAngleFn), RationalError> {
        let n = self.n();
        if !lin.constant.is_zero() {
            return Err(RationalError::Unsupported(format!(
                "sin/cos of an argument with the constant {} (only multiples of π/2 are exact)",
                lin.constant
            )));
        }
        let quarter = lin.pi.mul(&Rational::int(2));
        let Some(quarter) = quarter.to_i64() else {
            return Err(RationalError::Unsupported(format!(
                "sin/cos of a multiple {}π that is not a multiple of π/2",
                lin.pi
            )));
        };
        let (mut re, mut im) = (Poly::one(), Poly::zero());
        let mut circle = vec![0i32; n];
        for (v, k) in &lin.angles {
            let Some(k) = k.to_i64() else {
                return Err(RationalError::Unsupported(format!(
                    "a non-integer multiple {k} of an angle inside sin/cos"
                )));
            };
            let s = Rational::int(k.signum());
            let t = Poly::var(*v).scale(&s);
            for _ in 0..2 * k.unsigned_abs() {
                let re2 = re.sub(&t.mul(&im));
                let im2 = im.add(&t.mul(&re));
                (re, im) = (re2, im2);
            }
            circle[*v as usize] += k.unsigned_abs() as i32;
            if re.len() + im.len() > self.term_limit {
                return Err(RationalError::TooLarge {
                    terms: re.len() + im.len(),
                    limit: self.term_limit,
                });
            }
        }
        for _ in 0..quarter.rem_euclid(4) {
            (re, im) = (im.neg(), re);
        }
        let mk = |p: Poly| HalfAngleFn { num: p, den: Poly::one(), circle: circle.clone() };
        Ok((mk(re), mk(im)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::parse;

    fn convert(text: &str) -> (Graph, HalfAngleFn, HalfAngle) {
        let mut g = Graph::new();
        let e = parse(&mut g, text).unwrap();
        let angles: Vec<SymbolId> = ["q1", "q2", "q3"].iter().map(|n| g.symbol_id(n)).collect();
        let mut c = Converter::new(&g, &angles, 100_000);
        let v = c.convert(e).unwrap();
        let vars = c.vars.clone();
        (g, v, vars)
    }

    #[test]
    fn half_angle_values_agree_numerically() {
        let text = "r1*sin(q2)^2*cos(q3 - 2*q2) + cos(q1 + pi/2)/(2 + cos(q2))";
        let (g, v, vars) = convert(text);
        let q: [f64; 3] = [0.3, -1.1, 2.0];
        let r1 = 0.7;
        let direct = r1 * q[1].sin().powi(2) * (q[2] - 2.0 * q[1]).cos()
            + (q[0] + std::f64::consts::FRAC_PI_2).cos() / (2.0 + q[1].cos());
        assert_eq!(vars.params.len(), 1);
        assert!((v.eval(&q, &[r1]) - direct).abs() < 1e-12);
        let low = v.lowest_terms();
        assert!((low.eval(&q, &[r1]) - direct).abs() < 1e-12);
        let _ = g;
    }

    #[test]
    fn lowest_terms_cancel_and_track_the_point_at_pi() {
        // sin(2q)/sin(q) = 2 cos q: the circle factors cancel, no pole at q = π.
        let (_, v, _) = convert("sin(2*q2)/sin(q2)");
        let low = v.lowest_terms();
        assert_eq!(low.den, Poly::one());
        assert_eq!(low.order_at_pi(1), 0);
        // 1/(1 + cos q) = (1 + t²)/2: a double pole at q = π.
        let (_, v, _) = convert("1/(1 + cos(q2))");
        assert_eq!(v.lowest_terms().order_at_pi(1), 2);
        // sin q = 2t/(1+t²) vanishes once at π.
        let (_, v, _) = convert("sin(q2)");
        assert_eq!(v.lowest_terms().order_at_pi(1), -1);
    }

    #[test]
    fn unsupported_input_is_reported() {
        let mut g = Graph::new();
        let angles = vec![g.symbol_id("q1")];
        for (text, needle) in [
            ("q1^2", "outside sin/cos"),
            ("sqrt(sin(q1))", "sqrt"),
            ("sin(q1/2)", "non-integer"),
            ("sin(q1*q1)", "not an integer combination"),
            ("sin(1)", "constant"),
        ] {
            let e = parse(&mut g, text).unwrap();
            let err = Converter::new(&g, &angles, 1000).convert(e).unwrap_err();
            assert!(err.to_string().contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn forms_print_in_trig_form_and_restrict() {
        let (mut g, _, vars) = convert("sin(q1)");
        let t2 = Poly::var(1);
        let t3 = Poly::var(2);
        let three = Poly::constant(Rational::int(3));
        // t² − 3 is 1 + 2 cos q2 (up to sign), t2 − t3 is sin((q2 − q3)/2).
        let f = Form::of(t2.pow(2).sub(&three), 3);
        let e = f.trig_expr(&mut g, &vars);
        assert_eq!(crate::print::unicode(&g, e), "1 + 2 cos q2");
        let f = Form::of(t2.sub(&t3), 3);
        let e = f.trig_expr(&mut g, &vars);
        let text = crate::print::unicode(&g, e);
        assert!(text.starts_with("sin(") && text.contains("q2") && text.contains("q3"), "{text}");
        // Restricting t2 − t3 to q3 = q2 gives zero; t2 + t3 gives 2 t2 with a zero at π.
        let rel = Relation { target: 2, coeffs: vec![(1, 1)], pi: Rational::ZERO };
        assert!(rel.restrict(&f).unwrap().poly.is_zero());
        let plus = rel.restrict(&Form::of(t2.add(&t3), 3)).unwrap();
        assert_eq!(plus.poly, t2.scale(&Rational::int(2)));
        assert_eq!(plus.order_at_pi(1), 1);
        // Forms evaluate finitely at π.
        let q = [0.0, std::f64::consts::PI, 0.5];
        assert!((Form::of(t2.clone(), 3).eval(&q, &[]) - 1.0).abs() < 1e-15);
    }
}
