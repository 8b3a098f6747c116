//! Text to expressions: the syntax of objectives and of every expression a user types.
//!
//! This module owns the surface syntax (`2*sin(θ2)^2 − q3/4`) and its error messages. It is a
//! recursive-descent parser over a one-token-lookahead tokenizer that builds straight into a
//! [`Graph`] through its smart constructors, so a parsed expression is already canonical and
//! equal text gives equal ids. Numbers are exact decimals ([`Rational::parse_decimal`]), joint
//! angles `θN` and `thetaN` are normalised to the symbol `qN`, and every identifier other than
//! `pi` goes through a caller's resolver, which is how named built-in objectives and joint-range
//! checks plug in without this module knowing about robots. The parser is total: any input,
//! however malformed or deeply nested, gives an expression or a [`ParseError`] whose byte span
//! points at the offending text, never a panic.

use std::borrow::Cow;
use std::fmt;
use std::ops::Range;

use crate::diagnostic::{caret, line_column};
use crate::expr::{ExprError, ExprId, Func, Graph, Node};
use crate::number::Rational;

/// The deepest nesting of parentheses, calls and exponents accepted, which bounds the recursion
/// (and so the stack) of the parser: a level takes at most about 5 KB in a debug build and 1 KB
/// in a release build, so the limit fits a test thread's 2 MB stack.
const MAX_DEPTH: usize = 256;

/// The largest constant, in bits (numerator and denominator together), that an expression may
/// hold: `10^999999999` would otherwise exhaust memory while the graph computes it exactly,
/// and constants of tens of thousands of bits, which the parser once accepted, make every
/// later pass (printing, normal forms, the derivation) take minutes. 2048 bits is twice the
/// range of `f64` (whose largest value is below 2¹⁰²⁴), beyond any meaningful input.
const MAX_CONSTANT_BITS: u64 = 1 << 11;

/// The largest |n| of a power `x^n` of a non-constant expression. Powers such as
/// `sin(q2)^2147483647` were accepted and then made the normal form allocate tens of gigabytes,
/// `q2^-2147483648` overflowed in differentiation, and `cos(q3)^2147483647` underflows at every
/// configuration; 4096 is far beyond any objective and keeps expansions small.
const MAX_EXPONENT: u32 = 1 << 12;

/// What an identifier stands for, as decided by the resolver of [`parse_with`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Resolution {
    /// An ordinary symbol of that name (the default).
    Symbol,
    /// The identifier stands for this expression of the same graph, e.g. a named built-in
    /// objective such as `manipulability`.
    Expr(ExprId),
    /// The identifier is not allowed; the message is reported at the identifier, e.g.
    /// `joint q9 does not exist; the robot has 3 joints`.
    Reject(String),
}

/// Why a text could not be parsed, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
#[error("{kind} at column {column}")]
pub struct ParseError {
    /// What went wrong.
    pub kind: ParseErrorKind,
    /// The offending text, as byte offsets into the input (empty at the end of the input).
    pub span: Range<usize>,
    /// The 1-based column of `span.start` in characters, kept for `Display`.
    column: usize,
}

/// The kinds of [`ParseError`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// The input is empty or only whitespace.
    Empty,
    /// A character that no token starts with.
    UnexpectedChar(char),
    /// A token (its text; empty at the end of the input) where something else was expected.
    UnexpectedToken {
        /// The text of the token found, empty for the end of the input.
        found: String,
        /// What the parser expected instead.
        expected: &'static str,
    },
    /// An unclosed `(` (the span is the opening parenthesis) or a stray `)`.
    UnbalancedParen,
    /// A complete expression followed by more text (the span covers the rest).
    TrailingInput,
    /// A call of a function that does not exist.
    UnknownFunction(String),
    /// A malformed number literal, or one whose decimal exponent is out of range.
    BadNumber(String),
    /// An exponent that is not an integer or half-integer constant.
    BadExponent,
    /// An exponent, or a constant power, too large to represent.
    ExponentOverflow,
    /// A division by, or a negative power of, an exact zero (the span is the divisor).
    DivisionByZero,
    /// The resolver rejected an identifier, with this message.
    Rejected(String),
    /// A function of constants that has no finite real value (`sqrt(-1)`, `ln(0)`,
    /// `exp(1000)` overflowing), with the call as written.
    Undefined(String),
    /// A function called with the wrong number of arguments.
    WrongArity {
        /// The function's name.
        function: String,
        /// The number of arguments it takes.
        expected: usize,
        /// The number it was given.
        found: usize,
    },
    /// Nesting deeper than the parser's limit.
    TooDeep,
    /// A constant (a literal, or one that products, sums and powers fold to) of more than
    /// 2048 bits, numerator and denominator together: twice the range of `f64`.
    ConstantTooLarge,
}

