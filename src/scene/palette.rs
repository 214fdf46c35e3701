//! Every colour the viewer uses, in one place: the capture-region palette, the candidate-grasp
//! status colours (the app's legend reads [`STATUS_LEGEND`]), and the scene's neutrals.
//! Colours are sRGB bytes; the renderer converts them to linear light.

use crate::core::grasp::Check;
use crate::core::ids::PoseIndex;

/// An sRGB colour with straight alpha.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Srgba(pub [u8; 4]);

impl Srgba {
    /// Opaque colour from a 0xRRGGBB value.
    pub const fn hex(rgb: u32) -> Srgba {
        Srgba([(rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8, 255])
    }

    /// The same colour with alpha `a` (0-255).
    pub const fn with_alpha(self, a: u8) -> Srgba {
        Srgba([self.0[0], self.0[1], self.0[2], a])
    }

    /// Mixes toward `other` by `w` in [0, 1] (in sRGB space: a design tint, not light).
    pub fn mix(self, other: Srgba, w: f32) -> Srgba {
        let m = |a: u8, b: u8| (a as f32 + (b as f32 - a as f32) * w).round() as u8;
        Srgba([
            m(self.0[0], other.0[0]),
            m(self.0[1], other.0[1]),
            m(self.0[2], other.0[2]),
            m(self.0[3], other.0[3]),
        ])
    }

    /// Linear-light RGBA in [0, 1] (sRGB transfer undone; alpha unchanged).
    pub fn to_linear(self) -> [f32; 4] {
        let f = |c: u8| {
            let c = c as f32 / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        [
            f(self.0[0]),
            f(self.0[1]),
            f(self.0[2]),
            self.0[3] as f32 / 255.0,
        ]
    }

    /// Largest per-channel difference to `other` (RGB only).
    pub fn distance(self, other: Srgba) -> u8 {
        (0..3)
            .map(|i| self.0[i].abs_diff(other.0[i]))
            .max()
            .unwrap_or(0)
    }
}

/// Linear value back to an sRGB byte.
pub fn linear_to_srgb_byte(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// Capture-region colours, by stable-pose index (cycled beyond ten, with a lightness shift).
const POSES: [u32; 10] = [
    0x4E79A7, 0xF28E2B, 0xE15759, 0x76B7B2, 0x59A14F, 0xEDC948, 0xB07AA1, 0xFF9DA7, 0x9C755F,
    0x8CD17D,
];

/// The colour of stable pose `i` (the pose's index in `Stability::poses`).
pub fn pose_colour(pose: PoseIndex) -> Srgba {
    let i = pose.0;
    let base = Srgba::hex(POSES[i % POSES.len()]);
    match (i / POSES.len()) % 3 {
        0 => base,
        1 => base.mix(Srgba::hex(0x000000), 0.3),
        _ => base.mix(Srgba::hex(0xFFFFFF), 0.35),
    }
}

/// An unstable facet is drawn in the colour of the pose it topples into, shaded toward white by
/// this fraction.
pub const UNSTABLE_TINT: f32 = 0.45;

/// The colour of an unstable facet that settles on pose `i`.
pub fn unstable_colour(i: PoseIndex) -> Srgba {
    pose_colour(i).mix(WHITE, UNSTABLE_TINT)
}

/// A marginal pose (a touch tips the block off it: see `core::analysis::stable`) and the facets that
/// topple into it are drawn in its colour mixed toward grey by this fraction, so that a curved
/// part's few real poses stand out among its many tessellation artefacts.
pub const MARGINAL_TINT: f32 = 0.75;

/// The grey marginal poses are mixed toward.
pub const MARGINAL_GREY: Srgba = Srgba::hex(0xA8ACB0);

/// The colour of marginal pose `i`'s facet (`stable`) or of a facet that topples into it.
pub fn marginal_colour(i: PoseIndex, stable: bool) -> Srgba {
    let c = pose_colour(i).mix(MARGINAL_GREY, MARGINAL_TINT);
    if stable {
        c
    } else {
        c.mix(WHITE, UNSTABLE_TINT)
    }
}

/// How much a hovered facet is lightened.
pub const HOVER_TINT: f32 = 0.35;

/// Candidate-grasp status colour: feasible, or the first failing check.
pub fn status_colour(failure: Option<Check>) -> Srgba {
    match failure {
        None => Srgba::hex(0x00E060),
        Some(Check::Table) => Srgba::hex(0xFF1F4B),
        Some(Check::Rotation) => Srgba::hex(0xFF8C00),
        Some(Check::Slip) => Srgba::hex(0xD000F0),
        Some(Check::Dimensions) => Srgba::hex(0x2060FF),
        Some(Check::Capture) => Srgba::hex(0x00D8F0),
    }
}

/// The legend of candidate-grasp colours, in the order a legend lists them.
pub const STATUS_LEGEND: [(Option<Check>, &str); 6] = [
    (None, "feasible"),
    (Some(Check::Table), "table collision"),
    (Some(Check::Rotation), "collision during rotation"),
    (Some(Check::Slip), "fingertip slip"),
    (Some(Check::Dimensions), "too wide / no parallel faces"),
    (Some(Check::Capture), "lands outside the goal region"),
];

/// White.
pub const WHITE: Srgba = Srgba::hex(0xFFFFFF);
/// Background behind the scene.
pub const BACKGROUND: Srgba = Srgba::hex(0xE6E9EC);
/// Table grid lines (minor, major).
pub const GRID_MINOR: Srgba = Srgba::hex(0xC4C8CD);
/// See [`GRID_MINOR`].
pub const GRID_MAJOR: Srgba = Srgba::hex(0xA4A9B0);
/// Facet outlines.
pub const OUTLINE: Srgba = Srgba::hex(0x1E2226);
/// The goal facet's outline and the goal region's outline on the sphere.
pub const GOAL: Srgba = Srgba::hex(0xFFD400);
/// Gripper solids.
pub const GRIPPER: Srgba = Srgba::hex(0x5B6470);
/// Fingertips (steel acorn nuts).
pub const TIPS: Srgba = Srgba::hex(0xB8BEC6);
/// The grasp point's path.
pub const PATH: Srgba = Srgba::hex(0x1565C0);
/// The down-direction marker and its arc on the sphere.
pub const DOWN: Srgba = Srgba::hex(0x111111);
/// Contact shadow (alpha is its opacity).
pub const SHADOW: Srgba = Srgba([20, 24, 28, 90]);
/// Ghost of the predicted final pose: alpha of its tint.
pub const GHOST_ALPHA: u8 = 80;

// The app's panels (text and fills on egui's light theme).

/// An error's text in the panels.
pub const ERROR_TEXT: Srgba = Srgba([190, 30, 30, 255]);
/// A warning's or a change's text in the panels.
pub const WARNING_TEXT: Srgba = Srgba([160, 100, 0, 255]);
/// "Lands on the goal" in the plan summary.
pub const SUCCESS_TEXT: Srgba = Srgba([30, 130, 55, 255]);
/// "Not the goal" in the plan summary.
pub const FAILURE_TEXT: Srgba = Srgba([190, 45, 35, 255]);
/// An error over the 3D view (light on the scene).
pub const ERROR_OVERLAY: Srgba = Srgba([255, 120, 110, 255]);
/// A message over the 3D view.
pub const MESSAGE_OVERLAY: Srgba = Srgba([250, 210, 120, 255]);
/// A robust pivot in the matrix.
pub const CELL_ROBUST: Srgba = Srgba([170, 225, 180, 255]);
/// A fragile pivot in the matrix.
pub const CELL_FRAGILE: Srgba = Srgba([245, 215, 140, 255]);
/// An unusable or infeasible pivot in the matrix.
pub const CELL_REFUSED: Srgba = Srgba([240, 170, 160, 255]);

/// The action's phases on the timeline.
pub const PHASE_APPROACH: Srgba = Srgba([90, 90, 90, 255]);
/// See [`PHASE_APPROACH`].
pub const PHASE_CLOSE: Srgba = Srgba([120, 100, 160, 255]);
/// See [`PHASE_APPROACH`].
pub const PHASE_PIVOT: Srgba = Srgba([70, 120, 190, 255]);
/// See [`PHASE_APPROACH`].
pub const PHASE_SET_DOWN: Srgba = Srgba([60, 150, 150, 255]);
/// See [`PHASE_APPROACH`].
pub const PHASE_RELEASE: Srgba = Srgba([200, 150, 60, 255]);
/// See [`PHASE_APPROACH`].
pub const PHASE_FALL: Srgba = Srgba([190, 90, 80, 255]);
/// See [`PHASE_APPROACH`].
pub const PHASE_SETTLE: Srgba = Srgba([110, 110, 110, 255]);

/// The arm's links (ABB's orange).
pub const ARM: Srgba = Srgba([236, 120, 40, 255]);
/// The arm's base, motor housings and flange.
pub const ARM_DARK: Srgba = Srgba([70, 74, 80, 255]);
/// The arm at a frame it cannot reach (drawn at its last reached pose).
pub const ARM_UNREACHED: Srgba = Srgba([215, 40, 40, 255]);
/// The table top and its legs.
pub const TABLE: Srgba = Srgba([196, 186, 168, 255]);
/// The pedestal the arm stands on.
pub const PEDESTAL: Srgba = Srgba([150, 154, 160, 255]);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip() {
        for b in 0..=255u8 {
            let lin = Srgba([b, b, b, 255]).to_linear()[0];
            assert_eq!(linear_to_srgb_byte(lin), b);
        }
    }

    #[test]
    fn status_colours_are_distinct_from_each_other() {
        for (i, a) in STATUS_LEGEND.iter().enumerate() {
            for b in &STATUS_LEGEND[i + 1..] {
                assert!(status_colour(a.0).distance(status_colour(b.0)) > 60);
            }
        }
    }

    #[test]
    fn first_poses_are_distinct() {
        for i in 0..10 {
            for j in i + 1..10 {
                assert!(
                    pose_colour(PoseIndex(i)).distance(pose_colour(PoseIndex(j))) > 30,
                    "{i} {j}"
                );
            }
        }
    }
}
