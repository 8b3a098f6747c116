//! Exact rational numbers, the only kind of constant the symbolic core knows.
//!
//! Link lengths from a spec file, coefficients of derived polynomials and the exponents of the
//! canonical form are all exact: a decimal such as `0.8` becomes exactly 4/5, and floats appear
//! only when an expression is evaluated or emitted. Most numbers that occur are small, so a
//! [`Rational`] is a pair of `i64` until an operation overflows, when it moves to big integers;
//! every result is normalised (lowest terms, positive denominator, small whenever it fits), so
//! that equal numbers are equal as values and hash alike, which hash-consing relies on.

use std::cmp::Ordering;
use std::fmt;

use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// An exact rational number in lowest terms with a positive denominator.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Rational(Repr);

/// Invariant: `Small(n, d)` has `d > 0` and `gcd(n, d) = 1`; `Big` holds only values that do
/// not fit `Small`.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Repr {
    Small(i64, i64),
    Big(Box<BigRational>),
}

/// Why a decimal literal could not be read as a [`Rational`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum NumberError {
    /// The text is not of the form `digits[.digits][e[+-]digits]`.
    #[error("malformed number '{0}'")]
    Malformed(String),
    /// The decimal exponent is too large to represent exactly.
    #[error("exponent of '{0}' is out of range")]
    ExponentRange(String),
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational(Repr::Small(0, 1));
    /// One.
    pub const ONE: Rational = Rational(Repr::Small(1, 1));

    /// The integer `n`.
    pub const fn int(n: i64) -> Rational {
        Rational(Repr::Small(n, 1))
    }

    /// `num / den`, reduced; `None` when `den` is zero.
    pub fn new(num: i64, den: i64) -> Option<Rational> {
        if den == 0 {
            return None;
        }
        Some(Self::from_i128(num as i128, den as i128))
    }

    fn from_i128(num: i128, den: i128) -> Rational {
        debug_assert!(den != 0);
        let g = num.gcd(&den);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Rational(Repr::Small(n, d)),
            _ => Self::from_big(BigRational::new(BigInt::from(n), BigInt::from(d))),
        }
    }

    fn from_big(r: BigRational) -> Rational {
        // BigRational keeps itself reduced with a positive denominator.
        match (r.numer().to_i64(), r.denom().to_i64()) {
            (Some(n), Some(d)) => Rational(Repr::Small(n, d)),
            _ => Rational(Repr::Big(Box::new(r))),
        }
    }

    fn to_big(&self) -> BigRational {
        match &self.0 {
            Repr::Small(n, d) => BigRational::new_raw(BigInt::from(*n), BigInt::from(*d)),
            Repr::Big(b) => (**b).clone(),
        }
    }

    /// The numerator, as a big integer.
    pub fn numer(&self) -> BigInt {
        match &self.0 {
            Repr::Small(n, _) => BigInt::from(*n),
            Repr::Big(b) => b.numer().clone(),
        }
    }

    /// The (positive) denominator, as a big integer.
    pub fn denom(&self) -> BigInt {
        match &self.0 {
            Repr::Small(_, d) => BigInt::from(*d),
            Repr::Big(b) => b.denom().clone(),
        }
    }

    /// The size of the number: the bits of its numerator and denominator together, less 2, so
    /// that 0 and ±1 count 0, 2 and ½ count 1. Cheap (no allocation).
    pub fn bits(&self) -> u64 {
        let total = match &self.0 {
            Repr::Small(n, d) => {
                u64::from(64 - n.unsigned_abs().leading_zeros())
                    + u64::from(64 - d.unsigned_abs().leading_zeros())
            }
            Repr::Big(b) => b.numer().bits() + b.denom().bits(),
        };
        total.saturating_sub(2)
    }

    /// The number `n / d` built from big integers; `None` when `d` is zero.
    pub fn from_bigints(n: BigInt, d: BigInt) -> Option<Rational> {
        if d.is_zero() {
            return None;
        }
        Some(Self::from_big(BigRational::new(n, d)))
    }

    /// Whether this is zero.
    pub fn is_zero(&self) -> bool {
        matches!(self.0, Repr::Small(0, _))
    }

    /// Whether this is one.
    pub fn is_one(&self) -> bool {
        matches!(self.0, Repr::Small(1, 1))
    }

    /// Whether this is an integer.
    pub fn is_integer(&self) -> bool {
        matches!(self.0, Repr::Small(_, 1)) || matches!(&self.0, Repr::Big(b) if b.denom().is_one())
    }

    /// Whether this is negative.
    pub fn is_negative(&self) -> bool {
        match &self.0 {
            Repr::Small(n, _) => *n < 0,
            Repr::Big(b) => b.is_negative(),
        }
    }

    /// The value as an `i64` if it is an integer that fits.
    pub fn to_i64(&self) -> Option<i64> {
        match self.0 {
            Repr::Small(n, 1) => Some(n),
            _ => None,
        }
    }

    /// The nearest `f64` (for evaluation and emission only).
    pub fn to_f64(&self) -> f64 {
        match &self.0 {
            Repr::Small(n, d) => {
                // Exact when both fit in 53 bits, which is the common case.
                if n.unsigned_abs() < (1 << 53) && *d < (1 << 53) {
                    *n as f64 / *d as f64
                } else {
                    self.to_big().to_f64().unwrap_or(f64::NAN)
                }
            }
            Repr::Big(b) => b.to_f64().unwrap_or(f64::NAN),
        }
    }

    /// The sum `self + other`.
    pub fn add(&self, other: &Rational) -> Rational {
        if let (Repr::Small(a, b), Repr::Small(c, d)) = (&self.0, &other.0) {
            let (a, b, c, d) = (*a as i128, *b as i128, *c as i128, *d as i128);
            if let (Some(x), Some(y), Some(den)) =
                (a.checked_mul(d), c.checked_mul(b), b.checked_mul(d))
            {
                if let Some(num) = x.checked_add(y) {
                    return Self::from_i128(num, den);
                }
            }
        }
        Self::from_big(self.to_big() + other.to_big())
    }

    /// The difference `self - other`.
    pub fn sub(&self, other: &Rational) -> Rational {
        self.add(&other.neg())
    }

    /// The product `self · other`.
    pub fn mul(&self, other: &Rational) -> Rational {
        if let (Repr::Small(a, b), Repr::Small(c, d)) = (&self.0, &other.0) {
            let (a, b, c, d) = (*a as i128, *b as i128, *c as i128, *d as i128);
            if let (Some(num), Some(den)) = (a.checked_mul(c), b.checked_mul(d)) {
                return Self::from_i128(num, den);
            }
        }
        Self::from_big(self.to_big() * other.to_big())
    }

    /// The quotient `self / other`; `None` when `other` is zero.
    pub fn div(&self, other: &Rational) -> Option<Rational> {
        Some(self.mul(&other.recip()?))
    }

    /// `1 / self`; `None` for zero.
    pub fn recip(&self) -> Option<Rational> {
        match &self.0 {
            Repr::Small(0, _) => None,
            Repr::Small(n, d) => Some(Self::from_i128(*d as i128, *n as i128)),
            Repr::Big(b) => Some(Self::from_big(b.recip())),
        }
    }

    /// `-self`.
    pub fn neg(&self) -> Rational {
        match &self.0 {
            Repr::Small(n, d) if *n != i64::MIN => Rational(Repr::Small(-n, *d)),
            _ => Self::from_big(-self.to_big()),
        }
    }

    /// `|self|`.
    pub fn abs(&self) -> Rational {
        if self.is_negative() {
            self.neg()
        } else {
            self.clone()
        }
    }

    /// `self^exp`; `None` for a negative power of zero.
    pub fn pow(&self, exp: i32) -> Option<Rational> {
        if exp < 0 {
            return self.recip()?.pow(exp.checked_neg()?);
        }
        let mut result = Rational::ONE;
        let mut base = self.clone();
        let mut e = exp as u32;
        while e > 0 {
            if e & 1 == 1 {
                result = result.mul(&base);
            }
            e >>= 1;
            if e > 0 {
                base = base.mul(&base);
            }
        }
        Some(result)
    }

    /// The exact square root if this is the square of a rational.
    pub fn sqrt_exact(&self) -> Option<Rational> {
        if self.is_negative() {
            return None;
        }
        let (n, d) = (self.numer(), self.denom());
        let (rn, rd) = (n.sqrt(), d.sqrt());
        if &rn * &rn == n && &rd * &rd == d {
            Rational::from_bigints(rn, rd)
        } else {
            None
        }
    }

    /// The greatest common divisor of two rationals: `gcd(numerators) / lcm(denominators)`,
    /// non-negative. It divides both exactly (the content of a polynomial uses it).
    pub fn gcd(&self, other: &Rational) -> Rational {
        if self.is_zero() {
            return other.abs();
        }
        if other.is_zero() {
            return self.abs();
        }
        let n = self.numer().gcd(&other.numer());
        let d = self.denom().lcm(&other.denom());
        Rational::from_bigints(n, d).unwrap_or(Rational::ONE)
    }

    /// Reads a decimal literal exactly: `12`, `0.8`, `.5`, `1e-3`, `2.5E+2`.
    pub fn parse_decimal(text: &str) -> Result<Rational, NumberError> {
        let malformed = || NumberError::Malformed(text.to_owned());
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(pos) => (&text[..pos], Some(&text[pos + 1..])),
            None => (text, None),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(pos) => (&mantissa[..pos], &mantissa[pos + 1..]),
            None => (mantissa, ""),
        };
        let digits_ok = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
        if (int_part.is_empty() && frac_part.is_empty())
            || !digits_ok(int_part)
            || !digits_ok(frac_part)
        {
            return Err(malformed());
        }
        let mut exp10: i64 = -(frac_part.len() as i64);
        if let Some(e) = exponent {
            let (sign, digits) = match e.as_bytes().first() {
                Some(b'+') => (1, &e[1..]),
                Some(b'-') => (-1, &e[1..]),
                _ => (1, e),
            };
            if digits.is_empty() || !digits_ok(digits) {
                return Err(malformed());
            }
            let value: i64 =
                digits.parse().map_err(|_| NumberError::ExponentRange(text.to_owned()))?;
            exp10 += sign * value;
        }
        if exp10.abs() > 4096 {
            return Err(NumberError::ExponentRange(text.to_owned()));
        }
        let all_digits = format!("{int_part}{frac_part}");
        let mantissa = all_digits.parse::<BigInt>().unwrap_or_default();
        let scale = BigInt::from(10).pow(exp10.unsigned_abs() as u32);
        let value = if exp10 >= 0 {
            Rational::from_bigints(mantissa * scale, BigInt::one())
        } else {
            Rational::from_bigints(mantissa, scale)
        };
        value.ok_or_else(malformed)
    }

    /// The decimal number that a float prints as (its shortest round-trip representation):
    /// `0.36_f64` becomes exactly 9/25, which is what a person who wrote `0.36` meant.
    /// `None` for NaN or an infinity.
    pub fn from_f64_decimal(value: f64) -> Option<Rational> {
        if !value.is_finite() {
            return None;
        }
        let text = format!("{:e}", value.abs());
        let r = Rational::parse_decimal(&text).ok()?;
        Some(if value < 0.0 { r.neg() } else { r })
    }

    /// The nearest rational with a power-of-two denominator to a finite float, exactly.
    /// `None` for NaN or an infinity.
    pub fn from_f64(value: f64) -> Option<Rational> {
        let r = BigRational::from_float(value)?;
        Some(Self::from_big(r))
    }
}