impl fmt::Display for ParseErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseErrorKind::Empty => write!(f, "empty expression"),
            ParseErrorKind::UnexpectedChar(c) => write!(f, "unexpected character '{c}'"),
            ParseErrorKind::UnexpectedToken { found, expected } if found.is_empty() => {
                write!(f, "expected {expected}, found end of input")
            }
            ParseErrorKind::UnexpectedToken { found, expected } => {
                write!(f, "expected {expected}, found '{found}'")
            }
            ParseErrorKind::UnbalancedParen => write!(f, "unbalanced parenthesis"),
            ParseErrorKind::TrailingInput => write!(f, "unexpected text after the expression"),
            ParseErrorKind::UnknownFunction(name) => write!(f, "unknown function '{name}'"),
            ParseErrorKind::BadNumber(text) => write!(f, "invalid number '{text}'"),
            ParseErrorKind::BadExponent => {
                write!(f, "exponent must be an integer or half-integer constant")
            }
            ParseErrorKind::ExponentOverflow => {
                write!(f, "exponent out of range (at most ±{MAX_EXPONENT} on a non-constant base)")
            }
            ParseErrorKind::DivisionByZero => write!(f, "division by zero"),
            ParseErrorKind::Rejected(message) => write!(f, "{message}"),
            ParseErrorKind::Undefined(text) => {
                write!(f, "'{text}' has no finite real value")
            }
            ParseErrorKind::WrongArity { function, expected, found } => {
                let s = if *expected == 1 { "" } else { "s" };
                write!(f, "function '{function}' takes {expected} argument{s}, found {found}")
            }
            ParseErrorKind::ConstantTooLarge => {
                write!(f, "constant too large (more than {MAX_CONSTANT_BITS} bits)")
            }
            ParseErrorKind::TooDeep => {
                write!(f, "expression nested more than {MAX_DEPTH} levels deep")
            }
        }
    }
}

impl ParseError {
    /// Boxed, so that the parser's results and stack frames stay small.
    #[cold]
    pub(crate) fn new(kind: ParseErrorKind, span: Range<usize>, text: &str) -> Box<ParseError> {
        let column = column_of(text, span.start);
        Box::new(ParseError { kind, span, column })
    }

    /// The 1-based column, in characters, where the error starts in `text` (the parsed input),
    /// counted from the start of its line.
    pub fn column(&self, text: &str) -> usize {
        column_of(text, self.span.start)
    }

    /// The message, the input line and a caret line under the offending characters:
    ///
    /// ```text
    /// error: unknown function 'sinh' at column 5
    ///   2 * sinh(q1)
    ///       ^^^^
    /// ```
    pub fn render(&self, text: &str) -> String {
        format!("error: {self}\n{}", caret(text, self.span.clone()))
    }
}

/// The column of byte offset `at` of `text`, on its line.
fn column_of(text: &str, at: usize) -> usize {
    line_column(text, at).1
}

/// Parses `text` into `graph`, interning every identifier as a symbol.
///
/// On an error the graph may hold nodes of the partial parse; they are unreachable from any
/// result and harmless.
///
/// # Example
/// ```
/// use kinsym::{parse::parse, Graph};
/// let mut g = Graph::new();
/// let a = parse(&mut g, "sin(θ2)^2 + 0.8*q3").unwrap();
/// let b = parse(&mut g, "4/5*q3 + sin(q2)**2").unwrap();
/// assert_eq!(a, b);
/// let err = parse(&mut g, "2 * sinh(q1)").unwrap_err();
/// assert_eq!(err.to_string(), "unknown function 'sinh' at column 5");
/// ```
pub fn parse(graph: &mut Graph, text: &str) -> Result<ExprId, ParseError> {
    parse_with(graph, text, &mut |_, _| Resolution::Symbol)
}

