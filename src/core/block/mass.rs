//! Mass properties of the solid: the closed mesh itself (parry3d's
//! `MassProperties::from_trimesh`, uniform density), not its hull: for a non-convex part (a
//! bracket, an L) the two differ. A mesh that is not closed (or encloses no volume) falls back to
//! its hull. A user-given centre of mass replaces the computed one and must lie strictly inside
//! the hull; the inertia stays the uniform solid's about its own centroid.

use parry3d_f64::mass_properties::MassProperties as ParryMass;

use super::hull::Hull;
use super::{
    check_finite, signed_volume, BlockError, BlockOptions, MassProperties, MassSource, MassSpec,
    Mesh,
};
use crate::core::Real;

/// The block's mass properties from its mesh (when `closed`) or its hull; `size` is the
/// bounding-box diagonal (m), for the COM-inside tolerance.
pub(super) fn mass_properties(
    mesh: &Mesh,
    hull: &Hull,
    closed: bool,
    options: &BlockOptions,
    size: Real,
) -> Result<MassProperties, BlockError> {
    let hull_volume = signed_volume(&hull.vertices, &hull.triangles);
    let solid_volume = if closed {
        signed_volume(&mesh.vertices, &mesh.triangles)
    } else {
        0.0
    };
    let use_solid = closed && solid_volume > hull_volume * 1e-9;
    let (mv, mt, source) = if use_solid {
        (&mesh.vertices, &mesh.triangles, MassSource::Solid)
    } else {
        (&hull.vertices, &hull.triangles, MassSource::Hull)
    };
    let unit = ParryMass::from_trimesh(1.0, mv, mt);
    let volume = unit.mass();
    let (mass, density) = match options.mass {
        MassSpec::Density(d) => {
            if !(d.is_finite() && d > 0.0) {
                return Err(BlockError::BadMass {
                    what: "density",
                    value: d,
                });
            }
            (d * volume, d)
        }
        MassSpec::Mass(m) => {
            if !(m.is_finite() && m > 0.0) {
                return Err(BlockError::BadMass {
                    what: "mass",
                    value: m,
                });
            }
            (m, m / volume)
        }
    };
    let inertia = unit.reconstruct_inertia_matrix() * density;
    let mut com = unit.local_com;
    let user_com = options.com.is_some();
    if let Some(c) = options.com {
        check_finite(&[c])?;
        com = c;
    }
    // The COM must lie strictly inside the hull (also guards a solid COM in a thin shell).
    let eps = size * 1e-9;
    let (worst, wd) = (0..hull.triangles.len())
        .map(|t| (t, hull.plane_distance(t, &com)))
        .fold(
            (0, Real::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    if wd > -eps {
        return Err(BlockError::ComOutsideHull {
            com,
            outside_by: wd.max(0.0),
            facet_plane: worst,
        });
    }

    Ok(MassProperties {
        mass,
        volume,
        density,
        com,
        inertia,
        source,
        user_com,
    })
}
