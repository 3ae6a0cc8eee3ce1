//! A coarse convergence study (issue 6): the paper's mud dam break to t = 0.2 s at three particle
//! spacings (9, 6, 4.5 mm) with the committed 2.5 mm VOF result. The full studies are in
//! docs/convergence.md with their commands.
//!
//! What it checks: the study runs end to end (levels, error table, orders, figures) with the
//! time step proportional to dx (2, 1.33 and 1 ms), the ISPH error against its finest level falls
//! with dx (measured 0.99 mm at 9 mm, 0.47 at 6 mm; 1.24 and 0.41 with 1 ms at every level), and
//! the observed order of that norm is finite and positive (measured 1.82; 2.7 with 1 ms). The error against the
//! VOF is not asked to fall: at these spacings it is dominated by the difference of the two
//! models, 2.2-2.8 mm (docs/convergence.md).

use e2e::{data, scratch};
use isph::Scene;

#[test]
fn a_coarse_mud_study_has_a_finite_order_and_its_error_falls_with_dx() {
    let scene = Scene::from_file(&data().join("scenes").join("dambreak_mud.toml")).unwrap();
    let scene = isph::run::apply_overrides(
        scene,
        &isph::run::RunOptions {
            dx_m: None,
            t_end_s: Some(0.2),
            quiet: true,
        },
    )
    .unwrap();
    let opts = compare::converge::Options {
        scene,
        dx_m: vec![0.009, 0.006, 0.0045],
        cells_m: vec![0.0025],
        out: scratch("converge"),
        data: data(),
        // the committed level: the same numbers with or without OpenFOAM
        vof: compare::vof::VofMode::Committed,
        np: 2,
        fine_vof_max_dt_s: 1e-4,
        dt_rule: compare::converge::DtRule::Scaled,
        quiet: true,
        jobs: 1,
        mode: compare::jobs::Mode::Run,
    };
    let s = compare::converge::run(&opts).expect("the study runs");
    assert_eq!(s.levels.len(), 4);
    let mut isph: Vec<_> = s.errors.iter().filter(|e| e.solver == "isph" && e.t_s == 0.2).collect();
    isph.sort_by(|a, b| b.h_m.partial_cmp(&a.h_m).unwrap());
    assert_eq!(isph.len(), 3);
    let own: Vec<f64> = isph.iter().map(|r| r.rms_vs_own_finest_m).collect();
    assert!(
        own[0] > own[1] && own[1] > 0.0,
        "the error against the 4.5 mm run does not fall with dx: {own:?}"
    );
    assert!(isph.iter().all(|r| r.rms_vs_vof_finest_m.is_finite()), "{isph:?}");
    let slope = s
        .slopes
        .iter()
        .find(|r| r.solver == "isph" && r.norm == "rms_vs_own_finest" && r.t_s == 0.2)
        .expect("an ISPH slope")
        .slope;
    assert!(slope.is_finite() && slope > 0.0, "observed order {slope}");
    // the front and every station with a surface (x = 0.5 m; 1 and 1.5 m are still dry at
    // 0.2 s) get a Richardson row of the three ISPH levels
    let q: Vec<&str> = s.orders.iter().map(|o| o.quantity.as_str()).collect();
    assert_eq!(q, ["front_m", "eta_quarter_m"], "{:?}", s.orders);
    assert!(s.orders.iter().all(|o| !o.verdict.is_empty()));
    for f in ["error_vs_h.png", "error_vs_time.png"] {
        assert!(s.figures.iter().any(|p| p.to_string_lossy().ends_with(f)), "{f}");
    }
    assert!(s.report.exists());
}