/// Parses `text` into `graph`, asking `resolve` what each identifier stands for.
///
/// The resolver sees identifiers after normalisation (`θ3` and `theta3` arrive as `q3`), but
/// never `pi`, `π` or function names.
pub fn parse_with(
    graph: &mut Graph,
    text: &str,
    resolve: &mut dyn FnMut(&mut Graph, &str) -> Resolution,
) -> Result<ExprId, ParseError> {
    if text.trim().is_empty() {
        return Err(*ParseError::new(ParseErrorKind::Empty, 0..text.len(), text));
    }
    let mut parser = Parser {
        graph,
        resolve,
        lexer: Lexer { text, pos: 0 },
        peeked: None,
        depth: 0,
        open_parens: 0,
    };
    parser.top().map_err(|e| *e)
}

/// A token kind. A number's value is read again from its text when it is used, which keeps
/// tokens `Copy` and the parser's frames small.
#[derive(Clone, Copy, Debug)]
enum Tok<'t> {
    Num,
    Ident(&'t str),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
    End,
}

#[derive(Clone, Debug)]
struct Token<'t> {
    tok: Tok<'t>,
    span: Range<usize>,
}

struct Lexer<'t> {
    text: &'t str,
    pos: usize,
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == 'θ'
}

/// The byte length of the longest prefix of `s` whose characters satisfy `f`.
fn take_while(s: &str, f: impl Fn(char) -> bool) -> usize {
    s.find(|c: char| !f(c)).unwrap_or(s.len())
}

impl<'t> Lexer<'t> {
    fn next(&mut self) -> Fallible<Token<'t>> {
        let text = self.text;
        let rest = text.get(self.pos..).unwrap_or("").trim_start();
        let start = text.len() - rest.len();
        let Some(c) = rest.chars().next() else {
            let end = text.trim_end().len();
            self.pos = text.len();
            return Ok(Token { tok: Tok::End, span: end..end });
        };
        let (tok, len) = match c {
            '0'..='9' | '.' => return self.number(start, rest),
            'π' => (Tok::Ident("π"), c.len_utf8()),
            c if c.is_ascii_alphabetic() || c == '_' || c == 'θ' => {
                let len = take_while(rest, is_ident_char);
                (Tok::Ident(rest.get(..len).unwrap_or("")), len)
            }
            '+' => (Tok::Plus, 1),
            '-' | '−' => (Tok::Minus, c.len_utf8()),
            '*' if rest.starts_with("**") => (Tok::Caret, 2),
            '*' | '·' | '×' | '⋅' => (Tok::Star, c.len_utf8()),
            '/' => (Tok::Slash, 1),
            '^' => (Tok::Caret, 1),
            '(' => (Tok::LParen, 1),
            ')' => (Tok::RParen, 1),
            ',' => (Tok::Comma, 1),
            _ => {
                let span = start..start + c.len_utf8();
                return Err(ParseError::new(ParseErrorKind::UnexpectedChar(c), span, text));
            }
        };
        self.pos = start + len;
        Ok(Token { tok, span: start..start + len })
    }

    /// A number literal `digits[.digits][e[+-]digits]`. Letters, digits and dots glued to it
    /// (`2e`, `1.2.3`, `3q1`) belong to the literal, so that the error quotes all of them.
    fn number(&mut self, start: usize, rest: &'t str) -> Fallible<Token<'t>> {
        let mut len = take_while(rest, |c| c.is_ascii_digit() || c == '.');
        let after = rest.get(len..).unwrap_or("");
        if let Some(exp) = after.strip_prefix(['e', 'E']) {
            let digits = exp.strip_prefix(['+', '-']).unwrap_or(exp);
            if digits.starts_with(|c: char| c.is_ascii_digit()) {
                len = rest.len() - digits.len() + take_while(digits, |c| c.is_ascii_digit());
            }
        }
        let glued = rest.get(len..).unwrap_or("");
        len += take_while(glued, |c| c.is_alphanumeric() || c == '_' || c == '.');
        let literal = rest.get(..len).unwrap_or("");
        let span = start..start + len;
        self.pos = span.end;
        match Rational::parse_decimal(literal) {
            Ok(_) => Ok(Token { tok: Tok::Num, span }),
            Err(_) => {
                Err(ParseError::new(ParseErrorKind::BadNumber(literal.to_owned()), span, self.text))
            }
        }
    }
}

