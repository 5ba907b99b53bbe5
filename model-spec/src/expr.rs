//! The law language's one parser: expression text -> syntax tree with spans.
//!
//! The loader parses every expression here, so that a typo is reported with
//! its exact column before any algebra runs, and keeps the tree in
//! [`crate::Definition::tree`]; the numeric reference evaluates that tree.
//! The generator reads the same text with Symbolica (crate
//! `boxfish-codegen`), which accepts this grammar: numbers (`2`, `0.5`,
//! `2.5e-3`), names, `+ - * /` (left-associative), `^` (right-associative,
//! binding tighter than a leading sign, so `-x^2` is `-(x^2)` and `x^-1` is
//! `x^(-1)`), parentheses and calls `f(a, b)` of the [`Function`]s.

use std::ops::Range;

use crate::CONSTANTS;

/// What a name in an expression may be.
pub struct Context<'a> {
    /// Is `name` a known variable here?
    pub is_variable: &'a dyn Fn(&str) -> bool,
    /// Known functions with their argument counts.
    pub functions: &'a [(&'a str, usize)],
}

/// A mistake in an expression: where (byte range within the expression) and what.
#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    pub span: Range<usize>,
    pub message: String,
    /// The offending name, for "did you mean" hints.
    pub unknown_name: Option<String>,
}

/// A function of the law language; [`crate::FUNCTIONS`] lists their names.
///
/// | function | value |
/// | --- | --- |
/// | `sin`, `cos`, `sqrt` | as usual |
/// | `abs(x)` | `x sgn(x)` |
/// | `sign(x)` | [`sgn`]: -1, 0 (at 0) or 1 |
/// | `atan2(y, x)` | the angle of `(x, y)` in `[-pi, pi]` |
/// | `atan_folded(num, den)` | `atan(num / den)`; `sgn(num) pi/2` where `den = 0` |
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    Sin,
    Cos,
    Sqrt,
    Abs,
    Sign,
    Atan2,
    AtanFolded,
}

impl Function {
    /// Every function, in the order of [`crate::FUNCTIONS`].
    pub const ALL: [Function; 7] = [
        Function::Sin,
        Function::Cos,
        Function::Sqrt,
        Function::Abs,
        Function::Sign,
        Function::Atan2,
        Function::AtanFolded,
    ];

    /// The spec's word for it.
    pub const fn name(self) -> &'static str {
        match self {
            Function::Sin => "sin",
            Function::Cos => "cos",
            Function::Sqrt => "sqrt",
            Function::Abs => "abs",
            Function::Sign => "sign",
            Function::Atan2 => "atan2",
            Function::AtanFolded => "atan_folded",
        }
    }

    /// Its number of arguments.
    pub const fn arity(self) -> usize {
        match self {
            Function::Atan2 | Function::AtanFolded => 2,
            _ => 1,
        }
    }

    /// The function called `name`.
    pub fn from_name(name: &str) -> Option<Function> {
        Function::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// The sign with `sgn(0) = 0` (and 0 for NaN, so a guard never yields NaN):
/// what `sign` means (docs/model.md eq. 10); `f64::signum` gives 1 at 0.
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

/// A syntax tree; `N` is what a name is (its text here, a slot once a
/// consumer has resolved it with [`Expr::try_map_names`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Expr<N = String> {
    pub node: Node<N>,
    /// Byte range of the node's text within the expression.
    pub span: Range<usize>,
}

/// What a node of an [`Expr`] is.
#[derive(Debug, Clone, PartialEq)]
pub enum Node<N> {
    /// A number, or a named constant ([`crate::CONSTANTS`]) replaced by its value.
    Number(f64),
    Name(N),
    Neg(Box<Expr<N>>),
    Binary(Op, Box<Expr<N>>, Box<Expr<N>>),
    Call(Function, Vec<Expr<N>>),
}

impl<N> Expr<N> {
    /// The names the expression reads, in the order of the text.
    pub fn names(&self) -> Vec<&N> {
        let mut out = Vec::new();
        self.visit_names(&mut |n| out.push(n));
        out
    }

    fn visit_names<'a>(&'a self, f: &mut impl FnMut(&'a N)) {
        match &self.node {
            Node::Number(_) => {}
            Node::Name(n) => f(n),
            Node::Neg(a) => a.visit_names(f),
            Node::Binary(_, a, b) => {
                a.visit_names(f);
                b.visit_names(f);
            }
            Node::Call(_, args) => args.iter().for_each(|a| a.visit_names(f)),
        }
    }

