//! A reader for the RAPID subset the exporter writes: one `MODULE` with declared literal data
//! (`robtarget`, `speeddata`, `zonedata`, `tooldata`, `wobjdata`), then `PROC`s made of `MoveL` /
//! `MoveJ` (target, speed, zone, tool and `\WObj`), `SetDO`, `WaitTime`, `AccSet`, `ConfL` /
//! `ConfJ` and calls of other routines. Anything else (`Offs`, `RelTool`, `MoveC`, expressions,
//! optional move arguments, other data types) is refused with its line. It doubles as the
//! structural check of exported modules: balanced `MODULE`/`PROC`, every statement ending in `;`,
//! data declared before the routines and before use, unique names, unit quaternions, speeds
//! within the arm's, strings of at most 80 characters, ASCII only.
//!
//! Files: `lexer` (tokens), `parser` (the cursor, literal values), `data` (the declarations),
//! `body` (the statements), `resolve` (names used against names declared), `module` (what it
//! gives); this file reads a module and checks it.

mod body;
mod data;
mod lexer;
mod module;
mod parser;
mod resolve;

pub use lexer::{is_identifier, ReadError};
pub use module::{Line, ReadModule, ReadRoutine};

use crate::core::Real;
use crate::io::rapid::Step;
use body::read_body;
use data::Decl;
use lexer::{err, tokenize};
use parser::{show, Parser};
use resolve::resolve;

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
        let name = p.ident("the data's name")?;
        p.sym(":=")?;
        let value = p.literal()?;
        p.sym(";")?;
        declare(&mut names, &name, line)?;
        let decl = Decl {
            storage,
            ty,
            name,
            value,
            line,
        };
        data::declare(&mut m, decl, max_speed)?;
    }
    resolve(&mut m, max_speed)?;
    Ok(m)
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
