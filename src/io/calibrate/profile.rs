//! Cell profiles: fits merged into one (what they did not measure kept), read and written
//! atomically, and the gripper they were measured with.

use std::path::Path;

use anyhow::{bail, Context, Result};

use crate::core::calibrate::cell::{CellProfile, CoulombLaw, GripperRef, Quantity, Source};
use crate::core::calibrate::fit::{ReleaseFit, SwingFit};
use crate::core::hardware::gripper::Gripper;
use crate::core::Real;

/// `sha256:` and the digest of a gripper's model.
pub fn gripper_hash(g: &Gripper) -> String {
    use sha2::{Digest, Sha256};
    let text = serde_json::to_string(g).expect("a gripper serialises");
    let d = Sha256::digest(text.as_bytes());
    format!(
        "sha256:{}",
        d.iter().map(|b| format!("{b:02x}")).collect::<String>()
    )
}

/// What a set of fits measured, merged into `profile` (what they did not measure is kept).
pub struct Fits<'a> {
    /// Swing fits with their test files' names.
    pub swings: Vec<(&'a SwingFit, String)>,
    /// Release fits with their test files' names.
    pub releases: Vec<(&'a ReleaseFit, String)>,
    /// The gripper the tests ran with.
    pub gripper: &'a Gripper,
}

/// The largest deviation of a measured acceleration factor the profile keeps.
const ACCEL_SIGMA_KEPT: Real = 0.1;

/// Merges fits into a profile: damping (weighted mean), the Coulomb law (the exponent fitted
/// from two or more grip forces, else 4/3 +- 1/6), the COM offset, the release latency (and
/// jitter from two or more release tests), the acceleration factor.
pub fn merge(profile: &mut CellProfile, fits: &Fits<'_>) -> Vec<String> {
    let mut notes = Vec::new();
    profile.gripper = Some(GripperRef {
        name: fits.gripper.name.clone(),
        hash: gripper_hash(fits.gripper),
    });
    let mean = |xs: &[(Real, Real)]| -> (Real, Real) {
        let w: Real = xs.iter().map(|(_, s)| 1.0 / (s * s).max(1e-300)).sum();
        let m = xs
            .iter()
            .map(|(v, s)| v / (s * s).max(1e-300))
            .sum::<Real>()
            / w;
        (m, (1.0 / w).sqrt())
    };
    let names = |v: &[(&SwingFit, String)]| v.iter().map(|(_, n)| n.clone()).collect::<Vec<_>>();
    if !fits.swings.is_empty() {
        let b: Vec<(Real, Real)> = fits
            .swings
            .iter()
            .map(|(f, _)| (f.damping.value, f.damping.sigma))
            .collect();
        let (bv, bs) = mean(&b);
        profile.damping = Some(Quantity {
            value: bv,
            sigma: bs,
            source: Source::Measured,
            tests: names(&fits.swings),
        });
        let l: Vec<(Real, Real)> = fits
            .swings
            .iter()
            .map(|(f, _)| (f.com_disagreement(), f.arm.sigma))
            .collect();
        let (lv, ls) = mean(&l);
        profile.com_offset = Some(Quantity {
            value: lv,
            sigma: ls,
            source: Source::Measured,
            tests: names(&fits.swings),
        });
        if lv.abs() > 1e-3 {
            notes.push(format!(
                "the COM is {:.1} +- {:.1} mm farther below the grasp axis than the part's model says: the part is not what its file says (its COM or mass)",
                lv * 1e3,
                ls * 1e3
            ));
        }
        profile.coulomb = Some(coulomb_law(&fits.swings, &mut notes));
    }
    if !fits.releases.is_empty() {
        let lat: Vec<(Real, Real)> = fits
            .releases
            .iter()
            .map(|(f, _)| (f.latency.value, f.latency.sigma))
            .collect();
        let (v, s) = mean(&lat);
        let tests: Vec<String> = fits.releases.iter().map(|(_, n)| n.clone()).collect();
        // The spread between tests is the jitter; one test cannot show it.
        if lat.len() >= 2 {
            let var =
                lat.iter().map(|(x, _)| (x - v).powi(2)).sum::<Real>() / (lat.len() - 1) as Real;
            profile.release_jitter = Some(Quantity {
                value: var.sqrt(),
                sigma: var.sqrt() / ((2 * (lat.len() - 1)) as Real).sqrt(),
                source: Source::Measured,
                tests: tests.clone(),
            });
        } else {
            notes.push(
                "one release test: the jitter stays the default (run two or more to measure it)"
                    .into(),
            );
        }
        let s = s.max(profile.release_jitter.as_ref().map_or(0.0, |j| j.value));
        profile.release_latency = Some(Quantity {
            value: v,
            sigma: s,
            source: Source::Measured,
            tests: tests.clone(),
        });
        let a: Vec<(Real, Real)> = fits
            .releases
            .iter()
            .map(|(f, _)| (f.accel_factor.value, f.accel_factor.sigma))
            .collect();
        let (av, as_) = mean(&a);
        // The lift is slow: its ramps say little of the acceleration. A figure known to worse
        // than +-0.1 would only widen the default range; it is reported, not kept.
        if as_ <= ACCEL_SIGMA_KEPT {
            profile.accel_factor = Some(Quantity {
                value: av,
                sigma: as_,
                source: Source::Measured,
                tests,
            });
        } else {
            notes.push(format!(
                "the lift gives the controller's acceleration as {av:.2} +- {as_:.2} of the plan's, too loosely to narrow the default range: the profile keeps the default"
            ));
        }
    }
    notes
}

fn coulomb_law(swings: &[(&SwingFit, String)], notes: &mut Vec<String>) -> CoulombLaw {
    let tests = swings.iter().map(|(_, n)| n.clone()).collect::<Vec<_>>();
    let forces: Vec<Real> = swings.iter().map(|(f, _)| f.grip_force).collect();
    let distinct = forces.iter().any(|f| (f / forces[0] - 1.0).abs() > 0.05);
    // log tau = log tau0 + alpha log(F / F0), weighted by the relative deviations.
    let f0 = if distinct {
        (forces.iter().map(|f| f.ln()).sum::<Real>() / forces.len() as Real).exp()
    } else {
        forces[0]
    };
    let pts: Vec<(Real, Real, Real)> = swings
        .iter()
        .map(|(f, _)| {
            let c = f.coulomb.value.max(1e-12);
            (
                (f.grip_force / f0).ln(),
                c.ln(),
                (f.coulomb.sigma / c).max(1e-6),
            )
        })
        .collect();
    let w: Vec<Real> = pts.iter().map(|p| 1.0 / (p.2 * p.2)).collect();
    let sw: Real = w.iter().sum();
    if distinct {
        let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for (p, wi) in pts.iter().zip(&w) {
            sx += wi * p.0;
            sy += wi * p.1;
            sxx += wi * p.0 * p.0;
            sxy += wi * p.0 * p.1;
        }
        let det = sw * sxx - sx * sx;
        let alpha = (sw * sxy - sx * sy) / det;
        let a = (sy - alpha * sx) / sw;
        let var_alpha = sw / det;
        let var_a = sxx / det;
        CoulombLaw {
            force: f0,
            torque: a.exp(),
            sigma: a.exp() * var_a.sqrt(),
            exponent: alpha,
            exponent_sigma: var_alpha.sqrt(),
            source: Source::Measured,
            forces,
            tests,
        }
    } else {
        notes.push(format!(
            "tests at one grip force ({:.0} N): the Coulomb law keeps the contact law's exponent 4/3 and its deviation widens away from the tested force (test at a second force to fit it)",
            forces[0]
        ));
        let y = pts.iter().zip(&w).map(|(p, wi)| wi * p.1).sum::<Real>() / sw;
        CoulombLaw {
            force: f0,
            torque: y.exp(),
            sigma: y.exp() / sw.sqrt(),
            exponent: 4.0 / 3.0,
            exponent_sigma: 1.0 / 6.0,
            source: Source::Measured,
            forces,
            tests,
        }
    }
}

/// Reads a profile (checked).
pub fn load_profile(path: &Path) -> Result<CellProfile> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cell profile `{}`", path.display()))?;
    Ok(CellProfile::parse(&text, &path.display().to_string())?)
}

/// Reads a profile (checked) for a cell with `gripper`: another gripper than the one it was
/// measured with is an error that says so.
pub fn load_profile_for(path: &Path, gripper: &Gripper) -> Result<CellProfile> {
    let p = load_profile(path)?;
    check_gripper(&p, gripper)?;
    Ok(p)
}

/// Writes a profile atomically (temporary file, then rename).
pub fn save_profile(profile: &CellProfile, path: &Path) -> Result<()> {
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, profile.to_toml())
        .with_context(|| format!("writing `{}`", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::anyhow!("writing `{}`: {e}", path.display())
    })
}

/// Checks that `gripper` is the one the profile was measured with.
pub fn check_gripper(profile: &CellProfile, gripper: &Gripper) -> Result<()> {
    if let Some(g) = &profile.gripper {
        let h = gripper_hash(gripper);
        if h != g.hash {
            bail!(
                "the gripper `{}` is not the one the cell profile `{}` was measured with (`{}`, {}): calibrate with this gripper, or give the profile's gripper file",
                gripper.name,
                profile.name,
                g.name,
                g.hash
            );
        }
    }
    Ok(())
}
