//! The log-law wall function and the side walls of `[wall_function]`
//! (`isph::boundary::wall_function`), on a water layer driven along a periodic channel by a
//! body force, where both have an answer in closed form.

use e2e::scratch;
use isph::boundary::wall_function::{friction_velocity, mean_friction_velocity};
use isph::run::run_with;
use isph::Scene;

/// A water layer 0.2 m long and `depth` deep over a bed at y = 0, periodic in x, driven by
/// g_x = 1 m/s^2 from rest; `bed` is the bed's slip, `extra` further tables.
fn channel(depth: f64, bed: &str, extra: &str, t_end: f64) -> Scene {
    let text = format!(
        r#"
name = "channel"
gravity_m_s2 = [1.0, -9.81]
[numerics]
dx_m = 0.005
t_end_s = {t_end}
time_step = {{ mode = "adaptive", dt_max_s = 0.002 }}
[fluid]
density_kg_m3 = 1000.0
rheology = {{ model = "newtonian", viscosity_pa_s = 1.0e-3 }}
regions = [{{ shape = "rectangle", x_min_m = 0.0, x_max_m = 0.2, y_min_m = 0.0, y_max_m = {depth} }}]
[[walls]]
points_m = [[0.0, 0.0], [0.2, 0.0]]
solid_side = "right"
slip = "{bed}"
[periodic]
x_min_m = 0.0
x_max_m = 0.2
{extra}
[output]
times_s = [{t_end}]
vtu = false
surface = false
history_interval_s = 0.01
wall_forces = true
"#
    );
    Scene::from_toml_str(&text).expect("test scene is valid")
}

fn mean_u(sim: &isph::Simulation, keep: impl Fn(f64) -> bool) -> f64 {
    let p = &sim.particles;
    let u: Vec<f64> = (0..p.n_fluid)
        .filter(|&i| keep(p.pos[i].y))
        .map(|i| p.vel[i].x)
        .collect();
    u.iter().sum::<f64>() / u.len() as f64
}

#[test]
fn side_walls_decelerate_the_layer_as_the_integrated_log_law_says() {
    // A free-slip bed and side walls W = 10 mm apart: the layer stays uniform, so its velocity
    // follows dU/dt = g_x - 2 u_*(U)^2 / W with u_* of the log law over delta = W/2
    // (mean_friction_velocity), integrated here with RK4 at 0.1 ms.
    let w = 0.01;
    let t_end = 1.0;
    let s = channel(
        0.05,
        "free_slip",
        &format!("[wall_function]\nside_walls_width_m = {w}"),
        t_end,
    );
    let (sum, sim) = run_with(s, &scratch("wf-side"), true).unwrap();
    assert_eq!(sum.status, "completed");
    let nu = 1e-6;
    let f = |u: f64| {
        let us = mean_friction_velocity(u, 0.5 * w, nu);
        1.0 - 2.0 * us * us / w
    };
    let (mut u, h) = (0.0, 1e-4);
    for _ in 0..(t_end / h).round() as usize {
        let k1 = f(u);
        let k2 = f(u + 0.5 * h * k1);
        let k3 = f(u + 0.5 * h * k2);
        let k4 = f(u + h * k3);
        u += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    let got = mean_u(&sim, |_| true);
    println!("U = {got:.5} m/s, the log law's {u:.5} m/s");
    // without side walls the layer would reach g_x t = 1 m/s; the law holds it 15 % lower
    assert!(u < 0.9, "the test must feel the side walls: U = {u}");
    // Measured 0.79848 against 0.80094 m/s (-0.31 %): the solver's forward Euler at its 1-2 ms
    // steps against RK4. 1 % holds that; the side walls take 20 % off the frictionless 1 m/s.
    assert!((got / u - 1.0).abs() < 0.01, "U = {got:.5} m/s, the log law's {u:.5}");
}

#[test]
fn the_bed_stress_of_the_wall_function_is_the_log_laws() {
    // A no-slip bed under a 50 mm layer driven from rest: after 0.3 s the flow above the first
    // rows is still nearly uniform, and the bed's viscous force per metre of bed should be
    // rho u_*^2 with u_* of the log law at the first row (y = dx/2) and its mean velocity.
    let t_end = 0.3;
    let out = scratch("wf-bed");
    let s = channel(0.05, "no_slip", "[wall_function]", t_end);
    let (sum, sim) = run_with(s.clone(), &out, true).unwrap();
    assert_eq!(sum.status, "completed");
    let dx = 0.005;
    let u1 = mean_u(&sim, |y| y < dx);
    let us = friction_velocity(u1, 0.5 * dx, 1e-6).expect("turbulent at the first row");
    let expected = 1000.0 * us * us;
    // the viscous x-force of the fluid on the bed at t_end, per metre of bed (the pressure's
    // x-component on a flat bed is noise of the projection, +-0.5 N/m here)
    let bed = |dir: &std::path::Path| {
        let df = compare::table::read_csv(&dir.join("wall_forces.csv")).unwrap();
        let fx = compare::table::f64_column(&df, "wall0_seg0_viscous_fx_n_m").unwrap();
        fx.last().unwrap() / 0.2
    };
    let got = bed(&out);
    println!("bed stress {got:.3} Pa, the log law's {expected:.3} Pa at U1 = {u1:.4} m/s");
    // Measured 0.365 Pa against 0.382 (-4.4 %): the stress is spread over the rows within a
    // kernel support of the bed, each taking u_* at its own y and velocity, and the shares sum
    // to the bed's length only to the kernel's truncation. 10 % holds that; the first form
    // tried, the wall viscosity rho u_*^2 y / U_t in the pair's Morris term, gave 6.5 times
    // the law here.
    assert!(
        (got / expected - 1.0).abs() < 0.10,
        "bed stress {got:.3} Pa, log law {expected:.3} Pa"
    );
    // the resolved laminar shear alone is weaker at this y+ of about 27 (measured 0.104 Pa,
    // 0.28 of the wall function's)
    let laminar_out = scratch("wf-bed-laminar");
    let (_, _) = run_with(channel(0.05, "no_slip", "", t_end), &laminar_out, true).unwrap();
    let laminar = bed(&laminar_out);
    println!("laminar bed stress {laminar:.3} Pa");
    assert!(
        laminar.abs() < 0.5 * got.abs(),
        "laminar {laminar:.3} Pa against {got:.3} Pa"
    );
}
