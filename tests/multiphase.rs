//! Multi-phase ISPH (issue 8): several fluids in one scene, each with its own density and
//! rheology (`[[phases]]` in a scene), against hydrostatics and on the small landslide.
//!
//! Scenes in `data/scenes/multiphase/`; results and the study behind the numerics in
//! docs/multiphase.md.

use compare::line_fit;
use compare::multiphase::{phase_series, slope};
use e2e::{data, scratch};
use isph::run::run_with;
use isph::{Scene, Simulation};

fn scene(name: &str) -> Scene {
    Scene::from_file(&data().join("scenes").join("multiphase").join(name)).expect("shipped scene parses")
}

fn quiet_outputs(s: &mut Scene) {
    s.output.times_s = vec![];
    s.output.vtu = false;
    s.output.surface = false;
}

fn counts(sim: &Simulation) -> Vec<usize> {
    sim.particles.phase_counts()
}

/// Least-squares line P = a y + b through the fluid particles with y in (lo, hi).
fn fit(sim: &Simulation, lo: f64, hi: f64) -> (f64, f64) {
    let p = &sim.particles;
    let pts: Vec<(f64, f64)> = (0..p.n_fluid)
        .filter(|&i| p.pos[i].y > lo && p.pos[i].y < hi)
        .map(|i| (p.pos[i].y, p.pressure[i]))
        .collect();
    line_fit(&pts)
}

/// Light (1,000 kg/m^3, 0.2 m) over heavy (ratio x 1,000 kg/m^3, 0.2 m) at rest for 1 s, at the
/// two ends of the range of density ratios.
#[test]
fn two_layers_at_rest_keep_the_hydrostatic_pressure_and_its_kink() {
    let g = 9.81;
    for ratio in [1.2, 2.0] {
        let mut s = scene("two_layer_hydrostatic.toml");
        let rho_h = 1000.0 * ratio;
        s.phases[0].density_kg_m3 = rho_h;
        s.numerics.t_end_s = 1.0;
        quiet_outputs(&mut s);
        s.validate().unwrap();
        let before = Simulation::new(s.clone()).unwrap();
        let (sum, sim) = run_with(s, &scratch(&format!("two_layer_{ratio}")), true).unwrap();
        assert_eq!(sum.status, "completed");
        // each phase keeps its particles, so its mass is exact
        assert_eq!(counts(&sim), counts(&before));
        assert_eq!(sum.phases.len(), 2);
        // fits away from the bottom, the interface and the surface by one kernel support (4 dx)
        let dx = sim.scene.numerics.dx_m;
        let w = 4.0 * dx;
        let (a_l, b_l) = fit(&sim, 0.2 + w, 0.4 - w);
        let (a_h, b_h) = fit(&sim, w, 0.2 - w);
        let slope_l = -a_l / (1000.0 * g);
        let slope_h = -a_h / (rho_h * g);
        // the criterion: the kink within 2 % (measured at ratio 2, dx = 10 mm: 0.13 % and
        // 0.07 % after 2 s)
        assert!(
            (slope_l - 1.0).abs() < 0.02,
            "ratio {ratio}: light dP/dy {slope_l} of rho_l g"
        );
        assert!(
            (slope_h - 1.0).abs() < 0.02,
            "ratio {ratio}: heavy dP/dy {slope_h} of rho_h g"
        );
        let p_int_exact = 1000.0 * g * 0.2;
        for (name, p_int) in [("light", a_l * 0.2 + b_l), ("heavy", a_h * 0.2 + b_h)] {
            let e = (p_int - p_int_exact) / p_int_exact;
            assert!(
                e.abs() < 0.02,
                "ratio {ratio}: interface pressure from the {name} fit off by {e}"
            );
        }
        // at rest: the largest speed below 2 % of sqrt(g H) (measured 0.65 % at ratio 2 after 2 s;
        // before the Hu & Adams pressure force it was 9 %)
        let vmax = isph::diagnostics::max_speed(&sim.particles);
        assert!(vmax < 0.02 * (g * 0.4f64).sqrt(), "ratio {ratio}: speed {vmax} m/s");
        // no mixing: no particle more than one spacing on the wrong side of the interface
        let p = &sim.particles;
        let wrong = (0..p.n_fluid)
            .filter(|&i| (p.phase[i] == 1 && p.pos[i].y > 0.2 + dx) || (p.phase[i] == 0 && p.pos[i].y < 0.2 - dx))
            .count();
        assert_eq!(wrong, 0, "ratio {ratio}: particles across the interface");
    }
}