/// Functions callable by name: the graph's own, plus ones written in terms of `sin` and `cos`.
#[derive(Clone, Copy)]
enum Function {
    Plain(Func),
    Tan,
    Sec,
    Csc,
    Cot,
}

fn function(name: &str) -> Option<Function> {
    match name {
        "log" => Some(Function::Plain(Func::Ln)),
        "tan" => Some(Function::Tan),
        "sec" => Some(Function::Sec),
        "csc" => Some(Function::Csc),
        "cot" => Some(Function::Cot),
        _ => Func::ALL.into_iter().find(|f| f.name() == name).map(Function::Plain),
    }
}

/// `θN` and `thetaN` are the joint angle `qN`.
fn normalise(name: &str) -> Cow<'_, str> {
    for prefix in ["θ", "theta"] {
        if let Some(digits) = name.strip_prefix(prefix) {
            if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
                return Cow::Owned(format!("q{digits}"));
            }
        }
    }
    Cow::Borrowed(name)
}

/// An expression and the bytes of the input it came from.
type Parsed = Fallible<(ExprId, Range<usize>)>;

type Fallible<T> = Result<T, Box<ParseError>>;

struct Parser<'g, 't, 'r> {
    graph: &'g mut Graph,
    resolve: &'r mut dyn FnMut(&mut Graph, &str) -> Resolution,
    lexer: Lexer<'t>,
    peeked: Option<Token<'t>>,
    depth: usize,
    /// Parentheses (of groups and calls) opened and not yet closed.
    open_parens: usize,
}

impl<'t> Parser<'_, 't, '_> {
    fn error(&self, kind: ParseErrorKind, span: Range<usize>) -> Box<ParseError> {
        ParseError::new(kind, span, self.lexer.text)
    }

    #[cold]
    fn unexpected(&self, token: &Token<'_>, expected: &'static str) -> Box<ParseError> {
        let found = self.lexer.text.get(token.span.clone()).unwrap_or("").to_owned();
        self.error(ParseErrorKind::UnexpectedToken { found, expected }, token.span.clone())
    }

    #[cold]
    fn graph_error(&self, err: ExprError, span: Range<usize>) -> Box<ParseError> {
        let kind = match err {
            ExprError::DivisionByZero => ParseErrorKind::DivisionByZero,
            ExprError::ExponentOverflow => ParseErrorKind::ExponentOverflow,
        };
        self.error(kind, span)
    }

