//! A numeric evaluator of the spec's force-law expressions, for the
//! reference.
//!
//! The generator reads the same text with Symbolica and simplifies it; this
//! module does no algebra at all. It parses an expression into a tree, with
//! every name resolved once to a slot, and evaluates the tree with any
//! [`DualNum`] (plain `f64` for values, dual numbers for derivatives).
//!
//! The grammar is the one `boxfish_model_spec::expr` checks: numbers
//! (`2`, `0.5`, `2.5e-3`), names, `+ - * /` (left-associative), `^`
//! (right-associative, binding tighter than a leading sign, so `-x^2` is
//! `-(x^2)` and `x^-1` is `x^(-1)`), parentheses and calls `f(a, b)` of the
//! functions of `boxfish_model_spec::FUNCTIONS`:
//!
//! | function | value | derivative |
//! | --- | --- | --- |
//! | `sin`, `cos`, `sqrt` | as usual | as usual |
//! | `abs(x)` | `x sgn(x)` | `sgn(x)`, 0 at 0 |
//! | `sign(x)` | -1, 0 (at 0) or 1 | 0 (piecewise constant) |
//! | `atan2(y, x)` | the angle of `(x, y)` in `[-pi, pi]` | as usual |
//! | `atan_folded(num, den)` | `atan(num / den)`; `sgn(num) pi/2` where `den = 0` | of `atan(num / den)`; 0 where `den = 0` |

use num_dual::DualNum;

/// A function an expression may call.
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
    /// The function called `name`, with its number of arguments.
    pub fn from_name(name: &str) -> Option<(Function, usize)> {
        Some(match name {
            "sin" => (Function::Sin, 1),
            "cos" => (Function::Cos, 1),
            "sqrt" => (Function::Sqrt, 1),
            "abs" => (Function::Abs, 1),
            "sign" => (Function::Sign, 1),
            "atan2" => (Function::Atan2, 2),
            "atan_folded" => (Function::AtanFolded, 2),
            _ => return None,
        })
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

/// An expression tree; names are slots of the caller's value table.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Number(f64),
    Slot(usize),
    Neg(Box<Expr>),
    Binary(Op, Box<Expr>, Box<Expr>),
    Call(Function, Vec<Expr>),
}

/// The sign with `sgn(0) = 0` (and 0 for NaN).
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Expr {
    /// The slots the expression reads.
    pub fn slots(&self, out: &mut Vec<usize>) {
        match self {
            Expr::Number(_) => {}
            Expr::Slot(s) => out.push(*s),
            Expr::Neg(a) => a.slots(out),
            Expr::Binary(_, a, b) => {
                a.slots(out);
                b.slots(out);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.slots(out)),
        }
    }

    /// The value when the expression reads no slot.
    fn constant(&self) -> Option<f64> {
        let mut s = Vec::new();
        self.slots(&mut s);
        s.is_empty().then(|| self.eval::<f64>(&[]))
    }

    /// Evaluate with `values[slot]` for each name.
    pub fn eval<T: DualNum<f64>>(&self, values: &[T]) -> T {
        match self {
            Expr::Number(x) => T::from(*x),
            Expr::Slot(s) => values[*s].clone(),
            Expr::Neg(a) => -a.eval(values),
            Expr::Binary(op, a, b) => {
                let x = a.eval(values);
                match op {
                    Op::Add => x + b.eval(values),
                    Op::Sub => x - b.eval(values),
                    Op::Mul => x * b.eval(values),
                    Op::Div => x / b.eval(values),
                    Op::Pow => match b.constant() {
                        Some(e) if e == e.trunc() && e.abs() <= i32::MAX as f64 => x.powi(e as i32),
                        Some(e) => x.powf(e),
                        None => x.powd(b.eval(values)),
                    },
                }
            }
            Expr::Call(f, args) => {
                let a = args[0].eval(values);
                match f {
                    Function::Sin => a.sin(),
                    Function::Cos => a.cos(),
                    Function::Sqrt => a.sqrt(),
                    Function::Abs => {
                        let s = sgn(a.re());
                        a * s
                    }
                    Function::Sign => T::from(sgn(a.re())),
                    Function::Atan2 => a.atan2(args[1].eval(values)),
                    Function::AtanFolded => {
                        let den = args[1].eval(values);
                        if den.re() != 0.0 {
                            (a / den).atan()
                        } else {
                            T::from(sgn(a.re()) * std::f64::consts::FRAC_PI_2)
                        }
                    }
                }
            }
        }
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

fn lex(text: &str) -> Result<Vec<(Tok, usize)>, String> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let s = &text[start..i];
            let x: f64 = s
                .parse()
                .map_err(|_| format!("malformed number `{s}` at column {}", start + 1))?;
            out.push((Tok::Num(x), start));
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((Tok::Name(text[start..i].to_string()), start));
        } else {
            let tok = match c {
                b'+' | b'-' | b'*' | b'/' | b'^' => Tok::Op(c as char),
                b'(' => Tok::Open,
                b')' => Tok::Close,
                b',' => Tok::Comma,
                _ => {
                    let ch = text[i..].chars().next().unwrap_or('?');
                    return Err(format!("unexpected character `{ch}` at column {}", i + 1));
                }
            };
            out.push((tok, start));
            i += 1;
        }
    }
    out.push((Tok::End, text.len()));
    Ok(out)
}

