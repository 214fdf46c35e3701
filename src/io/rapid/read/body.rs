//! A routine's statements: `MoveL` / `MoveJ` with their arguments, `SetDO`, `WaitTime`,
//! `AccSet`, `PathAccLim`, `ConfL` / `ConfJ`, and calls of other routines without arguments.

use super::lexer::{err, ReadError};
use super::module::Line;
use super::parser::Parser;
use crate::core::Real;
use crate::io::rapid::routine::PATH_ACC_MIN;
use crate::io::rapid::Step;

/// The statements of a routine up to its `ENDPROC`.
pub(super) fn read_body(p: &mut Parser) -> Result<Vec<Line>, ReadError> {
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
                body.push(read_move(p, line, w == "movel")?);
                continue;
            }
            "setdo" | "waittime" | "accset" | "confl" | "confj" => read_setting(p, &word, line)?,
            "pathacclim" => read_path_acc_lim(p, line)?,
            _ => {
                if p.is_sym(";") {
                    p.pos += 1;
                    Step::Call(word)
                } else {
                    return Err(err(
                        line,
                        format!("`{word}` is not accepted: the reader takes MoveL, MoveJ, SetDO, WaitTime, AccSet, PathAccLim, ConfL, ConfJ and calls of routines without arguments"),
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

/// A `MoveL` or `MoveJ` (`linear`) on `line`: target, speed, zone, tool and an optional
/// `\WObj`; any other optional argument is refused.
fn read_move(p: &mut Parser, line: usize, linear: bool) -> Result<Line, ReadError> {
    no_option(p, line, "")?;
    let target = p.argument("target")?;
    p.sym(",")?;
    let speed = p.argument("speed")?;
    no_option(p, line, " (speeds come from the declared speeddata)")?;
    p.sym(",")?;
    let zone = p.argument("zone")?;
    no_option(p, line, "")?;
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
    Ok(Line {
        line,
        step: Step::Move {
            linear,
            target,
            speed,
            zone,
        },
        tool: Some((tool, wobj)),
    })
}

/// `PathAccLim AccLim [\AccMax:=a], DecelLim [\DecelMax:=d];` on `line`: each limit `TRUE`
/// with its cap (m/s^2, at least 0.1) or `FALSE` without one.
fn read_path_acc_lim(p: &mut Parser, line: usize) -> Result<Step, ReadError> {
    let half = |p: &mut Parser, name: &str| -> Result<Option<Real>, ReadError> {
        let flag = p.ident("TRUE or FALSE")?;
        let on = if flag.eq_ignore_ascii_case("TRUE") {
            true
        } else if flag.eq_ignore_ascii_case("FALSE") {
            false
        } else {
            return Err(err(
                line,
                format!("PathAccLim takes TRUE or FALSE, not `{flag}`"),
            ));
        };
        let cap = if p.is_sym("\\") {
            p.pos += 1;
            let opt = p.ident("an optional argument")?;
            if !opt.eq_ignore_ascii_case(name) {
                return Err(err(
                    line,
                    format!("PathAccLim: the optional argument \\{opt} is not accepted here (\\{name} is)"),
                ));
            }
            p.sym(":=")?;
            Some(p.number(name)?)
        } else {
            None
        };
        match (on, cap) {
            (true, Some(a)) if a.is_finite() && a >= PATH_ACC_MIN => Ok(Some(a)),
            (true, Some(a)) => Err(err(
                line,
                format!("PathAccLim \\{name}:={a}: the cap is a number of at least {PATH_ACC_MIN} m/s^2"),
            )),
            (true, None) => Err(err(
                line,
                format!("PathAccLim TRUE without \\{name}: the reader needs the cap stated"),
            )),
            (false, None) => Ok(None),
            (false, Some(_)) => Err(err(
                line,
                format!("PathAccLim FALSE with \\{name}: a lifted limit has no cap"),
            )),
        }
    };
    let acc = half(p, "AccMax")?;
    p.sym(",")?;
    let decel = half(p, "DecelMax")?;
    p.sym(";")?;
    Ok(Step::PathAccLim { acc, decel })
}

/// A `SetDO`, `WaitTime`, `AccSet`, `ConfL` or `ConfJ` statement named `word` on `line`.
fn read_setting(p: &mut Parser, word: &str, line: usize) -> Result<Step, ReadError> {
    let w = word.to_ascii_lowercase();
    Ok(match w.as_str() {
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
        // ConfL or ConfJ.
        _ => {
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
    })
}

/// Refuses an optional argument (`\Name`) at the cursor, saying why with `note`.
fn no_option(p: &mut Parser, line: usize, note: &str) -> Result<(), ReadError> {
    if p.is_sym("\\") {
        p.pos += 1;
        let opt = p.ident("an optional argument")?;
        return Err(err(
            line,
            format!("the optional argument \\{opt} is not accepted{note}"),
        ));
    }
    Ok(())
}