    /// The value in plain numbers, with `value(name)` for each name: what
    /// the loader needs for checks at the spec's defaults (the numeric
    /// reference has its own evaluator, for dual numbers too, with the same
    /// meaning of every node).
    pub fn value(&self, value: &dyn Fn(&N) -> f64) -> f64 {
        match &self.node {
            Node::Number(x) => *x,
            Node::Name(n) => value(n),
            Node::Neg(a) => -a.value(value),
            Node::Binary(op, a, b) => {
                let (x, y) = (a.value(value), b.value(value));
                match op {
                    Op::Add => x + y,
                    Op::Sub => x - y,
                    Op::Mul => x * y,
                    Op::Div => x / y,
                    Op::Pow if y == y.trunc() && y.abs() <= i32::MAX as f64 => x.powi(y as i32),
                    Op::Pow => x.powf(y),
                }
            }
            Node::Call(f, args) => {
                let x = args[0].value(value);
                match f {
                    Function::Sin => x.sin(),
                    Function::Cos => x.cos(),
                    Function::Sqrt => x.sqrt(),
                    Function::Abs => x * sgn(x),
                    Function::Sign => sgn(x),
                    Function::Atan2 => x.atan2(args[1].value(value)),
                    Function::AtanFolded => {
                        let den = args[1].value(value);
                        if den != 0.0 {
                            (x / den).atan()
                        } else {
                            sgn(x) * std::f64::consts::FRAC_PI_2
                        }
                    }
                }
            }
        }
    }

    /// The same tree with every name replaced by `f(name, span)`.
    pub fn try_map_names<M, E>(
        &self,
        f: &mut impl FnMut(&N, &Range<usize>) -> Result<M, E>,
    ) -> Result<Expr<M>, E> {
        let node = match &self.node {
            Node::Number(x) => Node::Number(*x),
            Node::Name(n) => Node::Name(f(n, &self.span)?),
            Node::Neg(a) => Node::Neg(Box::new(a.try_map_names(f)?)),
            Node::Binary(op, a, b) => Node::Binary(
                *op,
                Box::new(a.try_map_names(f)?),
                Box::new(b.try_map_names(f)?),
            ),
            Node::Call(g, args) => Node::Call(
                *g,
                args.iter()
                    .map(|a| a.try_map_names(f))
                    .collect::<Result<_, _>>()?,
            ),
        };
        Ok(Expr {
            node,
            span: self.span.clone(),
        })
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Op(char),
    Open,
    Close,
    Comma,
    End,
}

/// The expression's text with every number that is not an integer written
/// as an exact ratio of integers, `0.333` as `(333/1000)` and `1.5e-7` as
/// `(15/100000000)`, the rest of the text as it is: for a consumer whose own
/// parser would read a decimal as a binary float (the generator's CAS).
/// Tokens as this grammar reads them; a text it cannot lex comes back as it
/// is, for that consumer to report.
pub fn exact_numbers(text: &str) -> String {
    let Ok(tokens) = lex(text) else {
        return text.to_string();
    };
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (tok, span) in tokens {
        let Tok::Num(_) = tok else { continue };
        let written = &text[span.clone()];
        if !written.contains(['.', 'e', 'E']) {
            continue;
        }
        let (mantissa, exponent) = match written.find(['e', 'E']) {
            Some(k) => (&written[..k], written[k + 1..].parse::<i64>().unwrap_or(0)),
            None => (written, 0),
        };
        let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{whole}{fraction}");
        let digits = digits.trim_start_matches('0');
        let digits = if digits.is_empty() { "0" } else { digits };
        let power = exponent - fraction.len() as i64;
        let ratio = if power >= 0 {
            format!("({digits}{})", "0".repeat(power as usize))
        } else {
            format!("({digits}/1{})", "0".repeat((-power) as usize))
        };
        out.push_str(&text[at..span.start]);
        out.push_str(&ratio);
        at = span.end;
    }
    out.push_str(&text[at..]);
    out
}

fn lex(text: &str) -> Result<Vec<(Tok, Range<usize>)>, ExprError> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i] as char;
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_digit()
            || (c == '.' && i + 1 < b.len() && (b[i + 1] as char).is_ascii_digit())
        {
            while i < b.len() && ((b[i] as char).is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && (b[j] as char).is_ascii_digit() {
                    i = j;
                    while i < b.len() && (b[i] as char).is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let s = &text[start..i];
            let value = s
                .parse::<f64>()
                .ok()
                .filter(|_| s.matches('.').count() <= 1);
            let Some(value) = value else {
                return Err(ExprError {
                    span: start..i,
                    message: format!("malformed number `{s}`"),
                    unknown_name: None,
                });
            };
            out.push((Tok::Num(value), start..i));
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            while i < b.len() && ((b[i] as char).is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((Tok::Name(text[start..i].to_string()), start..i));
            continue;
        }
        let tok = match c {
            '+' | '-' | '*' | '/' | '^' => Tok::Op(c),
            '(' => Tok::Open,
            ')' => Tok::Close,
            ',' => Tok::Comma,
            _ => {
                let len = text[i..].chars().next().map_or(1, char::len_utf8);
                return Err(ExprError {
                    span: i..i + len,
                    message: format!("unexpected character `{}`", &text[i..i + len]),
                    unknown_name: None,
                });
            }
        };
        out.push((tok, i..i + 1));
        i += 1;
    }
    out.push((Tok::End, text.len()..text.len()));
    Ok(out)
}

/// Recursive descent; names and functions are checked against the context
/// as they are read, so the first mistake in the text is the one reported.
struct Parser<'a> {
    toks: Vec<(Tok, Range<usize>)>,
    pos: usize,
    ctx: &'a Context<'a>,
}

