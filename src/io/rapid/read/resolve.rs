//! Every name a routine uses is declared, or one of RAPID's predefined speeds and zones.

use super::lexer::{err, ReadError};
use super::module::ReadModule;
use crate::core::Real;
use crate::io::rapid::{Speed, Step, Zone};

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

/// Every name a routine uses is declared (or predefined); predefined speeds and zones used are
/// added to the module's lists.
pub(super) fn resolve(m: &mut ReadModule, max_speed: Real) -> Result<(), ReadError> {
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