    fn peek(&mut self) -> Fallible<&Token<'t>> {
        let token = match self.peeked.take() {
            Some(token) => token,
            None => self.lexer.next()?,
        };
        Ok(self.peeked.insert(token))
    }

    fn bump(&mut self) -> Fallible<Token<'t>> {
        match self.peeked.take() {
            Some(token) => Ok(token),
            None => self.lexer.next(),
        }
    }

    /// `top := expr end`
    fn top(&mut self) -> Fallible<ExprId> {
        let (id, _) = self.expr()?;
        let next = self.bump()?;
        match next.tok {
            Tok::End => Ok(id),
            Tok::RParen => Err(self.error(ParseErrorKind::UnbalancedParen, next.span)),
            _ => {
                let end = self.lexer.text.trim_end().len().max(next.span.end);
                Err(self.error(ParseErrorKind::TrailingInput, next.span.start..end))
            }
        }
    }

    /// `expr := term (('+' | '-') term)*`
    fn expr(&mut self) -> Parsed {
        let (first, mut span) = self.term()?;
        let mut terms = vec![first];
        loop {
            let negate = match self.peek()?.tok {
                Tok::Plus => false,
                Tok::Minus => true,
                _ => break,
            };
            self.bump()?;
            let (term, term_span) = self.term()?;
            terms.push(if negate { self.graph.neg(term) } else { term });
            span.end = term_span.end;
        }
        let sum = if let [only] = terms[..] { only } else { self.graph.add(&terms) };
        self.bounded((sum, span))
    }

    /// `term := unary (('*' | '/') unary)*`
    fn term(&mut self) -> Parsed {
        let (first, mut span) = self.unary()?;
        let mut factors = vec![first];
        loop {
            let divide = match self.peek()?.tok {
                Tok::Star => false,
                Tok::Slash => true,
                _ => break,
            };
            self.bump()?;
            let (factor, factor_span) = self.unary()?;
            let factor = if divide {
                self.graph.pow(factor, -1).map_err(|e| self.graph_error(e, factor_span.clone()))?
            } else {
                factor
            };
            factors.push(factor);
            span.end = factor_span.end;
        }
        let product = if let [only] = factors[..] { only } else { self.graph.mul(&factors) };
        self.bounded((product, span))
    }

    /// `unary := ('-' | '+')* power`. Every recursion of the grammar passes through here, so
    /// this is where the depth is limited.
    fn unary(&mut self) -> Parsed {
        if self.depth >= MAX_DEPTH {
            let span = self.peek()?.span.clone();
            return Err(self.error(ParseErrorKind::TooDeep, span));
        }
        self.depth += 1;
        let result = self.signed();
        self.depth -= 1;
        result
    }

    fn signed(&mut self) -> Parsed {
        let start = self.peek()?.span.start;
        let mut negate = false;
        loop {
            match self.peek()?.tok {
                Tok::Plus => {}
                Tok::Minus => negate = !negate,
                _ => break,
            }
            self.bump()?;
        }
        let (id, span) = self.power()?;
        let id = if negate { self.graph.neg(id) } else { id };
        Ok((id, start..span.end))
    }

    /// `power := atom ('^' unary)?`, so `^` is right-associative, binds tighter than a sign on
    /// its left and allows one on its right (`-x^2 = -(x^2)`, `2^-1`).
    fn power(&mut self) -> Parsed {
        let (base, base_span) = self.atom()?;
        if !matches!(self.peek()?.tok, Tok::Caret) {
            return Ok((base, base_span));
        }
        self.bump()?;
        let exponent = self.unary()?;
        self.raise((base, base_span), exponent)
    }

    /// `base^exp` for a parsed exponent, which must fold to an integer or half-integer.
    /// (Kept out of [`Parser::power`] so that the recursive frames stay small.)
    fn raise(
        &mut self,
        (base, base_span): (ExprId, Range<usize>),
        exponent: (ExprId, Range<usize>),
    ) -> Parsed {
        let (exp, exp_span) = exponent;
        let span = base_span.start..exp_span.end;
        let bad = |p: &Self, kind| Err(p.error(kind, exp_span.clone()));
        let Some(value) = self.graph.as_const(exp).cloned() else {
            return bad(self, ParseErrorKind::BadExponent);
        };
        let twice = value.mul(&Rational::int(2));
        if !twice.is_integer() {
            return bad(self, ParseErrorKind::BadExponent);
        }
        // An integer n, or a half-integer p/2 written as sqrt(base)^p.
        let (base, n) = if value.is_integer() {
            (base, value.to_i64())
        } else {
            (self.graph.sqrt(base), twice.to_i64())
        };
        let Some(n) = n.and_then(|n| i32::try_from(n).ok()) else {
            return bad(self, ParseErrorKind::ExponentOverflow);
        };
        if self.folds_too_big(base, n) {
            return bad(self, ParseErrorKind::ExponentOverflow);
        }
        let id = self.graph.pow(base, n).map_err(|e| match e {
            ExprError::DivisionByZero => self.graph_error(e, base_span.clone()),
            ExprError::ExponentOverflow => self.graph_error(e, exp_span.clone()),
        })?;
        self.bounded((id, span))
    }

    /// Whether `base^n` would fold to a constant (or coefficient) of more than
    /// [`MAX_CONSTANT_BITS`] bits.
    fn folds_too_big(&self, base: ExprId, n: i32) -> bool {
        if let Node::Func(Func::Sqrt, arg) = self.graph.node(base) {
            // √c^n is c^(n/2) times at most one √c, which normal forms compute exactly.
            return self.folds_too_big(*arg, n / 2);
        }
        let coefficient = match self.graph.node(base) {
            Node::Const(c) => c,
            Node::Mul(factors) => match factors.first().map(|&f| self.graph.node(f)) {
                Some(Node::Const(c)) => c,
                _ => return false,
            },
            _ => return false,
        };
        coefficient.bits().saturating_mul(u64::from(n.unsigned_abs())) > MAX_CONSTANT_BITS
    }

    /// `atom := number | identifier | identifier '(' args ')' | '(' expr ')'`
    fn atom(&mut self) -> Parsed {
        let token = self.bump()?;
        match token.tok {
            Tok::Num => self.number(token.span),
            Tok::Ident(name) => {
                if matches!(self.peek()?.tok, Tok::LParen) {
                    self.call(name, token.span)
                } else {
                    self.identifier(name, token.span)
                }
            }
            Tok::LParen => {
                self.open_parens += 1;
                let (id, _) = self.expr()?;
                let close = self.bump()?;
                self.open_parens -= 1;
                match close.tok {
                    Tok::RParen => Ok((id, token.span.start..close.span.end)),
                    Tok::End => Err(self.error(ParseErrorKind::UnbalancedParen, token.span)),
                    _ => Err(self.unexpected(&close, "')'")),
                }
            }
            Tok::RParen if self.open_parens == 0 => {
                Err(self.error(ParseErrorKind::UnbalancedParen, token.span))
            }
            _ => Err(self.unexpected(&token, "an expression")),
        }
    }

    fn number(&mut self, span: Range<usize>) -> Parsed {
        let literal = self.lexer.text.get(span.clone()).unwrap_or("");
        match Rational::parse_decimal(literal) {
            Ok(value) if value.bits() > MAX_CONSTANT_BITS => {
                Err(self.error(ParseErrorKind::ConstantTooLarge, span))
            }
            Ok(value) => Ok((self.graph.constant(value), span)),
            Err(_) => Err(self.error(ParseErrorKind::BadNumber(literal.to_owned()), span)),
        }
    }

    /// `parsed`, or [`ParseErrorKind::ConstantTooLarge`] if folding left a constant of more
    /// than [`MAX_CONSTANT_BITS`] bits in it (checked after every sum, product and power, so
    /// constants never grow past the limit by more than one operation).
    fn bounded(&self, parsed: (ExprId, Range<usize>)) -> Parsed {
        if self.constant_bits(parsed.0) > MAX_CONSTANT_BITS {
            return Err(self.error(ParseErrorKind::ConstantTooLarge, parsed.1));
        }
        if self.largest_exponent(parsed.0) > MAX_EXPONENT {
            return Err(self.error(ParseErrorKind::ExponentOverflow, parsed.1));
        }
        Ok(parsed)
    }

    /// The largest |exponent| of a power that folding can have just produced at `id`: the node
    /// itself, or a factor of a product, or such a power in a term of a sum.
    fn largest_exponent(&self, id: ExprId) -> u32 {
        let power = |id: ExprId| match self.graph.node(id) {
            Node::Pow(_, e) => e.unsigned_abs(),
            _ => 0,
        };
        let factors = |id: ExprId| match self.graph.node(id) {
            Node::Mul(factors) => factors.iter().map(|&f| power(f)).max().unwrap_or(0),
            _ => power(id),
        };
        match self.graph.node(id) {
            Node::Add(terms) => terms.iter().map(|&t| factors(t)).max().unwrap_or(0),
            _ => factors(id),
        }
    }

    /// The bits of the largest constant that folding can have just produced at `id`: the node
    /// itself, the coefficient of a product, or the constant term and coefficients of a sum.
    fn constant_bits(&self, id: ExprId) -> u64 {
        let coefficient = |id: ExprId| match self.graph.node(id) {
            Node::Const(c) => c.bits(),
            Node::Mul(factors) => match factors.first().map(|&f| self.graph.node(f)) {
                Some(Node::Const(c)) => c.bits(),
                _ => 0,
            },
            _ => 0,
        };
        match self.graph.node(id) {
            Node::Add(terms) => terms.iter().map(|&t| coefficient(t)).max().unwrap_or(0),
            _ => coefficient(id),
        }
    }

    fn identifier(&mut self, raw: &str, span: Range<usize>) -> Parsed {
        if raw == "pi" || raw == "π" {
            return Ok((self.graph.pi(), span));
        }
        if function(raw).is_some() {
            let next = self.peek()?.clone();
            return Err(self.unexpected(&next, "'(' after a function name"));
        }
        let name = normalise(raw);
        let id = match (self.resolve)(self.graph, &name) {
            Resolution::Symbol => self.graph.symbol(&name),
            Resolution::Expr(id) if id.index() < self.graph.len() => id,
            Resolution::Expr(id) => {
                let message = format!("the resolver gave '{name}' the id {id}, not in the graph");
                return Err(self.error(ParseErrorKind::Rejected(message), span));
            }
            Resolution::Reject(message) => {
                return Err(self.error(ParseErrorKind::Rejected(message), span));
            }
        };
        Ok((id, span))
    }

    /// A call `name(args)`; the next token is the `(`.
    fn call(&mut self, name: &str, name_span: Range<usize>) -> Parsed {
        let open = self.bump()?;
        let Some(function) = function(name) else {
            return Err(self.error(ParseErrorKind::UnknownFunction(name.to_owned()), name_span));
        };
        self.open_parens += 1;
        let mut args = Vec::with_capacity(1);
        let end = if matches!(self.peek()?.tok, Tok::RParen) {
            self.bump()?.span.end
        } else {
            loop {
                args.push(self.expr()?.0);
                let next = self.bump()?;
                match next.tok {
                    Tok::Comma => {}
                    Tok::RParen => break next.span.end,
                    Tok::End => return Err(self.error(ParseErrorKind::UnbalancedParen, open.span)),
                    _ => return Err(self.unexpected(&next, "',' or ')'")),
                }
            }
        };
        self.open_parens -= 1;
        self.apply(function, name, &args, name_span.start..end)
    }

    /// The value of a call with parsed arguments.
    fn apply(
        &mut self,
        function: Function,
        name: &str,
        args: &[ExprId],
        span: Range<usize>,
    ) -> Parsed {
        let [arg] = *args else {
            let kind = ParseErrorKind::WrongArity {
                function: name.to_owned(),
                expected: 1,
                found: args.len(),
            };
            return Err(self.error(kind, span));
        };
        let g = &mut *self.graph;
        let result = match function {
            Function::Plain(f) => Ok(g.func(f, arg)),
            Function::Tan => {
                let (s, c) = (g.sin(arg), g.cos(arg));
                g.div(s, c)
            }
            Function::Sec => {
                let c = g.cos(arg);
                g.pow(c, -1)
            }
            Function::Csc => {
                let s = g.sin(arg);
                g.pow(s, -1)
            }
            Function::Cot => {
                let (s, c) = (g.sin(arg), g.cos(arg));
                g.div(c, s)
            }
        };
        let id = result.map_err(|e| self.graph_error(e, span.clone()))?;
        // A call on constants alone must have a real value: otherwise it would print as a
        // formula (`√(−1)`) and turn every later evaluation into NaN.
        if let Ok(value) = crate::tape::evaluate(self.graph, id, &[]) {
            if !value.is_finite() {
                let text = self.lexer.text.get(span.clone()).unwrap_or(name).to_owned();
                return Err(self.error(ParseErrorKind::Undefined(text), span));
            }
        }
        Ok((id, span))
    }
}

#[cfg(test)]
mod tests;
