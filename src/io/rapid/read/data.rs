//! The data declarations a module may hold: `robtarget`, `speeddata`, `zonedata`, `tooldata`
//! and `wobjdata`, literal values only, in SI units once read.

use super::lexer::{err, ReadError};
use super::module::ReadModule;
use super::parser::{list, nums, quaternion, Lit};
use crate::core::hardware::kinematics::Confdata;
use crate::core::Real;
use crate::io::rapid::{Speed, Target, Tool, Wobj, Zone};

/// One data declaration: `STORAGE TYPE NAME := VALUE;` on `line`.
pub(super) struct Decl {
    /// `CONST`, `PERS` or `VAR` (upper case).
    pub storage: String,
    /// The data type as written.
    pub ty: String,
    /// The data's name.
    pub name: String,
    /// Its literal value.
    pub value: Lit,
    /// Its line.
    pub line: usize,
}

/// The declaration `d` added to `m`; speeds may be at most `max_speed` (m/s).
pub(super) fn declare(m: &mut ReadModule, d: Decl, max_speed: Real) -> Result<(), ReadError> {
    match d.ty.to_ascii_lowercase().as_str() {
        "robtarget" => m.targets.push((d.line, robtarget(d)?)),
        "speeddata" => m.speeds.push(speeddata(d, max_speed)?),
        "zonedata" => m.zones.push(zonedata(d)?),
        "tooldata" => m.tools.push(tooldata(d)?),
        "wobjdata" => m.wobjs.push(wobjdata(d)?),
        other => {
            return Err(err(
                d.line,
                format!("data of type `{other}` are not accepted (robtarget, speeddata, zonedata, tooldata, wobjdata)"),
            ))
        }
    }
    Ok(())
}

fn robtarget(d: Decl) -> Result<Target, ReadError> {
    let (line, dname) = (d.line, d.name);
    let parts = list(&d.value, 4, "robtarget", line)?;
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
    Ok(Target {
        name: dname,
        position: [pos[0] * 1e-3, pos[1] * 1e-3, pos[2] * 1e-3],
        rotation,
        conf,
    })
}

fn speeddata(d: Decl, max_speed: Real) -> Result<Speed, ReadError> {
    let (line, dname) = (d.line, d.name);
    let v = nums(&d.value, 4, "speeddata", line)?;
    if !(v[0] > 0.0 && v[0] <= max_speed * 1e3 + 1e-6) {
        return Err(err(
            line,
            format!(
                "{dname}: TCP speed {} mm/s is outside (0, {}] mm/s, the arm's maximum",
                v[0],
                max_speed * 1e3
            ),
        ));
    }
    Ok(Speed {
        name: dname,
        tcp: v[0] * 1e-3,
    })
}

fn zonedata(d: Decl) -> Result<Zone, ReadError> {
    let (line, dname) = (d.line, d.name);
    let parts = list(&d.value, 7, "zonedata", line)?;
    let fine = matches!(parts[0], Lit::Bool(true));
    let r = match &parts[1] {
        Lit::Num(r) if *r >= 0.0 => *r,
        _ => {
            return Err(err(
                line,
                format!("{dname}: pzone_tcp must be a number >= 0"),
            ))
        }
    };
    Ok(Zone {
        name: dname,
        radius: if fine { 0.0 } else { r * 1e-3 },
    })
}

fn tooldata(d: Decl) -> Result<Tool, ReadError> {
    let (line, dname) = (d.line, d.name);
    if d.storage != "PERS" {
        return Err(err(line, format!("{dname}: a tool must be declared PERS")));
    }
    let parts = list(&d.value, 3, "tooldata", line)?;
    let frame = list(&parts[1], 2, "tooldata tframe", line)?;
    let pos = nums(&frame[0], 3, "tooldata TCP", line)?;
    quaternion(
        &nums(&frame[1], 4, "tooldata orientation", line)?,
        &dname,
        line,
    )?;
    let load = list(&parts[2], 6, "tooldata load", line)?;
    let mass = match load[0] {
        Lit::Num(v) if v > 0.0 => v,
        _ => {
            return Err(err(
                line,
                format!("{dname}: the load's mass must be positive"),
            ))
        }
    };
    let cog = nums(&load[1], 3, "tooldata centre of gravity", line)?;
    Ok(Tool {
        name: dname,
        tcp: [pos[0] * 1e-3, pos[1] * 1e-3, pos[2] * 1e-3],
        mass,
        cog: [cog[0] * 1e-3, cog[1] * 1e-3, cog[2] * 1e-3],
    })
}

fn wobjdata(d: Decl) -> Result<Wobj, ReadError> {
    let (line, dname) = (d.line, d.name);
    if d.storage != "PERS" {
        return Err(err(
            line,
            format!("{dname}: a work object must be declared PERS"),
        ));
    }
    let parts = list(&d.value, 5, "wobjdata", line)?;
    let uframe = list(&parts[3], 2, "wobjdata uframe", line)?;
    let pos = nums(&uframe[0], 3, "wobjdata uframe position", line)?;
    let rot = quaternion(
        &nums(&uframe[1], 4, "wobjdata uframe orientation", line)?,
        &dname,
        line,
    )?;
    let oframe = list(&parts[4], 2, "wobjdata oframe", line)?;
    let opos = nums(&oframe[0], 3, "wobjdata oframe position", line)?;
    let orot = quaternion(
        &nums(&oframe[1], 4, "wobjdata oframe orientation", line)?,
        &dname,
        line,
    )?;
    if opos.iter().any(|v| v.abs() > 1e-9) || orot.angle() > 1e-6 {
        return Err(err(
            line,
            format!("{dname}: an object frame other than the identity is not accepted"),
        ));
    }
    Ok(Wobj {
        name: dname,
        position: [pos[0] * 1e-3, pos[1] * 1e-3, pos[2] * 1e-3],
        rotation: rot,
    })
}
