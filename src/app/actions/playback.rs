//! Playing the shown plan back: play and pause, seek, step by frames, speed, loop, and the clock
//! advancing with wall time.

use super::{Action, FRAME};
use crate::app::state::AppState;
use crate::core::Real;

/// Applies a playback action (others are not this topic's and change nothing).
pub(super) fn apply(state: &mut AppState, action: Action) {
    match action {
        Action::TogglePlay => {
            if let Some(p) = &state.plan {
                if !state.clock.playing && state.clock.t >= p.duration() - 1e-9 {
                    state.clock.t = 0.0;
                }
                state.clock.playing = !state.clock.playing;
            }
        }
        Action::Seek(t) => {
            if let Some(p) = &state.plan {
                state.clock.t = t.clamp(0.0, p.duration());
            }
        }
        Action::Step(n) => {
            if let Some(p) = &state.plan {
                state.clock.playing = false;
                state.clock.t = (state.clock.t + Real::from(n) * FRAME).clamp(0.0, p.duration());
            }
        }
        Action::SetSpeed(s) => state.clock.speed = s.clamp(0.1, 2.0),
        Action::SetLoop(l) => state.clock.looping = l,
        Action::Tick(dt) => {
            if let (true, Some(p)) = (state.clock.playing, &state.plan) {
                let end = p.duration();
                state.clock.t += dt * state.clock.speed;
                if state.clock.t >= end {
                    if state.clock.looping {
                        state.clock.t = 0.0;
                    } else {
                        state.clock.t = end;
                        state.clock.playing = false;
                    }
                }
            }
        }
        _ => {}
    }
}
