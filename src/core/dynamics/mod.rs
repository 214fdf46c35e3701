//! Pivot dynamics in the rotation plane (paper section V), as a hybrid system: the *swaying*
//! mode (the hull touches the table) and the *pendulous* (free) mode.
//!
//! Conventions:
//! - Plane coordinates `(x, z)`: `x` along `e_x = z x n` (n the grasp axis in the world, so
//!   `(e_x, z, n)` is right-handed), `z` up, the table top at `z = 0`.
//! - The grasp axis is position-controlled along `u(t) = (u_x, u_z)`; the arm supplies whatever
//!   force it takes.
//! - `phi` is the block's angle about `n`, counter-clockwise seen from `+n`, measured so that the
//!   COM sits at `u + l (sin phi, -cos phi)`: `phi = 0` hangs straight down. Body coordinates are
//!   those at `phi = 0`; a body point `v` is at `u + R(phi) v` with `R` the plane rotation.
//! - Free mode (rigid body; the paper's eq. 6 is the point-mass case `I_n = 0`, gravity with the
//!   restoring sign):
//!   `(I_n + m l^2) phi'' + m l (u_x'' cos phi + u_z'' sin phi) + m g l sin phi
//!      = -b phi' - tau_c sign(phi')`.
//!   Coulomb friction at the fingertips sticks when the other torques are within `tau_c`.
//! - Contact mode: one hull vertex `k` stays on the table (`u_z + r_z(phi) = 0`, `r = R(phi) v_k`)
//!   and slides with Coulomb friction `mu` (smoothed over 0.1 mm/s; `None` = frictionless). The
//!   constraint gives `phi'' = (r_z phi'^2 - u_z'') / r_x`; the dynamics then give the normal force
//!   `N = (M phi'' - f) / (r_x + mu s r_z)` (`f` the free-mode torques, `s` the sliding sign). The
//!   mode ends when `N` would turn negative (lift-off, located by bisection), or when the contact
//!   passes under the axis (`|r_x| < 1e-5 m`, where the constraint is singular and the contact
//!   cannot hold the block: it swings free from there). Position drift is projected out after
//!   every step.
//! - A vertex reaching the table (free mode) or a second vertex reaching it (contact mode) is an
//!   inelastic impact: the new contact's vertical velocity drops to zero
//!   (`phi'+ = -u_z' / r_x`). If the old contact would then be pushed into the table too, the
//!   block is *jammed* (lying flat against a position-controlled arm) and the simulation stops.
//! - Integrator: classical RK4 with a fixed step (default 0.5 ms), stepping exactly onto the
//!   time law's breakpoints and the sample instants, with events located to 1e-12 s (so costs
//!   built on simulations are smooth enough to differentiate numerically).

//!
//! Files: `simulator` (the hybrid integrator), `free` (the pendulous mode's closed forms and
//! swings), `touchdown` (the fall and the landing after the release); this file holds the
//! model's types.

mod free;
mod simulator;
pub mod touchdown;

pub use free::{free_acceleration, free_drive, free_swing, pendulum_energy};
use serde::{Deserialize, Serialize};
pub use simulator::{rk4_step, Simulator};

use crate::core::trajectory::{Executed, Kinematics, TimeLaw, P2};
use crate::core::Real;

pub use crate::core::numeric::math::G;

/// The block as seen in the rotation plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanarBody {
    /// Mass (kg).
    pub mass: Real,
    /// Inertia about the axis through the COM parallel to the grasp axis (kg m^2); 0 for the
    /// paper's point mass.
    pub inertia: Real,
    /// Distance from the grasp axis to the COM (m).
    pub arm: Real,
    /// Hull outline in body coordinates (m, relative to the axis, `phi = 0`).
    pub outline: Vec<P2>,
}

impl PlanarBody {
    /// Moment of inertia about the grasp axis, `I_n + m l^2`.
    pub fn axis_inertia(&self) -> Real {
        self.inertia + self.mass * self.arm * self.arm
    }

    /// The Coulomb dead band about plumb for a fingertip torque `coulomb` (rad): a block at
    /// rest stays where gravity's torque `m g l sin(delta)` does not overcome it, up to
    /// `asin(tau_c / (m g l))` off plumb; 90 degrees when the tips hold it at any angle.
    pub fn dead_band(&self, coulomb: Real) -> Real {
        let ratio = coulomb / (self.mass * G * self.arm);
        if ratio.is_finite() && ratio < 1.0 {
            ratio.max(0.0).asin()
        } else {
            std::f64::consts::FRAC_PI_2
        }
    }

    /// Small-amplitude period of the free pendulum, `2 pi sqrt((I_n + m l^2) / (m g l))`.
    pub fn period(&self) -> Real {
        2.0 * std::f64::consts::PI * (self.axis_inertia() / (self.mass * G * self.arm)).sqrt()
    }
}