impl Ord for Rational {
    fn cmp(&self, other: &Rational) -> Ordering {
        match (&self.0, &other.0) {
            (Repr::Small(a, b), Repr::Small(c, d)) => {
                ((*a as i128) * (*d as i128)).cmp(&((*c as i128) * (*b as i128)))
            }
            _ => self.to_big().cmp(&other.to_big()),
        }
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Rational) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for Rational {
    /// `-3`, `4/5`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Repr::Small(n, 1) => write!(f, "{n}"),
            Repr::Small(n, d) => write!(f, "{n}/{d}"),
            Repr::Big(b) if b.denom().is_one() => write!(f, "{}", b.numer()),
            Repr::Big(b) => write!(f, "{}/{}", b.numer(), b.denom()),
        }
    }
}

impl fmt::Debug for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl From<i64> for Rational {
    fn from(n: i64) -> Rational {
        Rational::int(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_count_numerator_and_denominator() {
        assert_eq!(Rational::ZERO.bits(), 0);
        assert_eq!(Rational::ONE.bits(), 0);
        assert_eq!(Rational::int(-1).bits(), 0);
        assert_eq!(Rational::int(2).bits(), 1);
        assert_eq!(Rational::new(1, 3).unwrap().bits(), 1);
        assert_eq!(Rational::new(-5, 3).unwrap().bits(), 3);
        let big = Rational::int(3).pow(100).unwrap().div(&Rational::int(7)).unwrap();
        assert_eq!(big.bits(), big.numer().bits() + big.denom().bits() - 2);
        assert_eq!(Rational::int(i64::MIN).bits(), 64 + 1 - 2);
    }

    #[test]
    fn decimals_are_exact() {
        assert_eq!(Rational::parse_decimal("0.8").unwrap(), Rational::new(4, 5).unwrap());
        assert_eq!(Rational::parse_decimal("1e-3").unwrap(), Rational::new(1, 1000).unwrap());
        assert_eq!(Rational::parse_decimal("2.5E+2").unwrap(), Rational::int(250));
        assert_eq!(Rational::parse_decimal(".5").unwrap(), Rational::new(1, 2).unwrap());
        assert!(Rational::parse_decimal(".").is_err());
        assert!(Rational::parse_decimal("1e").is_err());
        assert!(Rational::parse_decimal("1e99999999999999999999").is_err());
    }

    #[test]
    fn floats_read_as_the_decimals_they_print_as() {
        assert_eq!(Rational::from_f64_decimal(0.36), Rational::new(9, 25));
        assert_eq!(Rational::from_f64_decimal(-2.96), Rational::new(-74, 25));
        assert_eq!(Rational::from_f64_decimal(1e-20), Rational::parse_decimal("1e-20").ok());
        assert_eq!(Rational::from_f64_decimal(f64::NAN), None);
        assert_ne!(Rational::from_f64(0.36), Rational::new(9, 25), "binary value differs");
    }

    #[test]
    fn overflow_moves_to_big_and_back() {
        let big = Rational::int(i64::MAX).mul(&Rational::int(i64::MAX));
        assert!(matches!(big.0, Repr::Big(_)));
        let back = big.div(&Rational::int(i64::MAX)).unwrap();
        assert_eq!(back, Rational::int(i64::MAX));
        assert!(matches!(back.0, Repr::Small(..)));
        // i64::MIN has no small negation.
        assert_eq!(Rational::int(i64::MIN).neg().neg(), Rational::int(i64::MIN));
    }

    #[test]
    fn arithmetic_agrees_with_big_rationals() {
        let values = [(3, 7), (-5, 12), (i64::MAX, 3), (1, i64::MAX), (-9, 4)];
        for &(a, b) in &values {
            for &(c, d) in &values {
                let (x, y) = (Rational::new(a, b).unwrap(), Rational::new(c, d).unwrap());
                let (bx, by) = (x.to_big(), y.to_big());
                assert_eq!(x.add(&y).to_big(), &bx + &by);
                assert_eq!(x.mul(&y).to_big(), &bx * &by);
                assert_eq!(x.div(&y).unwrap().to_big(), &bx / &by);
                assert_eq!(x.cmp(&y), bx.cmp(&by));
            }
        }
    }

    #[test]
    fn gcd_divides_both() {
        let (a, b) = (Rational::new(6, 35).unwrap(), Rational::new(4, 21).unwrap());
        let g = a.gcd(&b);
        assert_eq!(g, Rational::new(2, 105).unwrap());
        assert!(a.div(&g).unwrap().is_integer() && b.div(&g).unwrap().is_integer());
        assert_eq!(Rational::new(9, 4).unwrap().sqrt_exact(), Rational::new(3, 2));
        assert_eq!(Rational::int(2).sqrt_exact(), None);
    }
}
