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

/// Start-up plane Poiseuille flow with the parameters of Morris, Fox & Zhu (1997): plates at
/// y = 0 and L = 1 mm, periodic over 0.5 mm, water (nu = 1e-6 m^2/s) driven by a body force of
/// 2e-4 m/s^2, dx = L/20. `numerics` and `fluid` are extra TOML lines of those tables; the time
/// step goes in `numerics`.
pub fn newtonian_channel(name: &str, t_end: f64, numerics: &str, fluid: &str) -> Scene {
    let text = format!(
        r#"
name = "{name}"
gravity_m_s2 = [2.0e-4, 0.0]
[numerics]
dx_m = 5.0e-5
t_end_s = {t_end}
{numerics}
[fluid]
density_kg_m3 = 1000.0
rheology = {{ model = "newtonian", viscosity_pa_s = 1.0e-3 }}
{fluid}
regions = [{{ shape = "rectangle", x_min_m = 0.0, x_max_m = 5.0e-4, y_min_m = 0.0, y_max_m = 1.0e-3 }}]
[[walls]]
points_m = [[0.0, 0.0], [5.0e-4, 0.0]]
solid_side = "right"
[[walls]]
points_m = [[0.0, 1.0e-3], [5.0e-4, 1.0e-3]]
solid_side = "left"
[periodic]
x_min_m = 0.0
x_max_m = 5.0e-4
[output]
times_s = []
vtu = false
surface = false
"#
    );
    Scene::from_toml_str(&text).expect("the channel scene is valid")
}

/// Whether OpenFOAM's interFoam is available to a test. In CI (`CI=true`) its absence fails the
/// test; elsewhere the test says plainly that it skipped.
pub fn openfoam_available(test: &str) -> bool {
    if openfoam_cases::locate().is_some() {
        return true;
    }
    let ci = std::env::var("CI").map(|v| v == "true").unwrap_or(false);
    assert!(
        !ci,
        "{test}: interFoam is not on PATH, and CI=true requires it (apt-get install -y openfoam)"
    );
    note_skipped(test, "interFoam is not on PATH (apt-get install -y openfoam to run it)");
    false
}

/// Says that `test` skipped and why: on stderr, and as a line of the file named by
/// `TEST_SKIP_LOG` when set, which `.ci/run` counts (a CI run with a skipped test fails).
pub fn note_skipped(test: &str, why: &str) {
    eprintln!("SKIPPED {test}: {why}");
    if let Ok(path) = std::env::var("TEST_SKIP_LOG") {
        use std::io::Write;
        if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(path) {
            let _ = writeln!(f, "{test}: {why}");
        }
    }
}
