//! The CI gate on the free-surface RMS difference and the front error against the committed VOF
//! references (thresholds and their justification in `compare::ci_gate::LIMITS`), and proof that
//! it trips on real regressions, injected here into the scene, not into the solver.

use compare::ci_gate::{check, coarse, GateRow};
use e2e::{data, scratch};
use isph::scene::Rheology;
use isph::Scene;

fn scene(file: &str) -> Scene {
    coarse(Scene::from_file(&data().join("scenes").join(file)).unwrap()).unwrap()
}

fn show(label: &str, rows: &[GateRow]) {
    for r in rows {
        eprintln!(
            "{label}: {} {:?} t = {} s: {:.4} (limit {}) {}",
            r.scene,
            r.quantity,
            r.t_s,
            r.value,
            r.limit,
            if r.passed { "ok" } else { "FAILED" }
        );
    }
}

#[test]
fn the_solver_passes_the_gate() {
    for file in ["gate_submerged.toml", "gate_regular.toml", "dambreak_mud.toml"] {
        let rows = check(scene(file), &data(), &scratch(&format!("ci-gate-{file}"))).unwrap();
        show("as is", &rows);
        assert!(
            !rows.is_empty() && rows.iter().all(|r| r.passed),
            "{file} fails the CI gate"
        );
    }
}

/// The viscous term with its sign flipped (every stress coefficient negated): anti-diffusion.
#[test]
fn the_gate_catches_a_sign_error_in_the_viscous_term() {
    let mut s = scene("gate_regular.toml");
    if let Rheology::HerschelBulkley {
        yield_stress_pa,
        consistency_pa_sn,
        ..
    } = &mut s.fluid.rheology
    {
        *yield_stress_pa = -*yield_stress_pa;
        *consistency_pa_sn = -*consistency_pa_sn;
    } else {
        panic!("the gate scene is Herschel-Bulkley");
    }
    let rows = check(s, &data(), &scratch("ci-gate-sign")).unwrap();
    show("viscous sign error", &rows);
    assert!(
        rows.iter().any(|r| !r.passed),
        "a sign error in the viscous term must trip the gate"
    );
}

/// No particle recognised as a free-surface particle (threshold 0): the surface loses its
/// P = 0 condition.
#[test]
fn the_gate_catches_a_broken_free_surface_condition() {
    let mut s = scene("gate_regular.toml");
    s.numerics.free_surface.density_ratio = 0.0;
    let rows = check(s, &data(), &scratch("ci-gate-surface")).unwrap();
    show("broken free surface", &rows);
    assert!(
        rows.iter().any(|r| !r.passed),
        "a broken free-surface condition must trip the gate"
    );
}

/// A subtler regression that still runs to the end: the yield stress lost (tau_B = 0, the
/// mud a shear-thinning power-law fluid). The finite thresholds, not a crash, must catch it.
#[test]
fn the_gate_catches_a_lost_yield_stress() {
    for file in ["gate_submerged.toml", "gate_regular.toml", "dambreak_mud.toml"] {
        let mut s = scene(file);
        if let Rheology::HerschelBulkley { yield_stress_pa, .. } = &mut s.fluid.rheology {
            *yield_stress_pa = 0.0;
        }
        let rows = check(s, &data(), &scratch(&format!("ci-gate-no-yield-{file}"))).unwrap();
        show("no yield stress", &rows);
        assert!(
            rows.iter().all(|r| r.value.is_finite()),
            "{file}: the run itself must succeed"
        );
        assert!(
            rows.iter().any(|r| !r.passed),
            "{file}: losing the yield stress must trip the gate"
        );
    }
}
