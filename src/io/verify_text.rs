//! The text `pivot verify` prints: a plan's 3D replay beside its prediction, and the report over
//! many plans (`--report`, `pivot table --verify`). Millimetres and degrees here only.

/// The text `pivot verify` prints: the nominal replay, the 3D success fraction beside the
/// predicted one, the agreement, and every failure or disagreement with its reason.
pub fn format_verification(
    file: &crate::io::plan::PlanFile,
    v: &crate::io::verify::Verification,
) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let n = &v.nominal;
    let verdict = |s: &crate::io::verify::SampleReplay| {
        let r = &s.replay;
        let mut why = Vec::new();
        if r.facet != file.goal_facet {
            why.push(format!(
                "ends on facet {}, not the goal {}",
                r.facet, file.goal_facet
            ));
        }
        if r.driven {
            why.push(format!(
                "the hand drove it {:.1} mm into the table",
                r.held_penetration * 1e3
            ));
        }
        if !r.settled {
            why.push("still moving at the end of the replay".to_string());
        }
        if !s.grip_holds {
            why.push(format!("the grasp carried {:.1} N", r.peak_joint_force));
        }
        why
    };
    let _ = writeln!(
        o,
        "3D replay (rapier3d, step {:.1} ms, {} solver iterations, length unit {} m):",
        v.settings.dt * 1e3,
        v.settings.solver_iterations,
        v.settings.length_unit
    );
    let _ = writeln!(
        o,
        "  nominal: facet {} ({}), settled {:.2} s after release, deepest penetration {:.2} mm, peak grasp force {:.2} N",
        n.replay.facet,
        if n.success { "the goal" } else { "FAILS" },
        n.replay.settle_time,
        n.replay.max_penetration * 1e3,
        n.replay.peak_joint_force
    );
    for w in verdict(n) {
        let _ = writeln!(o, "    {w}");
    }
    let _ = writeln!(
        o,
        "  turn about the grasp axis while held: planar and 3D differ by at most {:.2} deg",
        v.max_turn_difference.to_degrees()
    );
    let recorded = v.samples.iter().filter(|s| s.recorded.is_some()).count();
    let _ = writeln!(
        o,
        "  recorded draws: {recorded}, predicted {:.0}% succeed, 3D {:.0}%; agreement {:.0}%",
        v.predicted_fraction * 100.0,
        v.replay_fraction_recorded * 100.0,
        v.agreement * 100.0
    );
    if let Some(l) = &v.landing_place {
        let _ = writeln!(
            o,
            "  where the recorded draws that land in both come to rest, from the nominal's (95th percentile, {} draws): planar {:.1} mm, 3D {:.1} mm; draw by draw they differ by {:.1} mm",
            l.draws,
            l.planar * 1e3,
            l.replay * 1e3,
            l.gap * 1e3
        );
    }
    if v.samples.len() > recorded {
        let _ = writeln!(
            o,
            "  all {} draws (with fresh ones): 3D {:.0}% succeed",
            v.samples.len(),
            v.replay_fraction * 100.0
        );
    }
    for (i, s) in v.samples.iter().enumerate() {
        let disagree = s.predicted_success.is_some_and(|p| p != s.success);
        if s.success && !disagree {
            continue;
        }
        let label = s
            .recorded
            .map_or(format!("fresh {i}"), |k| format!("draw {k}"));
        let pred = match s.predicted_success {
            Some(true) => "predicted to land",
            Some(false) => "predicted to fail",
            None => "no prediction",
        };
        let why = verdict(s);
        let _ = writeln!(
            o,
            "    {label}: {pred}; 3D {}{}{}",
            if s.success { "lands" } else { "fails" },
            if why.is_empty() { "" } else { ": " },
            why.join("; ")
        );
    }
    o
}

/// The calibration table `pivot verify --report` prints: per plan the predicted success
/// fraction (its recorded draws), the 3D fraction over those draws and over all replayed ones,
/// the per-sample agreement and the largest turn difference while held; then the agreement
/// over every recorded draw and the largest gap between predicted and 3D fractions.
pub fn format_verification_report(rows: &[(String, crate::io::verify::Verification)]) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "  {:<32} {:>9} {:>8} {:>9} {:>7} {:>8} {:>9}",
        "plan", "predicted", "3D rec.", "3D all", "agree", "nominal", "turn deg"
    );
    let (mut n, mut agree) = (0usize, 0usize);
    let mut gap: f64 = 0.0;
    for (name, v) in rows {
        let rec: Vec<_> = v.samples.iter().filter(|s| s.recorded.is_some()).collect();
        n += rec.len();
        agree += rec
            .iter()
            .filter(|s| s.predicted_success == Some(s.success))
            .count();
        gap = gap.max((v.predicted_fraction - v.replay_fraction).abs());
        let short = if name.len() > 32 {
            &name[name.len() - 32..]
        } else {
            name
        };
        let _ = writeln!(
            o,
            "  {:<32} {:>8.0}% {:>7.0}% {:>8.0}% {:>6.0}% {:>8} {:>9.2}",
            short,
            100.0 * v.predicted_fraction,
            100.0 * v.replay_fraction_recorded,
            100.0 * v.replay_fraction,
            100.0 * v.agreement,
            if v.nominal.success { "lands" } else { "FAILS" },
            v.max_turn_difference.to_degrees()
        );
    }
    let _ = writeln!(
        o,
        "{} plans; per-sample agreement {:.1}% over {n} recorded draws; largest gap between predicted and 3D fractions {:.0} points",
        rows.len(),
        if n > 0 { 100.0 * agree as f64 / n as f64 } else { 0.0 },
        100.0 * gap
    );
    o
}
