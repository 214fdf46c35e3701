//! A reader for the RAPID subset the exporter writes: one `MODULE` with declared literal data
//! (`robtarget`, `speeddata`, `zonedata`, `tooldata`, `wobjdata`), then `PROC`s made of `MoveL` /
//! `MoveJ` (target, speed, zone, tool and `\WObj`), `SetDO`, `WaitTime`, `AccSet`, `ConfL` /
//! `ConfJ` and calls of other routines. Anything else (`Offs`, `RelTool`, `MoveC`, expressions,
//! optional move arguments, other data types) is refused with its line. It doubles as the
//! structural check of exported modules: balanced `MODULE`/`PROC`, every statement ending in `;`,
//! data declared before the routines and before use, unique names, unit quaternions, speeds
//! within the arm's, strings of at most 80 characters, ASCII only.

use thiserror::Error;

use super::{Speed, Step, Target, Tool, Wobj, Zone};
use crate::core::hardware::kinematics::Confdata;
use crate::core::{Real, UnitQuaternion};

/// A module that is not in the subset, with the line (1-based).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("line {line}: {message}")]
pub struct ReadError {
    /// The line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// A statement with its line.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// 1-based line number.
    pub line: usize,
    /// The statement (`Step::Move` names the tool and work object through the module's).
    pub step: Step,
    /// For moves: the tool and work object named.
    pub tool: Option<(String, String)>,
}

/// A routine as read.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadRoutine {
    /// Its name.
    pub name: String,
    /// Its line.
    pub line: usize,
    /// Its statements.
    pub body: Vec<Line>,
}

/// A module as read.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadModule {
    /// Its name.
    pub name: String,
    /// Declared tools.
    pub tools: Vec<Tool>,
    /// Declared work objects.
    pub wobjs: Vec<Wobj>,
    /// Declared targets, with their lines.
    pub targets: Vec<(usize, Target)>,
    /// Declared speeds (the predefined ones used are added).
    pub speeds: Vec<Speed>,
    /// Declared zones (the predefined ones used are added).
    pub zones: Vec<Zone>,
    /// Routines.
    pub routines: Vec<ReadRoutine>,
}

impl ReadModule {
    /// A declared target by name (case-insensitive).
    pub fn target(&self, name: &str) -> Option<&(usize, Target)> {
        self.targets
            .iter()
            .find(|t| t.1.name.eq_ignore_ascii_case(name))
    }
    /// A speed by name (declared or predefined).
    pub fn speed(&self, name: &str) -> Option<&Speed> {
        self.speeds
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(name))
    }
    /// A zone by name (declared or predefined; `fine` is radius 0).
    pub fn zone(&self, name: &str) -> Option<&Zone> {
        self.zones
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(name))
    }
}

