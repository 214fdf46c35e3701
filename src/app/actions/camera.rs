//! What the views show and from where: hovering, the scene's and the sphere's cameras (orbit,
//! pan, zoom, named views), the gripper's style, the views, the candidates, plots, help and
//! the dismissed notices.

use super::Action;
use crate::app::state::AppState;
use crate::scene::{GripperStyle, NamedView, ViewMode};

/// Applies a view action (others are not this topic's and change nothing).
pub(super) fn apply(state: &mut AppState, action: Action) {
    match action {
        Action::Hover(h) => state.selection.hover = h,
        Action::Orbit(dx, dy) => state.view.camera.drag(dx, dy),
        Action::TurnSphere(dx, dy) => {
            // The sphere view's own default: between the down direction and the goal.
            let mut c = state.view.sphere_camera.unwrap_or_else(|| {
                let down = state.doc.builder.down_direction(&state.scene_state());
                let goal = state
                    .selection
                    .goal
                    .map(|g| state.doc.block.facets[g].normal);
                crate::scene::sphere::SphereContent::camera_between(&down, goal.as_ref())
            });
            c.drag_free(dx, dy);
            state.view.sphere_camera = Some(c);
        }
        Action::Pan(dx, dy, height) => {
            let c = &mut state.view.camera;
            let eye = c.eye_direction();
            let right = crate::core::Vector3::z().cross(&eye).normalize();
            let up = eye.cross(&right);
            let metres = c.view_height() / height.max(1.0);
            c.target += (-right * dx + up * dy) * metres;
        }
        Action::Zoom(f, toward) => {
            let f = f.clamp(0.2, 5.0);
            let c = &mut state.view.camera;
            if let Some(p) = toward {
                // Zoom about the point under the cursor: it stays where it is on screen.
                c.target = p + (c.target - p) * f;
            }
            c.zoom(f);
        }
        Action::View(v) => state.view.camera = state.framing(v),
        Action::ToggleArm => {
            state.arm.show = !state.arm.show;
            apply(state, Action::View(NamedView::Iso));
        }
        Action::Fit => apply(state, Action::View(NamedView::Iso)),
        Action::CycleGripper => {
            state.view.gripper_style = match state.view.gripper_style {
                GripperStyle::Solid => GripperStyle::Translucent,
                GripperStyle::Translucent => GripperStyle::Hidden,
                GripperStyle::Hidden => GripperStyle::Solid,
            }
        }
        Action::SetGripperStyle(style) => state.view.gripper_style = style,
        Action::SetViewMode(mode) => state.view.mode = mode,
        Action::ToggleCandidates => state.view.show_candidates = !state.view.show_candidates,
        Action::CycleViews => {
            state.view.mode = match state.view.mode {
                ViewMode::Both => ViewMode::Scene,
                ViewMode::Scene => ViewMode::Sphere,
                ViewMode::Sphere => ViewMode::Both,
            }
        }
        Action::TogglePlots => state.view.show_plots = !state.view.show_plots,
        Action::ToggleHelp => state.view.show_help = !state.view.show_help,
        Action::Dismiss => {
            state.notices.message = None;
            state.notices.error = None;
        }
        Action::Notify(m) => state.notices.message = Some(m),
        _ => {}
    }
}
