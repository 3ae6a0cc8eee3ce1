//! Walls beyond the axis-aligned tank: a sloped bed, periodicity in x, and particle shifting.

use e2e::{assert_sane, scratch};
use isph::run::run_with;
use isph::Scene;

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text).expect("test scene is valid")
}

#[test]
fn periodic_layer_at_rest_stays_at_rest() {
    // a 0.3 m layer over a flat bed, periodic in x: no side walls, no corners
    let s = scene(
        r#"
name = "periodic_layer"
[numerics]
dx_m = 0.02
kernel = "wendland_c2"
h_over_dx = 2.0
t_end_s = 1.0
time_step = { mode = "adaptive", dt_max_s = 0.005 }
[fluid]
density_kg_m3 = 1000.0
rheology = { model = "newtonian", viscosity_pa_s = 1.0e-3 }
regions = [{ shape = "rectangle", x_min_m = 0.0, x_max_m = 0.4, y_min_m = 0.0, y_max_m = 0.3 }]
[[walls]]
points_m = [[0.0, 0.0], [0.4, 0.0]]
solid_side = "right"
[periodic]
x_min_m = 0.0
x_max_m = 0.4
[output]
times_s = [1.0]
vtu = false
"#,
    );
    let (sum, sim) = run_with(s, &scratch("periodic"), true).unwrap();
    assert_sane(&sum, &sim, 0.0, 0.4, 0.0);
    let h = compare::reproduce::hydrostatic_check(&sim, 0.3);
    // Periodicity leaves no seam: the layer stays at rest (measured 0.37 % of sqrt(gH); bound as
    // for the tank, 1 %) with the hydrostatic gradient (measured within 0.1 % of rho g in the
    // interior; bound 2 %). The two surface rows settle about half a spacing lower, which shows
    // as a bottom pressure 3.6 % below rho g H for this shallow layer (H = 15 dx); the
    // surface treatment is the tank's, tested there.
    assert!(h.max_speed_m_s < 0.01 * h.sqrt_gh_m_s, "{h:?}");
    let p = &sim.particles;
    let interior: Vec<(f64, f64)> = (0..p.n_fluid)
        .filter(|&i| p.pos[i].y < 0.2)
        .map(|i| (p.pos[i].y, p.pressure[i]))
        .collect();
    let n = interior.len() as f64;
    let (sy, sp) = interior.iter().fold((0.0, 0.0), |a, q| (a.0 + q.0, a.1 + q.1));
    let (syy, syp) = interior
        .iter()
        .fold((0.0, 0.0), |a, q| (a.0 + q.0 * q.0, a.1 + q.0 * q.1));
    let slope = (n * syp - sy * sp) / (n * syy - sy * sy);
    let rho_g = 1000.0 * 9.81;
    assert!(
        (-slope / rho_g - 1.0).abs() < 0.02,
        "interior gradient {} Pa/m against rho g {rho_g}",
        -slope
    );
    // every particle stayed inside the period
    assert!(sim.particles.pos[..sim.particles.n_fluid]
        .iter()
        .all(|p| p.x >= 0.0 && p.x < 0.4));
}

#[test]
fn water_on_a_slope_never_crosses_the_bed() {
    // a tank whose bed rises at 30 degrees from x = 0.2 m: water released on it slides down
    let s = scene(
        r#"
name = "slope"
[numerics]
dx_m = 0.01
t_end_s = 0.4
time_step = { mode = "adaptive", dt_max_s = 0.002 }
[fluid]
density_kg_m3 = 1000.0
rheology = { model = "newtonian", viscosity_pa_s = 1.0e-3 }
regions = [{ shape = "polygon", points_m = [[0.25, 0.03], [0.45, 0.145], [0.45, 0.30], [0.25, 0.30]] }]
[[walls]]
points_m = [[0.0, 0.4], [0.0, 0.0], [0.2, 0.0], [0.5, 0.1732], [0.5, 0.4]]
solid_side = "right"
[output]
times_s = [0.4]
vtu = false
"#,
    );
    let (sum, sim) = run_with(s, &scratch("slope"), true).unwrap();
    assert_sane(&sum, &sim, 0.0, 0.5, 0.0);
    // no fluid particle below the sloped bed line y = (x - 0.2) tan 30
    let tan30 = (30f64).to_radians().tan();
    for (i, p) in sim.particles.pos[..sim.particles.n_fluid].iter().enumerate() {
        let bed = ((p.x - 0.2) * tan30).max(0.0);
        assert!(
            p.y > bed,
            "particle {i} at ({:.4}, {:.4}) is below the bed {bed:.4}",
            p.x,
            p.y
        );
    }
    // the water went down the slope: the mean x moved left from its start (0.35 m)
    let mean_x: f64 = sim.particles.pos[..sim.particles.n_fluid]
        .iter()
        .map(|p| p.x)
        .sum::<f64>()
        / sim.particles.n_fluid as f64;
    assert!(mean_x < 0.33, "mean x {mean_x}");
}

#[test]
fn shifting_keeps_the_dam_break_front_and_the_mass() {
    let mut s = Scene::from_file(&e2e::data().join("scenes").join("dambreak_water_ko.toml")).unwrap();
    s.numerics.dx_m = 1.0 / 30.0;
    s.numerics.t_end_s = 0.36;
    s.output.times_s = vec![0.3477];
    s.shifting = Some(isph::scene::Shifting {
        coefficient: 2.0,
        max_shift_over_dx: 0.2,
        surface_band: false,
    });
    let out = scratch("shifting");
    let (sum, sim) = run_with(s, &out, true).unwrap();
    assert_sane(&sum, &sim, 0.0, 4.0, 0.0);
    assert!(sum.stage_seconds.get("shifting") > 0.0, "shifting ran");
    // the consensus front at T = 1.54 is Z = 2.08; shifting must not move it beyond 5 %
    let front = compare::front::read_front(&out).unwrap();
    let z = compare::front::interpolate(&front, 1.54 / (2.0f64 * 9.81).sqrt()).unwrap();
    assert!((z / 2.08 - 1.0).abs() < 0.05, "Z = {z}");
}

#[test]
fn position_divergence_surface_and_fixed_step_run_the_dam_break() {
    // the optional div r criterion (Lee et al. 2008) and a fixed step: the Martin & Moyce front
    // must stay within the 20 % band of the experiment at T = 1.219 (default scheme: +13 %)
    let mut s = Scene::from_file(&e2e::data().join("scenes").join("dambreak_water_mm.toml")).unwrap();
    s.numerics.dx_m = 0.05715 / 15.0;
    s.numerics.t_end_s = 0.07;
    s.numerics.time_step = isph::scene::TimeStep::Fixed { dt_s: 5e-4 };
    s.numerics.free_surface.position_divergence_min = Some(1.5);
    s.output.times_s = vec![];
    s.validate().unwrap();
    let out = scratch("divr");
    let (sum, sim) = run_with(s, &out, true).unwrap();
    assert_sane(&sum, &sim, 0.0, 1.0, 0.0);
    assert_eq!(sum.steps, 140, "fixed dt = 0.5 ms to 0.07 s");
    assert_eq!(
        sum.dt_limiters.get("fixed").copied().unwrap_or(0) + sum.dt_limiters.get("output").copied().unwrap_or(0),
        140
    );
    let a: f64 = 0.05715;
    let front = compare::front::read_front(&out).unwrap();
    let x = compare::front::interpolate(&front, 1.219 / (2.0 * 9.81 / a).sqrt()).unwrap();
    let err = x / a / 1.474 - 1.0;
    assert!(err.abs() < 0.2, "front error {err}");
}