/// Whether `s` is a RAPID identifier: a letter, then letters, digits or `_`, at most 32.
pub fn is_identifier(s: &str) -> bool {
    s.len() <= 32
        && s.starts_with(|c: char| c.is_ascii_alphabetic())
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The predefined speeds (TCP mm/s); `vmax` is the arm's maximum.
fn predefined_speed(name: &str, max_speed: Real) -> Option<Real> {
    let lower = name.to_ascii_lowercase();
    if lower == "vmax" {
        return Some(max_speed);
    }
    const V: [u32; 25] = [
        5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800, 1000, 1500, 2000,
        2500, 3000, 4000, 5000, 6000, 7000,
    ];
    let v: u32 = lower.strip_prefix('v')?.parse().ok()?;
    V.contains(&v).then(|| Real::from(v) * 1e-3)
}

/// The predefined zones (TCP radius, m); `fine` is a stop point (0).
fn predefined_zone(name: &str) -> Option<Real> {
    let lower = name.to_ascii_lowercase();
    if lower == "fine" {
        return Some(0.0);
    }
    if lower == "z0" {
        return Some(0.3e-3);
    }
    const Z: [u32; 13] = [1, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 150, 200];
    let z: u32 = lower.strip_prefix('z')?.parse().ok()?;
    Z.contains(&z).then(|| Real::from(z) * 1e-3)
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Num(Real),
    Str(String),
    Sym(&'static str),
}

fn err(line: usize, message: impl Into<String>) -> ReadError {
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

fn tokenize(text: &str) -> Result<Vec<(usize, Tok)>, ReadError> {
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

/// A literal value.
#[derive(Debug, Clone, PartialEq)]
enum Lit {
    Num(Real),
    Bool(bool),
    Str(String),
    List(Vec<Lit>),
}

struct Parser {
    toks: Vec<(usize, Tok)>,
    pos: usize,
    last_line: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.1)
    }
    fn line(&self) -> usize {
        self.toks.get(self.pos).map_or(self.last_line, |t| t.0)
    }
    fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).map(|t| t.1.clone());
        self.pos += 1;
        t
    }
    fn ident(&mut self, what: &str) -> Result<String, ReadError> {
        let line = self.line();
        match self.next() {
            Some(Tok::Ident(s)) => Ok(s),
            other => Err(err(
                line,
                format!("expected {what}, found {}", show(other.as_ref())),
            )),
        }
    }
    fn keyword(&mut self, kw: &str) -> Result<(), ReadError> {
        let line = self.line();
        match self.next() {
            Some(Tok::Ident(s)) if s.eq_ignore_ascii_case(kw) => Ok(()),
            other => Err(err(
                line,
                format!("expected {kw}, found {}", show(other.as_ref())),
            )),
        }
    }
    fn sym(&mut self, s: &'static str) -> Result<(), ReadError> {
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
    fn is_sym(&self, s: &str) -> bool {
        matches!(self.peek(), Some(Tok::Sym(x)) if *x == s)
    }
    fn is_kw(&self, kw: &str) -> bool {
        matches!(self.peek(), Some(Tok::Ident(x)) if x.eq_ignore_ascii_case(kw))
    }

    fn literal(&mut self) -> Result<Lit, ReadError> {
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
    fn argument(&mut self, what: &str) -> Result<String, ReadError> {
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

    fn number(&mut self, what: &str) -> Result<Real, ReadError> {
        let line = self.line();
        match self.literal()? {
            Lit::Num(v) => Ok(v),
            _ => Err(err(line, format!("{what} must be a number"))),
        }
    }
}

fn show(t: Option<&Tok>) -> String {
    match t {
        None => "the end of the file".into(),
        Some(Tok::Ident(s)) => format!("`{s}`"),
        Some(Tok::Num(v)) => format!("`{v}`"),
        Some(Tok::Str(s)) => format!("\"{s}\""),
        Some(Tok::Sym(s)) => format!("`{s}`"),
    }
}

fn nums(l: &Lit, n: usize, what: &str, line: usize) -> Result<Vec<Real>, ReadError> {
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

fn list<'a>(l: &'a Lit, n: usize, what: &str, line: usize) -> Result<&'a [Lit], ReadError> {
    match l {
        Lit::List(v) if v.len() == n => Ok(v),
        _ => Err(err(line, format!("{what}: expected a list of {n} items"))),
    }
}

fn quaternion(v: &[Real], what: &str, line: usize) -> Result<UnitQuaternion, ReadError> {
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

/// Reads a module. `max_speed` (m/s) bounds declared speeds and stands for `vmax`.
pub fn read_module(text: &str, max_speed: Real) -> Result<ReadModule, ReadError> {
    let toks = tokenize(text)?;
    let last_line = text.lines().count().max(1);
    let mut p = Parser {
        toks,
        pos: 0,
        last_line,
    };
    p.keyword("MODULE")?;
    let name = p.ident("the module's name")?;
    if p.is_sym("(") {
        p.pos += 1;
        while !p.is_sym(")") {
            if p.next().is_none() {
                return Err(err(last_line, "the module's attributes are not closed"));
            }
        }
        p.pos += 1;
    }
    let mut m = ReadModule {
        name,
        tools: Vec::new(),
        wobjs: Vec::new(),
        targets: Vec::new(),
        speeds: Vec::new(),
        zones: Vec::new(),
        routines: Vec::new(),
    };
    let mut names: Vec<String> = vec![m.name.clone()];
    let declare = |names: &mut Vec<String>, n: &str, line: usize| -> Result<(), ReadError> {
        if names.iter().any(|x| x.eq_ignore_ascii_case(n)) {
            return Err(err(
                line,
                format!("`{n}` is declared twice (names are case-insensitive)"),
            ));
        }
        names.push(n.to_string());
        Ok(())
    };
    loop {
        let line = p.line();
        if p.is_kw("ENDMODULE") {
            p.pos += 1;
            if let Some(t) = p.peek() {
                return Err(err(p.line(), format!("{} after ENDMODULE", show(Some(t)))));
            }
            break;
        }
        if p.peek().is_none() {
            return Err(err(last_line, "the module ends without ENDMODULE"));
        }
        if p.is_kw("PROC") {
            p.pos += 1;
            let rname = p.ident("the routine's name")?;
            declare(&mut names, &rname, line)?;
            p.sym("(")?;
            p.sym(")")?;
            let body = read_body(&mut p)?;
            m.routines.push(ReadRoutine {
                name: rname,
                line,
                body,
            });
            continue;
        }
        let mut kw = p.ident("a declaration, PROC or ENDMODULE")?;
        if kw.eq_ignore_ascii_case("LOCAL") {
            kw = p.ident("CONST, PERS or VAR")?;
        }
        let storage = kw.to_ascii_uppercase();
        if !["CONST", "PERS", "VAR"].contains(&storage.as_str()) {
            return Err(err(
                line,
                format!("`{kw}` is not accepted here: only data declarations, PROC routines and ENDMODULE"),
            ));
        }
        if !m.routines.is_empty() {
            return Err(err(
                line,
                "data declared after a routine: RAPID needs all data first",
            ));
        }
        let ty = p.ident("a data type")?;
        let dname = p.ident("the data's name")?;
        p.sym(":=")?;
        let value = p.literal()?;
        p.sym(";")?;
        declare(&mut names, &dname, line)?;
        match ty.to_ascii_lowercase().as_str() {
            "robtarget" => {
                let parts = list(&value, 4, "robtarget", line)?;
                let pos = nums(&parts[0], 3, "robtarget position", line)?;
                let q = nums(&parts[1], 4, "robtarget orientation", line)?;
                let cf = nums(&parts[2], 4, "robtarget configuration", line)?;
                nums(&parts[3], 6, "robtarget external axes", line)?;
                let rotation = quaternion(&q, &dname, line)?;
                let conf = Confdata {
                    cf1: cf[0] as i32,
                    cf4: cf[1] as i32,
                    cf6: cf[2] as i32,
                    cfx: cf[3] as i32,
                };
                m.targets.push((
                    line,
                    Target {
                        name: dname,
                        position: [pos[0] * 1e-3, pos[1] * 1e-3, pos[2] * 1e-3],
                        rotation,
                        conf,
                    },
                ));
            }
            "speeddata" => {
                let v = nums(&value, 4, "speeddata", line)?;
                if !(v[0] > 0.0 && v[0] <= max_speed * 1e3 + 1e-6) {
                    return Err(err(
                        line,
                        format!("{dname}: TCP speed {} mm/s is outside (0, {}] mm/s, the arm's maximum", v[0], max_speed * 1e3),
                    ));
                }
                m.speeds.push(Speed {
                    name: dname,
                    tcp: v[0] * 1e-3,
                });
            }
            "zonedata" => {
                let parts = list(&value, 7, "zonedata", line)?;
                let fine = matches!(parts[0], Lit::Bool(true));
                let r = match &parts[1] {
                    Lit::Num(r) if *r >= 0.0 => *r,
                    _ => return Err(err(line, format!("{dname}: pzone_tcp must be a number >= 0"))),
                };
                m.zones.push(Zone {
                    name: dname,
                    radius: if fine { 0.0 } else { r * 1e-3 },
                });
            }
            "tooldata" => {
                if storage != "PERS" {
                    return Err(err(line, format!("{dname}: a tool must be declared PERS")));
                }
                let parts = list(&value, 3, "tooldata", line)?;
                let frame = list(&parts[1], 2, "tooldata tframe", line)?;
                let pos = nums(&frame[0], 3, "tooldata TCP", line)?;
                quaternion(&nums(&frame[1], 4, "tooldata orientation", line)?, &dname, line)?;
                let load = list(&parts[2], 6, "tooldata load", line)?;
                let mass = match load[0] {
                    Lit::Num(v) if v > 0.0 => v,
                    _ => return Err(err(line, format!("{dname}: the load's mass must be positive"))),
                };
                let cog = nums(&load[1], 3, "tooldata centre of gravity", line)?;
                m.tools.push(Tool {
                    name: dname,
                    tcp: [pos[0] * 1e-3, pos[1] * 1e-3, pos[2] * 1e-3],
                    mass,
                    cog: [cog[0] * 1e-3, cog[1] * 1e-3, cog[2] * 1e-3],
                });
            }
            "wobjdata" => {
                if storage != "PERS" {
                    return Err(err(line, format!("{dname}: a work object must be declared PERS")));
                }
                let parts = list(&value, 5, "wobjdata", line)?;
                let uframe = list(&parts[3], 2, "wobjdata uframe", line)?;
                let pos = nums(&uframe[0], 3, "wobjdata uframe position", line)?;
                let rot = quaternion(&nums(&uframe[1], 4, "wobjdata uframe orientation", line)?, &dname, line)?;
                let oframe = list(&parts[4], 2, "wobjdata oframe", line)?;
                let opos = nums(&oframe[0], 3, "wobjdata oframe position", line)?;
                let orot = quaternion(&nums(&oframe[1], 4, "wobjdata oframe orientation", line)?, &dname, line)?;
                if opos.iter().any(|v| v.abs() > 1e-9) || orot.angle() > 1e-6 {
                    return Err(err(line, format!("{dname}: an object frame other than the identity is not accepted")));
                }
                m.wobjs.push(Wobj {
                    name: dname,
                    position: [pos[0] * 1e-3, pos[1] * 1e-3, pos[2] * 1e-3],
                    rotation: rot,
                });
            }
            other => {
                return Err(err(
                    line,
                    format!("data of type `{other}` are not accepted (robtarget, speeddata, zonedata, tooldata, wobjdata)"),
                ))
            }
        }
    }
    resolve(&mut m, max_speed)?;
    Ok(m)
}

fn read_body(p: &mut Parser) -> Result<Vec<Line>, ReadError> {
    let mut body = Vec::new();
    loop {
        let line = p.line();
        if p.peek().is_none() {
            return Err(err(p.last_line, "the routine ends without ENDPROC"));
        }
        let word = p.ident("an instruction or ENDPROC")?;
        let w = word.to_ascii_lowercase();
        let step = match w.as_str() {
            "endproc" => return Ok(body),
            "movel" | "movej" => {
                if p.is_sym("\\") {
                    p.pos += 1;
                    let opt = p.ident("an optional argument")?;
                    return Err(err(
                        line,
                        format!("the optional argument \\{opt} is not accepted"),
                    ));
                }
                let target = p.argument("target")?;
                p.sym(",")?;
                let speed = p.argument("speed")?;
                if p.is_sym("\\") {
                    p.pos += 1;
                    let opt = p.ident("an optional argument")?;
                    return Err(err(line, format!("the optional argument \\{opt} is not accepted (speeds come from the declared speeddata)")));
                }
                p.sym(",")?;
                let zone = p.argument("zone")?;
                if p.is_sym("\\") {
                    p.pos += 1;
                    let opt = p.ident("an optional argument")?;
                    return Err(err(
                        line,
                        format!("the optional argument \\{opt} is not accepted"),
                    ));
                }
                p.sym(",")?;
                let tool = p.argument("tool")?;
                let mut wobj = "wobj0".to_string();
                if p.is_sym("\\") {
                    p.pos += 1;
                    let opt = p.ident("an optional argument")?;
                    if !opt.eq_ignore_ascii_case("WObj") {
                        return Err(err(
                            line,
                            format!("the optional argument \\{opt} is not accepted"),
                        ));
                    }
                    p.sym(":=")?;
                    wobj = p.argument("work object")?;
                }
                p.sym(";")?;
                body.push(Line {
                    line,
                    step: Step::Move {
                        linear: w == "movel",
                        target,
                        speed,
                        zone,
                    },
                    tool: Some((tool, wobj)),
                });
                continue;
            }
            "setdo" => {
                let signal = p.argument("signal")?;
                p.sym(",")?;
                let v = p.number("SetDO's value")?;
                p.sym(";")?;
                if v != 0.0 && v != 1.0 {
                    return Err(err(
                        line,
                        format!("SetDO {signal}, {v}: a digital output is 0 or 1"),
                    ));
                }
                Step::SetDo {
                    signal,
                    value: v as u8,
                }
            }
            "waittime" => {
                let t = p.number("WaitTime")?;
                p.sym(";")?;
                if !(t >= 0.0 && t.is_finite()) {
                    return Err(err(line, format!("WaitTime {t}: a time is a number >= 0")));
                }
                Step::Wait(t)
            }
            "accset" => {
                let a = p.number("AccSet's acceleration")?;
                p.sym(",")?;
                let r = p.number("AccSet's ramp")?;
                p.sym(";")?;
                if !(20.0..=100.0).contains(&a) || !(10.0..=100.0).contains(&r) {
                    return Err(err(
                        line,
                        format!("AccSet {a}, {r}: RAPID needs 20-100 and 10-100 percent"),
                    ));
                }
                Step::AccSet(a, r)
            }
            "confl" | "confj" => {
                p.sym("\\")?;
                let v = p.ident("On or Off")?;
                p.sym(";")?;
                let on = if v.eq_ignore_ascii_case("On") {
                    true
                } else if v.eq_ignore_ascii_case("Off") {
                    false
                } else {
                    return Err(err(line, format!("{word} \\{v}: expected \\On or \\Off")));
                };
                Step::Conf {
                    linear: w == "confl",
                    on,
                }
            }
            _ => {
                if p.is_sym(";") {
                    p.pos += 1;
                    Step::Call(word)
                } else {
                    return Err(err(
                        line,
                        format!("`{word}` is not accepted: the reader takes MoveL, MoveJ, SetDO, WaitTime, AccSet, ConfL, ConfJ and calls of routines without arguments"),
                    ));
                }
            }
        };
        body.push(Line {
            line,
            step,
            tool: None,
        });
    }
}

/// Every name a routine uses is declared (or predefined); predefined speeds and zones used are
/// added to the module's lists.
fn resolve(m: &mut ReadModule, max_speed: Real) -> Result<(), ReadError> {
    let routines = m.routines.clone();
    for r in &routines {
        for l in &r.body {
            if let Step::Move {
                target,
                speed,
                zone,
                ..
            } = &l.step
            {
                if m.target(target).is_none() {
                    return Err(err(
                        l.line,
                        format!(
                            "target `{target}` is not declared as a robtarget before the routines"
                        ),
                    ));
                }
                if m.speed(speed).is_none() {
                    let v = predefined_speed(speed, max_speed).ok_or_else(|| {
                        err(
                            l.line,
                            format!(
                                "speed `{speed}` is neither declared nor a predefined speeddata"
                            ),
                        )
                    })?;
                    m.speeds.push(Speed {
                        name: speed.clone(),
                        tcp: v,
                    });
                }
                if m.zone(zone).is_none() {
                    let z = predefined_zone(zone).ok_or_else(|| {
                        err(
                            l.line,
                            format!("zone `{zone}` is neither declared nor a predefined zonedata"),
                        )
                    })?;
                    m.zones.push(Zone {
                        name: zone.clone(),
                        radius: z,
                    });
                }
                if let Some((tool, wobj)) = &l.tool {
                    if !tool.eq_ignore_ascii_case("tool0")
                        && !m.tools.iter().any(|t| t.name.eq_ignore_ascii_case(tool))
                    {
                        return Err(err(
                            l.line,
                            format!("tool `{tool}` is not declared as a PERS tooldata"),
                        ));
                    }
                    if !wobj.eq_ignore_ascii_case("wobj0")
                        && !m.wobjs.iter().any(|t| t.name.eq_ignore_ascii_case(wobj))
                    {
                        return Err(err(
                            l.line,
                            format!("work object `{wobj}` is not declared as a PERS wobjdata"),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The structural check of a written module: it reads (see the module's docs), and every
/// routine it calls is one of its own or in `known`.
pub fn check_module(text: &str, max_speed: Real) -> Result<ReadModule, ReadError> {
    check_module_with(text, max_speed, &[])
}

/// [`check_module`] with routines of other modules that calls may name.
pub fn check_module_with(
    text: &str,
    max_speed: Real,
    known: &[String],
) -> Result<ReadModule, ReadError> {
    let m = read_module(text, max_speed)?;
    for r in &m.routines {
        for l in &r.body {
            if let Step::Call(name) = &l.step {
                let own = m.routines.iter().any(|x| x.name.eq_ignore_ascii_case(name));
                if !own && !known.iter().any(|k| k.eq_ignore_ascii_case(name)) {
                    return Err(err(l.line, format!("routine `{name}` is not defined")));
                }
            }
        }
    }
    Ok(m)
}
