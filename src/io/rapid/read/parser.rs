//! The RAPID subset's parser: a cursor over the tokens, literal values, plain arguments, and the
//! checks on lists, numbers and quaternions.

use super::lexer::{err, ReadError, Tok};
use crate::core::{Real, UnitQuaternion};

/// A literal value.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Lit {
    Num(Real),
    Bool(bool),
    Str(String),
    List(Vec<Lit>),
}

/// A cursor over a module's tokens.
pub(super) struct Parser {
    pub(super) toks: Vec<(usize, Tok)>,
    pub(super) pos: usize,
    pub(super) last_line: usize,
}

impl Parser {
    pub(super) fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.1)
    }
    pub(super) fn line(&self) -> usize {
        self.toks.get(self.pos).map_or(self.last_line, |t| t.0)
    }
    pub(super) fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).map(|t| t.1.clone());
        self.pos += 1;
        t
    }
    pub(super) fn ident(&mut self, what: &str) -> Result<String, ReadError> {
        let line = self.line();
        match self.next() {
            Some(Tok::Ident(s)) => Ok(s),
            other => Err(err(
                line,
                format!("expected {what}, found {}", show(other.as_ref())),
            )),
        }
    }
    pub(super) fn keyword(&mut self, kw: &str) -> Result<(), ReadError> {
        let line = self.line();
        match self.next() {
            Some(Tok::Ident(s)) if s.eq_ignore_ascii_case(kw) => Ok(()),
            other => Err(err(
                line,
                format!("expected {kw}, found {}", show(other.as_ref())),
            )),
        }
    }
    pub(super) fn sym(&mut self, s: &'static str) -> Result<(), ReadError> {
        let line = self.line();
        match self.next() {
            Some(Tok::Sym(x)) if x == s => Ok(()),
            other => Err(err(
                line,
                format!(
                    "expected `{s}`, found {}{}",
                    show(other.as_ref()),
                    if s == ";" {
                        " (every statement ends with `;`)"
                    } else {
                        ""
                    }
                ),
            )),
        }
    }
    pub(super) fn is_sym(&self, s: &str) -> bool {
        matches!(self.peek(), Some(Tok::Sym(x)) if *x == s)
    }
    pub(super) fn is_kw(&self, kw: &str) -> bool {
        matches!(self.peek(), Some(Tok::Ident(x)) if x.eq_ignore_ascii_case(kw))
    }

    pub(super) fn literal(&mut self) -> Result<Lit, ReadError> {
        let line = self.line();
        match self.next() {
            Some(Tok::Sym("[")) => {
                let mut items = vec![self.literal()?];
                while self.is_sym(",") {
                    self.pos += 1;
                    items.push(self.literal()?);
                }
                self.sym("]")?;
                Ok(Lit::List(items))
            }
            Some(Tok::Sym("-")) => match self.next() {
                Some(Tok::Num(v)) => self.plain(line, -v),
                other => Err(err(line, format!("expected a number after `-`, found {}", show(other.as_ref())))),
            },
            Some(Tok::Num(v)) => self.plain(line, v),
            Some(Tok::Str(s)) => Ok(Lit::Str(s)),
            Some(Tok::Ident(s)) if s.eq_ignore_ascii_case("TRUE") => Ok(Lit::Bool(true)),
            Some(Tok::Ident(s)) if s.eq_ignore_ascii_case("FALSE") => Ok(Lit::Bool(false)),
            Some(Tok::Ident(s)) => Err(err(
                line,
                format!("`{s}` in a value: expressions and references are not accepted, only literal values"),
            )),
            other => Err(err(line, format!("expected a value, found {}", show(other.as_ref())))),
        }
    }

    /// A number not followed by an operator.
    fn plain(&self, line: usize, v: Real) -> Result<Lit, ReadError> {
        if matches!(self.peek(), Some(Tok::Sym("+" | "-" | "*" | "/"))) {
            return Err(err(
                line,
                "expressions are not accepted: write the value as a literal",
            ));
        }
        Ok(Lit::Num(v))
    }

    /// A plain argument: one name, then `,` `;` or `\`. A call (`Offs(...)`) or an expression is
    /// refused.
    pub(super) fn argument(&mut self, what: &str) -> Result<String, ReadError> {
        let line = self.line();
        let name = self.ident(what)?;
        if self.is_sym("(") {
            return Err(err(
                line,
                format!("`{name}(...)` as the {what}: function calls such as Offs and RelTool are not accepted; declare the target as a CONST robtarget"),
            ));
        }
        if !(self.is_sym(",") || self.is_sym(";") || self.is_sym("\\")) {
            return Err(err(
                line,
                format!(
                    "the {what} `{name}` is followed by {}: expressions are not accepted",
                    show(self.peek())
                ),
            ));
        }
        Ok(name)
    }

    pub(super) fn number(&mut self, what: &str) -> Result<Real, ReadError> {
        let line = self.line();
        match self.literal()? {
            Lit::Num(v) => Ok(v),
            _ => Err(err(line, format!("{what} must be a number"))),
        }
    }
}

pub(super) fn show(t: Option<&Tok>) -> String {
    match t {
        None => "the end of the file".into(),
        Some(Tok::Ident(s)) => format!("`{s}`"),
        Some(Tok::Num(v)) => format!("`{v}`"),
        Some(Tok::Str(s)) => format!("\"{s}\""),
        Some(Tok::Sym(s)) => format!("`{s}`"),
    }
}

pub(super) fn nums(l: &Lit, n: usize, what: &str, line: usize) -> Result<Vec<Real>, ReadError> {
    match l {
        Lit::List(v) if v.len() == n => v
            .iter()
            .map(|x| match x {
                Lit::Num(a) => Ok(*a),
                _ => Err(err(line, format!("{what}: expected {n} numbers"))),
            })
            .collect(),
        _ => Err(err(line, format!("{what}: expected [{n} numbers]"))),
    }
}

pub(super) fn list<'a>(
    l: &'a Lit,
    n: usize,
    what: &str,
    line: usize,
) -> Result<&'a [Lit], ReadError> {
    match l {
        Lit::List(v) if v.len() == n => Ok(v),
        _ => Err(err(line, format!("{what}: expected a list of {n} items"))),
    }
}

pub(super) fn quaternion(v: &[Real], what: &str, line: usize) -> Result<UnitQuaternion, ReadError> {
    let norm = v.iter().map(|x| x * x).sum::<Real>().sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return Err(err(
            line,
            format!(
                "{what}: the quaternion's norm is {norm:.6}; the controller needs 1 within 1e-3"
            ),
        ));
    }
    Ok(UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        v[0], v[1], v[2], v[3],
    )))
}
