//! RAPID text: numbers for the controller's single-precision `num`, and the module writer.

use super::{Module, Step};
use crate::core::Real;

/// A number with at most `decimals` decimals: no exponent, no trailing zeros, never `-0`.
/// Finite values only (the exporter checks before it writes).
pub fn num(x: Real, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// Millimetres from metres, 3 decimals (1 um; `num` keeps about 7 digits, so positions within
/// 9.999 m keep them all).
pub fn mm(x: Real) -> String {
    num(x * 1e3, 3)
}

/// A frame literal `[[x,y,z],[q1,q2,q3,q4]]`: millimetres and a unit quaternion, scalar first,
/// 6 decimals.
fn frame(p: &[Real; 3], q: &crate::core::UnitQuaternion) -> String {
    format!(
        "[[{},{},{}],[{},{},{},{}]]",
        mm(p[0]),
        mm(p[1]),
        mm(p[2]),
        num(q.w, 6),
        num(q.i, 6),
        num(q.j, 6),
        num(q.k, 6)
    )
}

/// A list literal's items without its outer brackets.
fn inner(list: &str) -> &str {
    list.strip_prefix('[')
        .and_then(|l| l.strip_suffix(']'))
        .unwrap_or(list)
}

/// Splits `text` into comment lines of at most 78 characters after `! ` (a longer word keeps
/// its own line).
fn comment_lines(text: &str, indent: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > 78 {
            out.push(format!("{indent}! {line}"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() || out.is_empty() {
        out.push(format!("{indent}! {line}").trim_end().to_string());
    }
    out
}

/// The module's text. ASCII only; one statement per line.
pub fn write_module(m: &Module) -> String {
    let mut out = Vec::new();
    out.push(format!("MODULE {}", m.name));
    for h in &m.header {
        if h.is_empty() {
            out.push("  !".into());
        } else {
            out.extend(comment_lines(h, "  "));
        }
    }
    out.push(String::new());
    if let Some(t) = &m.tool {
        out.push(format!(
            "  LOCAL PERS tooldata {} := [TRUE,[[{},{},{}],[1,0,0,0]],[{},[{},{},{}],[1,0,0,0],0,0,0]];",
            t.name,
            mm(t.tcp[0]),
            mm(t.tcp[1]),
            mm(t.tcp[2]),
            num(t.mass, 3),
            mm(t.cog[0]),
            mm(t.cog[1]),
            mm(t.cog[2]),
        ));
    }
    if let Some(w) = &m.wobj {
        out.push(format!(
            "  LOCAL PERS wobjdata {} := [FALSE,TRUE,\"\",{},[[0,0,0],[1,0,0,0]]];",
            w.name,
            frame(&w.position, &w.rotation),
        ));
    }
    for r in &m.routines {
        for t in &r.targets {
            out.push(format!(
                "  LOCAL CONST robtarget {} := [{},[{},{},{},{}],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];",
                t.name,
                inner(&frame(&t.position, &t.rotation)),
                t.conf.cf1,
                t.conf.cf4,
                t.conf.cf6,
                t.conf.cfx,
            ));
        }
        for s in &r.speeds {
            out.push(format!(
                "  LOCAL CONST speeddata {} := [{},500,5000,1000];",
                s.name,
                mm(s.tcp)
            ));
        }
        for z in &r.zones {
            let r = mm(z.radius);
            out.push(format!(
                "  LOCAL CONST zonedata {} := [FALSE,{r},{r},{r},0.1,{r},0.1];",
                z.name
            ));
        }
    }
    for r in &m.routines {
        out.push(String::new());
        for h in &r.header {
            out.extend(comment_lines(h, "  "));
        }
        out.push(format!("  PROC {}()", r.name));
        for step in &r.body {
            match step {
                Step::Comment(text) => out.extend(comment_lines(text, "    ")),
                _ => out.push(format!("    {}", statement(m, step))),
            }
        }
        out.push("  ENDPROC".into());
    }
    out.push("ENDMODULE".into());
    let mut text = out.join("\n");
    text.push('\n');
    text
}

/// One statement of a routine's body, without its indent (a comment is written apart).
fn statement(m: &Module, step: &Step) -> String {
    match step {
        Step::Move {
            linear,
            target,
            speed,
            zone,
        } => format!(
            "{} {target}, {speed}, {zone}, {} \\WObj:={};",
            if *linear { "MoveL" } else { "MoveJ" },
            m.tool.as_ref().map_or("tool0", |t| t.name.as_str()),
            m.wobj.as_ref().map_or("wobj0", |w| w.name.as_str()),
        ),
        Step::SetDo { signal, value } => format!("SetDO {signal}, {value};"),
        Step::Wait(t) => format!("WaitTime {};", num(*t, 3)),
        Step::AccSet(a, r) => format!("AccSet {}, {};", num(*a, 3), num(*r, 3)),
        Step::PathAccLim { acc, decel } => {
            let half = |cap: &Option<Real>, name: &str| {
                cap.map_or("FALSE".to_string(), |a| {
                    format!("TRUE \\{name}:={}", num(a, 3))
                })
            };
            format!(
                "PathAccLim {}, {};",
                half(acc, "AccMax"),
                half(decel, "DecelMax")
            )
        }
        Step::Conf { linear, on } => format!(
            "{} \\{};",
            if *linear { "ConfL" } else { "ConfJ" },
            if *on { "On" } else { "Off" }
        ),
        Step::Call(name) => format!("{name};"),
        Step::Comment(text) => format!("! {text}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_no_exponent_and_no_negative_zero() {
        assert_eq!(num(1.5, 3), "1.5");
        assert_eq!(num(2.0, 3), "2");
        assert_eq!(num(-0.0001, 3), "0");
        assert_eq!(num(-0.0, 3), "0");
        assert_eq!(num(1e-9, 6), "0");
        assert_eq!(num(123456.7891, 3), "123456.789");
        assert_eq!(num(-12.3456, 3), "-12.346");
        assert_eq!(mm(0.0123456), "12.346");
        assert_eq!(mm(0.5), "500");
        assert!(!num(1e7, 3).contains('e'));
    }
}