type Parsed = Result<Expr, ExprError>;

fn node(node: Node<String>, span: Range<usize>) -> Expr {
    Expr { node, span }
}

fn binary(op: Op, a: Expr, b: Expr) -> Expr {
    let span = a.span.start..b.span.end;
    node(Node::Binary(op, Box::new(a), Box::new(b)), span)
}

impl Parser<'_> {
    fn peek(&self) -> &(Tok, Range<usize>) {
        &self.toks[self.pos]
    }

    fn next(&mut self) -> (Tok, Range<usize>) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn fail(&self, span: Range<usize>, message: impl Into<String>) -> ExprError {
        ExprError {
            span,
            message: message.into(),
            unknown_name: None,
        }
    }

    fn expected_operand(&self) -> ExprError {
        let (t, span) = self.peek().clone();
        let found = match t {
            Tok::End => "the end of the expression".to_string(),
            Tok::Op(c) => format!("`{c}`"),
            Tok::Close => "`)`".to_string(),
            Tok::Comma => "`,`".to_string(),
            _ => "this".to_string(),
        };
        self.fail(
            span,
            format!("expected a number, a name or `(`, found {found}"),
        )
    }

    fn expr(&mut self) -> Parsed {
        let mut e = self.term()?;
        loop {
            let op = match self.peek().0 {
                Tok::Op('+') => Op::Add,
                Tok::Op('-') => Op::Sub,
                _ => return Ok(e),
            };
            self.next();
            e = binary(op, e, self.term()?);
        }
    }

    fn term(&mut self) -> Parsed {
        let mut e = self.unary()?;
        loop {
            let op = match self.peek().0 {
                Tok::Op('*') => Op::Mul,
                Tok::Op('/') => Op::Div,
                _ => return Ok(e),
            };
            self.next();
            e = binary(op, e, self.unary()?);
        }
    }

    fn unary(&mut self) -> Parsed {
        let (tok, span) = self.peek().clone();
        if matches!(tok, Tok::Op('-') | Tok::Op('+')) {
            self.next();
            let a = self.unary()?;
            if tok == Tok::Op('+') {
                return Ok(a);
            }
            let span = span.start..a.span.end;
            return Ok(node(Node::Neg(Box::new(a)), span));
        }
        let base = self.primary()?;
        if matches!(self.peek().0, Tok::Op('^')) {
            self.next();
            let exponent = self.unary()?;
            return Ok(binary(Op::Pow, base, exponent));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Parsed {
        let (tok, span) = self.peek().clone();
        match tok {
            Tok::Num(x) => {
                self.next();
                Ok(node(Node::Number(x), span))
            }
            Tok::Open => {
                self.next();
                let inner = self.expr()?;
                match self.next() {
                    // The parentheses belong to the node's text.
                    (Tok::Close, s) => Ok(node(inner.node, span.start..s.end)),
                    (_, s) => Err(self.fail(span.start..s.end, "this `(` is never closed")),
                }
            }
            Tok::Name(name) => {
                self.next();
                if matches!(self.peek().0, Tok::Open) {
                    self.call(name, span)
                } else if (self.ctx.is_variable)(&name) {
                    Ok(match CONSTANTS.iter().find(|(c, _)| *c == name) {
                        Some(&(_, value)) => node(Node::Number(value), span),
                        None => node(Node::Name(name), span),
                    })
                } else {
                    Err(ExprError {
                        span,
                        message: format!("unknown symbol `{name}`"),
                        unknown_name: Some(name),
                    })
                }
            }
            _ => Err(self.expected_operand()),
        }
    }

    /// `name(a, b, ...)`, the `(` next.
    fn call(&mut self, name: String, span: Range<usize>) -> Parsed {
        self.next();
        let mut args = vec![self.expr()?];
        while matches!(self.peek().0, Tok::Comma) {
            self.next();
            args.push(self.expr()?);
        }
        let close = self.next();
        if close.0 != Tok::Close {
            return Err(self.fail(
                close.1,
                format!("expected `,` or `)` in the call of `{name}`"),
            ));
        }
        let known = self.ctx.functions.iter().find(|(f, _)| *f == name);
        let function = known.and_then(|_| Function::from_name(&name));
        match (known, function) {
            (Some((_, n)), Some(f)) if *n == args.len() => {
                Ok(node(Node::Call(f, args), span.start..close.1.end))
            }
            (Some((_, n)), Some(_)) => Err(self.fail(
                span.start..close.1.end,
                format!("`{name}` takes {n} argument(s), found {}", args.len()),
            )),
            _ => Err(ExprError {
                span,
                message: format!("unknown function `{name}`"),
                unknown_name: Some(name),
            }),
        }
    }
}

/// Parse an expression, checking every name and function against `ctx`.
pub fn parse(text: &str, ctx: &Context<'_>) -> Result<Expr, ExprError> {
    let toks = lex(text)?;
    let mut p = Parser { toks, pos: 0, ctx };
    let tree = p.expr()?;
    let (tok, span) = p.peek().clone();
    if tok != Tok::End {
        let what = match tok {
            Tok::Close => "an unmatched `)`".to_string(),
            _ => "an operator".to_string(),
        };
        return Err(p.fail(span, format!("expected {what} here")));
    }
    Ok(tree)
}

/// Check an expression's syntax and names (a [`parse`] that keeps no tree).
pub fn check(text: &str, ctx: &Context<'_>) -> Result<(), ExprError> {
    parse(text, ctx).map(drop)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx_parse(text: &str) -> Result<Expr, ExprError> {
        let vars = |n: &str| ["x", "y", "v_x", "pi"].contains(&n);
        let ctx = Context {
            is_variable: &vars,
            functions: &[("sin", 1), ("atan2", 2)],
        };
        parse(text, &ctx)
    }

    fn ctx_check(text: &str) -> Result<(), ExprError> {
        ctx_parse(text).map(drop)
    }

    /// The tree written back with every operation in parentheses.
    fn show(e: &Expr) -> String {
        match &e.node {
            Node::Number(x) => format!("{x}"),
            Node::Name(n) => n.clone(),
            Node::Neg(a) => format!("(-{})", show(a)),
            Node::Binary(op, a, b) => {
                let op = ["+", "-", "*", "/", "^"][*op as usize];
                format!("({} {op} {})", show(a), show(b))
            }
            Node::Call(f, args) => {
                let args: Vec<String> = args.iter().map(show).collect();
                format!("{}({})", f.name(), args.join(", "))
            }
        }
    }

    #[test]
    fn decimals_become_exact_ratios() {
        assert_eq!(exact_numbers("0.333*x + 2*y_1"), "(333/1000)*x + 2*y_1");
        assert_eq!(
            exact_numbers("1.5e-7*v + 3E2 - .5"),
            "(15/100000000)*v + (300) - (5/10)"
        );
        assert_eq!(exact_numbers("1/2*rho*S_1^2"), "1/2*rho*S_1^2");
        assert_eq!(exact_numbers("0.0"), "(0/10)");
        assert_eq!(exact_numbers("x $ 0.5"), "x $ 0.5");
    }

    #[test]
    fn accepts_the_grammar() {
        for ok in [
            "x",
            "-x",
            "1/2*x^2",
            "sin(x)*atan2(-y, x)",
            "(x + y)^(1/2)",
            "2.5e-3*v_x",
            "x^-1",
        ] {
            assert_eq!(ctx_check(ok), Ok(()), "{ok}");
        }
    }

    #[test]
    fn builds_the_tree_by_precedence() {
        for (text, tree) in [
            ("1/2*x", "((1 / 2) * x)"),
            ("x - y - 1", "((x - y) - 1)"),
            ("-x^2", "(-(x ^ 2))"),
            ("x^-1", "(x ^ (-1))"),
            ("2^3^2", "(2 ^ (3 ^ 2))"),
            ("x*-y", "(x * (-y))"),
            ("+x - -y", "(x - (-y))"),
            ("sin(x)*atan2(-y, x)", "(sin(x) * atan2((-y), x))"),
            ("2.5e-3*v_x", "(0.0025 * v_x)"),
        ] {
            assert_eq!(show(&ctx_parse(text).unwrap()), tree, "{text}");
        }
        // A named constant is its value.
        let pi = ctx_parse("pi").unwrap();
        assert_eq!(pi.node, Node::Number(std::f64::consts::PI));
    }

    #[test]
    fn values_in_plain_numbers() {
        let at = |text: &str| {
            ctx_parse(text)
                .unwrap()
                .value(&|n: &String| match n.as_str() {
                    "x" => 3.0,
                    "y" => -2.0,
                    _ => f64::NAN,
                })
        };
        assert_eq!(at("1/2*x^2"), 4.5);
        assert_eq!(at("-x^2"), -9.0);
        assert_eq!(at("x - y - 1"), 4.0);
        assert_eq!(at("(x + 1)^(1/2)"), 2.0);
        assert_eq!(at("2^3^2"), 512.0);
        assert_eq!(at("x^-1"), 1.0 / 3.0);
        assert_eq!(at("atan2(0, y)"), std::f64::consts::PI);
        assert!(at("sin(v_x)").is_nan());
    }

    #[test]
    fn spans_cover_the_text_of_each_node() {
        let text = "2*sin(x) - (y + v_x)^2";
        let e = ctx_parse(text).unwrap();
        assert_eq!(&text[e.span.clone()], text);
        let Node::Binary(Op::Sub, a, b) = &e.node else {
            panic!("{e:?}")
        };
        assert_eq!(&text[a.span.clone()], "2*sin(x)");
        assert_eq!(&text[b.span.clone()], "(y + v_x)^2");
        let names: Vec<&String> = e.names();
        assert_eq!(names, ["x", "y", "v_x"]);
        let slots = e
            .try_map_names(&mut |n: &String, s: &Range<usize>| {
                assert_eq!(&text[s.clone()], n);
                Ok::<usize, ()>(n.len())
            })
            .unwrap();
        assert_eq!(slots.names(), [&1, &1, &3]);
    }

    #[test]
    fn functions_are_the_listed_ones() {
        assert_eq!(crate::FUNCTIONS[6], ("atan_folded", 2));
        assert_eq!(Function::from_name("atan2"), Some(Function::Atan2));
        assert_eq!(
            (sgn(-2.0), sgn(0.0), sgn(f64::NAN), sgn(3.0)),
            (-1.0, 0.0, 0.0, 1.0)
        );
    }

    #[test]
    fn rejects_with_the_offending_column() {
        let e = ctx_check("x + * y").unwrap_err();
        assert_eq!(e.span, 4..5);
        let e = ctx_check("x + z").unwrap_err();
        assert_eq!(
            (e.span.clone(), e.unknown_name.as_deref()),
            (4..5, Some("z"))
        );
        let e = ctx_check("sin(x, y)").unwrap_err();
        assert!(e.message.contains("takes 1"), "{}", e.message);
        let e = ctx_check("cos(x)").unwrap_err();
        assert!(e.message.contains("unknown function `cos`"));
        assert!(
            ctx_check("(x + y")
                .unwrap_err()
                .message
                .contains("never closed")
        );
        assert!(ctx_check("x)").unwrap_err().message.contains("unmatched"));
        assert!(
            ctx_check("x $ y")
                .unwrap_err()
                .message
                .contains("unexpected character")
        );
        assert!(
            ctx_check("")
                .unwrap_err()
                .message
                .contains("end of the expression")
        );
        assert!(
            ctx_check("1.2.3")
                .unwrap_err()
                .message
                .contains("malformed number")
        );
    }
}