/// The quarter-scale landslide: the slide runs down the slope under the water and raises a wave,
/// each phase keeps its particles, and the slide stays one body.
#[test]
fn the_small_landslide_slides_under_water_and_raises_a_wave() {
    let mut s = scene("landslide_small.toml");
    quiet_outputs(&mut s);
    let before = Simulation::new(s.clone()).unwrap();
    let out = scratch("landslide_small");
    let (sum, sim) = run_with(s, &out, true).unwrap();
    assert_eq!(sum.status, "completed");
    assert_eq!(sum.particles_lost, 0);
    assert_eq!(counts(&sim), counts(&before));
    let dx = sim.scene.numerics.dx_m;
    let start = isph::diagnostics::phase_extent(&before.particles, &before.nb_star, 1, dx);
    let end = isph::diagnostics::phase_extent(&sim.particles, &sim.nb_star, 1, dx);
    // the toe starts at x = 0.1625 m; a slide accelerating at g (sin 45 - friction) would cover
    // up to 0.87 m in 0.5 s, the bed ends at 1 m: it must have moved, and by less than that
    assert!(
        end.x_max_m > start.x_max_m + 0.05,
        "slide front {} -> {}",
        start.x_max_m,
        end.x_max_m
    );
    assert!(end.x_max_m < 1.0, "slide front {}", end.x_max_m);
    assert!(
        end.y_max_m < start.y_max_m - 2.0 * dx,
        "slide top {} -> {}",
        start.y_max_m,
        end.y_max_m
    );
    // the slide stays one body: almost every slide particle has three or more slide neighbours
    // (phase_extent ignores those that do not; the count is the test of mixing)
    let p = &sim.particles;
    let stragglers = (0..p.n_fluid)
        .filter(|&i| p.phase[i] == 1 && isph::diagnostics::same_phase_neighbours(p, &sim.nb_star, i) < 3)
        .count();
    let n_slide = counts(&sim)[1];
    assert!(
        stragglers * 100 <= n_slide,
        "{stragglers} of {n_slide} slide particles torn off"
    );
    // the slide pushes the water: the surface rises above the still level of 0.4 m
    let rows = std::fs::read_to_string(out.join("phases.csv")).unwrap();
    let water_top = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(water_top > 0.4 + 0.5 * dx, "water surface never rose: {water_top}");
}

/// Slope of a column of a run's phases.csv against time over t in [t0, t1].
fn front_speed(out: &std::path::Path, column: &str, t0: f64, t1: f64) -> f64 {
    let d = compare::data::Dataset::read(&out.join("phases.csv")).unwrap();
    slope(&phase_series(&d, column).unwrap(), t0, t1)
}

/// Full-depth lock exchange, density ratio 1.05 (Boussinesq): both fronts at a constant speed
/// U = Fr sqrt(g' H), g' = g (rho_h - rho_l) / rho_h. Benjamin's (1968) energy-conserving theory
/// gives Fr = 0.5; Shin, Dalziel & Linden (2004) measured 0.47-0.48. Measured here at H/20,
/// fitted over t = 1-3 s: 0.435 (heavy) and 0.459 (light); at H/16 0.414 and 0.450, so the
/// numbers rise towards the experiment with resolution. The band [0.40, 0.55] is 20 % below and
/// 10 % above the theory: it holds what this resolution can reach and fails a front that is
/// held back (the cubic spline gave 0.30 for the heavy front) or runs away.
#[test]
fn lock_exchange_fronts_run_at_the_benjamin_froude_number() {
    let mut s = scene("lock_exchange.toml");
    s.numerics.t_end_s = 3.0;
    quiet_outputs(&mut s);
    let (rho_l, rho_h) = (s.fluid.density_kg_m3, s.phases[0].density_kg_m3);
    let u_ref = (9.81 * (rho_h - rho_l) / rho_h * 0.1f64).sqrt();
    let before = Simulation::new(s.clone()).unwrap();
    let out = scratch("lock_exchange");
    let (sum, sim) = run_with(s, &out, true).unwrap();
    assert_eq!(sum.status, "completed");
    assert_eq!(counts(&sim), counts(&before));
    let heavy = front_speed(&out, "heavy_x_max_m", 1.0, 3.0) / u_ref;
    let light = -front_speed(&out, "light_x_min_m", 1.0, 3.0) / u_ref;
    for (name, fr) in [("heavy", heavy), ("light", light)] {
        assert!((0.40..=0.55).contains(&fr), "{name} front Froude number {fr}");
    }
}