/// Model parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DynamicsParams {
    /// Viscous fingertip damping b (N m s/rad).
    pub damping: Real,
    /// Coulomb fingertip torque tau_c (N m).
    pub coulomb: Real,
    /// Table friction coefficient; None = frictionless.
    pub table_friction: Option<Real>,
    /// Integration step (s).
    pub step: Real,
    /// Coefficient of restitution of the block on the table (Newton's law at the impacting
    /// vertex): 0 is inelastic.
    pub restitution: Real,
    /// Normal approach speed below which an impact is inelastic whatever the restitution (m/s),
    /// so that a contact settles instead of chattering.
    pub bounce_cutoff: Real,
}

impl Default for DynamicsParams {
    fn default() -> Self {
        Self {
            // Steel acorn nuts pinching wood: light viscous damping (chosen; robust plans
            // sample it +-50%).
            damping: 2e-4,
            coulomb: 0.0,
            table_friction: Some(0.5),
            step: 5e-4,
            // Wood on a table: the error model samples 0-0.3; nominally a soft 0.1.
            restitution: 0.1,
            // Below 5 cm/s (a drop of 0.13 mm) impacts are inelastic.
            bounce_cutoff: 0.05,
        }
    }
}

/// Which mode the block is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Pendulous: hanging free from the grasp axis.
    Free,
    /// Swaying: a hull vertex on the table.
    Contact,
}

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t: Real,
    /// Angle (rad).
    pub phi: Real,
    /// Angular rate (rad/s).
    pub omega: Real,
    /// Mode.
    pub mode: Mode,
    /// Table normal force (N), 0 in free mode.
    pub normal_force: Real,
    /// Grasp axis position (m).
    pub u: P2,
}

/// A mode switch or impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time (s).
    pub t: Real,
    /// What happened.
    pub kind: EventKind,
}

/// Kinds of events.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum EventKind {
    /// Normal force reached zero.
    LiftOff,
    /// The contact passed under the grasp axis.
    Singular,
    /// A vertex hit the table (kinetic energy lost, J).
    Impact {
        /// Outline vertex index.
        vertex: usize,
        /// Energy lost (J).
        energy_lost: Real,
        /// Energy gained (J): the position-controlled arm drove the contact into the table and
        /// kicked the block round.
        #[serde(default)]
        energy_gained: Real,
    },
    /// The block lay flat against the arm's motion; the simulation stopped.
    Jammed,
}

/// The arm's motion as the dynamics sees it.
pub trait ArmMotion {
    /// Position, velocity, acceleration of the grasp axis at `t`.
    fn at(&self, t: Real) -> Kinematics;
    /// Instants where the acceleration may jump.
    fn breakpoints(&self) -> Vec<Real>;
    /// Kinematics at `t` from the motion phase that holds `anchor` (see
    /// [`Executed::at_in`]); by default the plain value at `t`.
    fn at_in(&self, t: Real, anchor: Real) -> Kinematics {
        let _ = anchor;
        self.at(t)
    }
    /// Whether the acceleration is the same, bit for bit, at every instant of each phase (the
    /// intervals between breakpoints); the integrator then knows that a block the tips hold
    /// still at a step's start stays held through it. False unless an implementation knows.
    fn constant_acceleration(&self) -> bool {
        false
    }
}

impl ArmMotion for Executed {
    fn at(&self, t: Real) -> Kinematics {
        Executed::at(self, t)
    }
    fn at_in(&self, t: Real, anchor: Real) -> Kinematics {
        Executed::at_in(self, t, anchor)
    }
    fn breakpoints(&self) -> Vec<Real> {
        Executed::breakpoints(self)
    }
    fn constant_acceleration(&self) -> bool {
        // The trapezoid's phases are constant acceleration, cruise and constant deceleration,
        // its corners constant-acceleration blends; the jerk-limited ramps are not.
        self.law() == TimeLaw::Trapezoid
    }
}

/// The arm holding still at a point.
#[derive(Debug, Clone, Copy)]
pub struct Hold(pub P2);

impl ArmMotion for Hold {
    fn constant_acceleration(&self) -> bool {
        true
    }
    fn at(&self, _t: Real) -> Kinematics {
        Kinematics {
            p: self.0,
            v: [0.0; 2],
            a: [0.0; 2],
        }
    }
    fn breakpoints(&self) -> Vec<Real> {
        Vec::new()
    }
}

/// The state of the block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Time (s).
    pub t: Real,
    /// Angle (rad).
    pub phi: Real,
    /// Rate (rad/s).
    pub omega: Real,
    /// Contact vertex when swaying.
    pub contact: Option<usize>,
}

/// A simulation's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Samples at the requested interval (and the final instant).
    pub samples: Vec<Sample>,
    /// Mode switches and impacts.
    pub events: Vec<Event>,
    /// State at the end.
    pub last: State,
    /// Whether it stopped jammed.
    pub jammed: bool,
    /// Largest fingertip friction force needed (N), see [`Simulator::grip_demand`].
    pub peak_grip_demand: Real,
}
