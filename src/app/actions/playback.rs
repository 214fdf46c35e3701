//! Playing the shown plan back: play and pause, seek, step by frames, speed, loop, and the clock
//! advancing with wall time.

use super::{Action, FRAME};
use crate::app::state::AppState;
use crate::core::Real;

/// Applies a playback action (others are not this topic's and change nothing).
pub(super) fn apply(state: &mut AppState, action: Action) {
    match action {
        Action::TogglePlay => {
            if let Some(p) = &state.playback.plan {
                if !state.playback.clock.playing && state.playback.clock.t >= p.duration() - 1e-9 {
                    state.playback.clock.t = 0.0;
                }
                state.playback.clock.playing = !state.playback.clock.playing;
            }
        }
        Action::Seek(t) => {
            if let Some(p) = &state.playback.plan {
                state.playback.clock.t = t.clamp(0.0, p.duration());
            }
        }
        Action::Step(n) => {
            if let Some(p) = &state.playback.plan {
                state.playback.clock.playing = false;
                state.playback.clock.t =
                    (state.playback.clock.t + Real::from(n) * FRAME).clamp(0.0, p.duration());
            }
        }
        Action::SetSpeed(s) => state.playback.clock.speed = s.clamp(0.1, 2.0),
        Action::SetLoop(l) => state.playback.clock.looping = l,
        Action::Tick(dt) => {
            if let (true, Some(p)) = (state.playback.clock.playing, &state.playback.plan) {
                let end = p.duration();
                state.playback.clock.t += dt * state.playback.clock.speed;
                if state.playback.clock.t >= end {
                    if state.playback.clock.looping {
                        state.playback.clock.t = 0.0;
                    } else {
                        state.playback.clock.t = end;
                        state.playback.clock.playing = false;
                    }
                }
            }
        }
        _ => {}
    }
}