struct Parser<'a> {
    toks: Vec<(Tok, usize)>,
    pos: usize,
    resolve: &'a dyn Fn(&str) -> Option<usize>,
}

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }

    fn next(&mut self) -> (Tok, usize) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn expr(&mut self) -> Result<Expr, String> {
        let mut e = self.term()?;
        loop {
            let op = match self.peek() {
                Tok::Op('+') => Op::Add,
                Tok::Op('-') => Op::Sub,
                _ => return Ok(e),
            };
            self.next();
            e = Expr::Binary(op, Box::new(e), Box::new(self.term()?));
        }
    }

    fn term(&mut self) -> Result<Expr, String> {
        let mut e = self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Op('*') => Op::Mul,
                Tok::Op('/') => Op::Div,
                _ => return Ok(e),
            };
            self.next();
            e = Expr::Binary(op, Box::new(e), Box::new(self.unary()?));
        }
    }

    fn unary(&mut self) -> Result<Expr, String> {
        match self.peek() {
            Tok::Op('-') => {
                self.next();
                Ok(Expr::Neg(Box::new(self.unary()?)))
            }
            Tok::Op('+') => {
                self.next();
                self.unary()
            }
            _ => {
                let base = self.primary()?;
                if matches!(self.peek(), Tok::Op('^')) {
                    self.next();
                    let exponent = self.unary()?;
                    Ok(Expr::Binary(Op::Pow, Box::new(base), Box::new(exponent)))
                } else {
                    Ok(base)
                }
            }
        }
    }

    fn primary(&mut self) -> Result<Expr, String> {
        let (tok, at) = self.next();
        match tok {
            Tok::Num(x) => Ok(Expr::Number(x)),
            Tok::Open => {
                let e = self.expr()?;
                match self.next() {
                    (Tok::Close, _) => Ok(e),
                    (_, c) => Err(format!(
                        "the `(` at column {} is not closed at column {}",
                        at + 1,
                        c + 1
                    )),
                }
            }
            Tok::Name(name) if matches!(self.peek(), Tok::Open) => {
                self.next();
                let mut args = vec![self.expr()?];
                while matches!(self.peek(), Tok::Comma) {
                    self.next();
                    args.push(self.expr()?);
                }
                let (close, c) = self.next();
                if close != Tok::Close {
                    return Err(format!(
                        "expected `,` or `)` at column {} in the call of `{name}`",
                        c + 1
                    ));
                }
                let (f, arity) = Function::from_name(&name)
                    .ok_or_else(|| format!("unknown function `{name}` at column {}", at + 1))?;
                if args.len() != arity {
                    return Err(format!(
                        "`{name}` takes {arity} argument(s), found {}",
                        args.len()
                    ));
                }
                Ok(Expr::Call(f, args))
            }
            // The one named constant of the law language.
            Tok::Name(name) if name == "pi" => Ok(Expr::Number(std::f64::consts::PI)),
            Tok::Name(name) => (self.resolve)(&name)
                .map(Expr::Slot)
                .ok_or_else(|| format!("unknown name `{name}` at column {}", at + 1)),
            _ => Err(format!(
                "expected a number, a name or `(` at column {}",
                at + 1
            )),
        }
    }
}

