//! A syntax check of the spec's expressions, so that a typo is reported with
//! its exact column before any algebra runs.
//!
//! This only checks: it recognises the grammar Symbolica reads for these
//! expressions (numbers, names, `+ - * / ^`, parentheses, calls `f(a, b)`),
//! checks every name and function against what the context allows, and
//! builds nothing. The algebra is Symbolica's (crate `boxfish-codegen`).

use std::ops::Range;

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

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num,
    Name(String),
    Op(char),
    Open,
    Close,
    Comma,
    End,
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
            if s.matches('.').count() > 1 {
                return Err(ExprError {
                    span: start..i,
                    message: format!("malformed number `{s}`"),
                    unknown_name: None,
                });
            }
            out.push((Tok::Num, start..i));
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

struct Parser<'a> {
    toks: Vec<(Tok, Range<usize>)>,
    pos: usize,
    ctx: &'a Context<'a>,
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

    fn expr(&mut self) -> Result<(), ExprError> {
        self.term()?;
        while matches!(self.peek().0, Tok::Op('+') | Tok::Op('-')) {
            self.next();
            self.term()?;
        }
        Ok(())
    }

    fn term(&mut self) -> Result<(), ExprError> {
        self.unary()?;
        while matches!(self.peek().0, Tok::Op('*') | Tok::Op('/')) {
            self.next();
            self.unary()?;
        }
        Ok(())
    }

    fn unary(&mut self) -> Result<(), ExprError> {
        if matches!(self.peek().0, Tok::Op('-') | Tok::Op('+')) {
            self.next();
            return self.unary();
        }
        self.primary()?;
        if matches!(self.peek().0, Tok::Op('^')) {
            self.next();
            self.unary()?;
        }
        Ok(())
    }

    fn primary(&mut self) -> Result<(), ExprError> {
        let (tok, span) = self.peek().clone();
        match tok {
            Tok::Num => {
                self.next();
                Ok(())
            }
            Tok::Open => {
                self.next();
                self.expr()?;
                match self.next() {
                    (Tok::Close, _) => Ok(()),
                    (_, s) => Err(self.fail(span.start..s.end, "this `(` is never closed")),
                }
            }
            Tok::Name(name) => {
                self.next();
                if matches!(self.peek().0, Tok::Open) {
                    self.next();
                    let mut args = 1;
                    self.expr()?;
                    while matches!(self.peek().0, Tok::Comma) {
                        self.next();
                        self.expr()?;
                        args += 1;
                    }
                    let close = self.next();
                    if close.0 != Tok::Close {
                        return Err(self.fail(
                            close.1,
                            format!("expected `,` or `)` in the call of `{name}`"),
                        ));
                    }
                    match self.ctx.functions.iter().find(|(f, _)| *f == name) {
                        None => Err(ExprError {
                            span,
                            message: format!("unknown function `{name}`"),
                            unknown_name: Some(name),
                        }),
                        Some((_, n)) if *n != args => Err(self.fail(
                            span.start..close.1.end,
                            format!("`{name}` takes {n} argument(s), found {args}"),
                        )),
                        Some(_) => Ok(()),
                    }
                } else if (self.ctx.is_variable)(&name) {
                    Ok(())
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
}

/// Check an expression's syntax and names.
pub fn check(text: &str, ctx: &Context<'_>) -> Result<(), ExprError> {
    let toks = lex(text)?;
    let mut p = Parser { toks, pos: 0, ctx };
    p.expr()?;
    let (tok, span) = p.peek().clone();
    if tok != Tok::End {
        let what = match tok {
            Tok::Close => "an unmatched `)`".to_string(),
            _ => "an operator".to_string(),
        };
        return Err(p.fail(span, format!("expected {what} here")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx_check(text: &str) -> Result<(), ExprError> {
        let vars = |n: &str| ["x", "y", "v_x"].contains(&n);
        let ctx = Context {
            is_variable: &vars,
            functions: &[("sin", 1), ("atan2", 2)],
        };
        check(text, &ctx)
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
    }
}
