//! Helpers shared by the end-to-end tests.

use isph::run::{apply_overrides, run_with, RunOptions, Summary};
use isph::{Scene, Simulation};
use std::path::{Path, PathBuf};

/// The repository's `data/` directory.
pub fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("data")
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isph-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Loads a shipped scene, with optional spacing and end-time overrides, and runs it.
pub fn run_scene(file: &str, dx: Option<f64>, t_end: Option<f64>) -> (Summary, Simulation, PathBuf) {
    let scene = Scene::from_file(&data().join("scenes").join(file)).expect("shipped scene parses");
    let scene = apply_overrides(
        scene,
        &RunOptions {
            dx_m: dx,
            t_end_s: t_end,
            quiet: true,
        },
    )
    .expect("overrides are valid");
    let out = scratch(file.trim_end_matches(".toml"));
    let (s, sim) = run_with(scene, &out, true).expect("run completes");
    (s, sim, out)
}

/// Checks every run must pass: finished, mass exact, every value finite, no fluid particle
/// outside the box [x0, x1] x [y0, inf) or lost.
pub fn assert_sane(s: &Summary, sim: &Simulation, x0: f64, x1: f64, y0: f64) {
    assert_eq!(s.status, "completed");
    assert_eq!(s.mass_drift, 0.0, "mass must be exact: particles carry fixed masses");
    assert_eq!(s.particles_lost, 0);
    let p = &sim.particles;
    for i in 0..p.n_fluid {
        let (r, v) = (p.pos[i], p.vel[i]);
        assert!(
            r.x.is_finite() && r.y.is_finite() && v.x.is_finite() && v.y.is_finite() && p.pressure[i].is_finite(),
            "particle {i} not finite"
        );
        assert!(
            r.x > x0 && r.x < x1 && r.y > y0,
            "particle {i} at ({}, {}) is outside the walls",
            r.x,
            r.y
        );
    }
}
