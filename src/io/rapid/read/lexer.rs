//! The RAPID subset's tokens: names (at most 32 characters), numbers, strings (at most 80),
//! symbols; printable ASCII only, comments and RoboDK's `%%%` header skipped.

use thiserror::Error;

use crate::core::Real;

/// A module that is not in the subset, with the line (1-based).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("line {line}: {message}")]
pub struct ReadError {
    /// The line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Whether `s` is a RAPID identifier: a letter, then letters, digits or `_`, at most 32.
pub fn is_identifier(s: &str) -> bool {
    s.len() <= 32
        && s.starts_with(|c: char| c.is_ascii_alphabetic())
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    /// A name.
    Ident(String),
    /// A number.
    Num(Real),
    /// A string.
    Str(String),
    /// A symbol.
    Sym(&'static str),
}

pub(super) fn err(line: usize, message: impl Into<String>) -> ReadError {
    ReadError {
        line,
        message: message.into(),
    }
}

/// Where the number starting at `k` ends: digits and points, then an optional exponent.
fn number_end(chars: &[char], mut k: usize) -> usize {
    while k < chars.len() && (chars[k].is_ascii_digit() || chars[k] == '.') {
        k += 1;
    }
    if k < chars.len() && (chars[k] == 'E' || chars[k] == 'e') {
        k += 1;
        if k < chars.len() && (chars[k] == '+' || chars[k] == '-') {
            k += 1;
        }
        while k < chars.len() && chars[k].is_ascii_digit() {
            k += 1;
        }
    }
    k
}

/// The one-character symbol `c`, if RAPID has it.
fn symbol(c: char) -> Option<&'static str> {
    const SYMBOLS: &str = ",;[]()\\-+*/:=.<>";
    let i = SYMBOLS.find(c)?;
    Some(&SYMBOLS[i..i + 1])
}

pub(super) fn tokenize(text: &str) -> Result<Vec<(usize, Tok)>, ReadError> {
    let mut out = Vec::new();
    let mut in_header = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        if let Some(c) = raw
            .chars()
            .find(|c| !c.is_ascii() || (c.is_control() && *c != '\t'))
        {
            return Err(err(line, format!("character {c:?} is not printable ASCII")));
        }
        // RoboDK's optional `%%%` header above the module.
        if raw.trim() == "%%%" {
            in_header = !in_header;
            continue;
        }
        if in_header {
            continue;
        }
        let chars: Vec<char> = raw.chars().collect();
        let mut k = 0;
        while k < chars.len() {
            let c = chars[k];
            if c.is_whitespace() {
                k += 1;
            } else if c == '!' {
                break;
            } else if c == '"' {
                let end = chars[k + 1..]
                    .iter()
                    .position(|&d| d == '"')
                    .ok_or_else(|| err(line, "a string is not closed on its line"))?;
                let s: String = chars[k + 1..k + 1 + end].iter().collect();
                if s.len() > 80 {
                    return Err(err(
                        line,
                        format!("a string of {} characters: RAPID allows 80", s.len()),
                    ));
                }
                out.push((line, Tok::Str(s)));
                k += end + 2;
            } else if c.is_ascii_alphabetic() {
                let start = k;
                while k < chars.len() && (chars[k].is_ascii_alphanumeric() || chars[k] == '_') {
                    k += 1;
                }
                let s: String = chars[start..k].iter().collect();
                if s.len() > 32 {
                    return Err(err(
                        line,
                        format!("name `{s}` has {} characters: RAPID allows 32", s.len()),
                    ));
                }
                out.push((line, Tok::Ident(s)));
            } else if c.is_ascii_digit()
                || (c == '.' && chars.get(k + 1).is_some_and(char::is_ascii_digit))
            {
                let start = k;
                k = number_end(&chars, k);
                let s: String = chars[start..k].iter().collect();
                let v: Real = s
                    .parse()
                    .map_err(|_| err(line, format!("`{s}` is not a number")))?;
                out.push((line, Tok::Num(v)));
            } else if c == ':' && chars.get(k + 1) == Some(&'=') {
                out.push((line, Tok::Sym(":=")));
                k += 2;
            } else {
                let sym =
                    symbol(c).ok_or_else(|| err(line, format!("unexpected character `{c}`")))?;
                out.push((line, Tok::Sym(sym)));
                k += 1;
            }
        }
    }
    Ok(out)
}
