//! Mud under a gate (paper case 4b): the ISPH scenes run to 0.2 s without instability, and
//! their free surface follows the committed VOF reference.

use e2e::{assert_sane, data, run_scene};

/// Both gate scenes at their default (the paper's) spacing, 2.8 mm with 3,671 and 4,835
/// particles, against the committed 2.5 mm interFoam solutions.
///
/// Tolerance 5.5 mm RMS of the surface elevation: measured 1.9-4.2 mm; the VOF reference itself
/// moves by up to 2.3 mm RMS between 5 and 2.5 mm cells (1.8 mm between 2.5 and 1.25 mm). The mud
/// without its yield stress differs from this VOF surface by 5.8-8.2 mm at 1.5 dx
/// (tests/ci_gate.rs), so 5.5 mm is the tightest bound that keeps a third of margin over the
/// measured worst case; the finer thresholds of the CI gate are in data/gate_limits.toml.
#[test]
fn gates_run_to_the_end_and_follow_the_vof_surface() {
    for (file, bound_mm) in [("gate_submerged.toml", 5.5), ("gate_regular.toml", 5.5)] {
        let (s, sim, out) = run_scene(file, None, None);
        assert_sane(&s, &sim, 0.0, 0.7, 0.0);
        assert_eq!(s.viscous_not_converged, 0, "{file}");
        assert_eq!(s.poisson_not_converged, 0, "{file}");
        let name = file.trim_end_matches(".toml");
        for t in compare::gate::PROFILE_TIMES {
            let a = compare::profile::read_surface(&out, t).unwrap();
            let b = compare::profile::read_surface(&data().join("reference").join(name), t).unwrap();
            let d = compare::profile::height_difference(&a, &b, 0.0, 0.7, 0.001);
            let (rms, n) = (d.rms_m, d.points);
            eprintln!("{name} t = {t}: RMS {:.2} mm over {n} points", 1e3 * rms);
            assert!(n > 600, "{name} t = {t}: the surfaces overlap on {n} points");
            assert!(rms < bound_mm * 1e-3, "{name} t = {t}: RMS {:.2} mm", 1e3 * rms);
        }
    }
}