/// Parse `text`, resolving every name to a slot with `resolve`.
pub fn parse(text: &str, resolve: &dyn Fn(&str) -> Option<usize>) -> Result<Expr, String> {
    let mut p = Parser {
        toks: lex(text)?,
        pos: 0,
        resolve,
    };
    let e = p.expr()?;
    match p.next() {
        (Tok::End, _) => Ok(e),
        (_, at) => Err(format!("unexpected `{}` at column {}", &text[at..], at + 1)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    const NAMES: [&str; 3] = ["x", "y", "v_x"];

    fn resolve(name: &str) -> Option<usize> {
        NAMES.iter().position(|n| *n == name)
    }

    fn value(text: &str, values: [f64; 3]) -> f64 {
        parse(text, &resolve).unwrap().eval(&values)
    }

    #[test]
    fn precedence_and_associativity() {
        let v = [2.0, 3.0, -0.5];
        for (text, expected) in [
            ("1/2*x", 1.0),
            ("x - y - 1", -2.0),
            ("x/y/2", 2.0 / 3.0 / 2.0),
            ("-x^2", -4.0),
            ("x^-1", 0.5),
            ("2^3^2", 512.0),
            ("(x + y)^(1/2)", 5f64.sqrt()),
            ("2.5e-3*v_x", -1.25e-3),
            ("x*-y", -6.0),
            ("+x - -y", 5.0),
            ("x^y", 8.0),
            ("1 - cos(2*x)", 1.0 - 4f64.cos()),
            ("sqrt(x^2 + y^2)", 13f64.sqrt()),
            ("atan2(-y, x)", (-3f64).atan2(2.0)),
            ("v_x*abs(v_x)", -0.25),
            ("sign(v_x) + sign(0) + sign(x)", 0.0),
            ("atan_folded(y, x)", 1.5f64.atan()),
            ("atan_folded(y, x - 2)", std::f64::consts::FRAC_PI_2),
            ("atan_folded(-y, 0)", -std::f64::consts::FRAC_PI_2),
            ("atan_folded(0, 0)", 0.0),
        ] {
            let got = value(text, v);
            assert!(
                (got - expected).abs() <= 1e-15 * expected.abs().max(1.0),
                "{text}: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn rejects_what_is_not_an_expression() {
        for bad in [
            "x + * y",
            "x + z",
            "sin(x, y)",
            "tan(x)",
            "(x + y",
            "x)",
            "x $ y",
            "",
            "1.2.3",
        ] {
            assert!(parse(bad, &resolve).is_err(), "{bad} parsed");
        }
    }

    /// The dual evaluation gives the derivative of every function, checked
    /// against central differences of the `f64` evaluation.
    #[test]
    fn dual_derivatives_match_differences() {
        for text in [
            "sin(x)*cos(y) + sqrt(x^2 + v_x^2)",
            "atan2(-y, x) + atan2(x, -y)",
            "atan_folded(x*y, v_x + x)",
            "x*abs(y - 2*x) + sign(y)*v_x",
            "(x^2 + y^2)^(1/3) + (x^2 + 1)^y + y^-2",
            "1/2*x*(1 - cos(2*atan2(y, v_x)))",
        ] {
            let e = parse(text, &resolve).unwrap();
            for point in [[0.7, -0.4, 1.3], [-1.1, 0.9, 0.35]] {
                for k in 0..3 {
                    let duals: Vec<Dual64> = (0..3)
                        .map(|i| {
                            let d = Dual64::from(point[i]);
                            if i == k { d.derivative() } else { d }
                        })
                        .collect();
                    let d = e.eval(&duals);
                    let h = 1e-6;
                    let (mut a, mut b) = (point, point);
                    a[k] += h;
                    b[k] -= h;
                    let fd = (e.eval(&a) - e.eval(&b)) / (2.0 * h);
                    assert!(
                        (d.re - e.eval(&point)).abs() <= 1e-15 * d.re.abs().max(1.0),
                        "{text}: value"
                    );
                    assert!(
                        (d.eps - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                        "{text}: d/d{} = {} by duals, {fd} by differences",
                        NAMES[k],
                        d.eps
                    );
                }
            }
        }
    }

    #[test]
    fn sign_and_abs_at_zero() {
        let e = parse("abs(x) + sign(x)", &resolve).unwrap();
        let d = e.eval(&[
            Dual64::from(0.0).derivative(),
            Dual64::from(0.0),
            Dual64::from(0.0),
        ]);
        assert_eq!((d.re, d.eps), (0.0, 0.0));
    }
}
