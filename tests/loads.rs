//! Pressure probes and wall forces (issue 22): a tank at rest against hydrostatics, the
//! impact time of the Lobovsky et al. (2014) dam break against the experiment, and the force on
//! the gate plate against interFoam.

use e2e::{data, scratch};
use isph::run::{apply_overrides, run_with, RunOptions};
use isph::Scene;

fn column(path: &std::path::Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("{name} in {header:?}"));
    lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect()
}

#[test]
fn tank_at_rest_probes_read_hydrostatic_pressure_and_walls_carry_the_water() {
    // the shipped tank: water 0.5 m deep, 0.5 m wide, dx = 0.02 m
    let text = std::fs::read_to_string(data().join("scenes/hydrostatic.toml"))
        .unwrap()
        .replace(
            "times_s = [0.5, 1.0]",
            "times_s = [1.0]\nhistory_interval_s = 0.1\nvtu = false\n\
             pressure_probes_m = [[0.25, 0.0], [0.0, 0.25], [0.25, 0.25], [0.25, 0.7]]\nwall_forces = true",
        );
    let scene = Scene::from_toml_str(&text).unwrap();
    let out = scratch("loads-hydrostatic");
    let (s, _) = run_with(scene, &out, true).unwrap();
    assert_eq!(s.status, "completed");
    let (rho, g, h) = (1000.0, 9.81, 0.5);
    let probes = out.join("pressure_probes.csv");
    let last = |c: &str| *column(&probes, c).last().unwrap();
    // Tolerance 2 %: one particle row of depth is 4 % of rho g H here, so a probe that read the
    // wrong row, or a wall value without its extrapolation, would miss by twice that; measured
    // +0.5 % (bed), +0.7 % (wall at mid depth), +1.0 % (mid depth in the fluid).
    for (c, want) in [
        ("p_0_pa", rho * g * h),
        ("p_1_pa", rho * g * h / 2.0),
        ("p_2_pa", rho * g * h / 2.0),
    ] {
        let got = last(c);
        assert!(
            (got / want - 1.0).abs() < 0.02,
            "{c}: {got:.1} Pa, hydrostatic {want:.1} Pa"
        );
    }
    assert_eq!(last("p_3_pa"), 0.0, "a probe above the water is dry");
    let forces = out.join("wall_forces.csv");
    let f = |c: &str| *column(&forces, &format!("wall0_{c}_n_m")).last().unwrap();
    // segments of the tank: 0 the left wall (downwards), 1 the bed, 2 the right wall
    let (side, weight) = (rho * g * h * h / 2.0, rho * g * h * 0.5);
    // Same 2 % (a row of depth changes the side force by 8 %); measured -0.7 % on each side
    // wall; the bed takes -1.1 % of the weight and the two corners' diagonals the rest (the
    // three segments together +0.3 %).
    let (left, right) = (f("seg0_pressure_fx"), f("seg2_pressure_fx"));
    assert!(
        (-left / side - 1.0).abs() < 0.02,
        "left wall pushed {left:.1} N/m, rho g H^2/2 = {side:.1} outwards"
    );
    assert!(
        (right / side - 1.0).abs() < 0.02,
        "right wall pushed {right:.1} N/m, rho g H^2/2 = {side:.1}"
    );
    let fy: f64 = ["seg0", "seg1", "seg2"]
        .iter()
        .map(|s| f(&format!("{s}_pressure_fy")))
        .sum();
    assert!(
        (-fy / weight - 1.0).abs() < 0.02,
        "walls carry {fy:.1} N/m, the water weighs {weight:.1}"
    );
    assert!(
        (-f("seg1_pressure_fy") / weight - 1.0).abs() < 0.03,
        "the bed carries the weight"
    );
    // at rest the viscous force is round-off: below 1e-6 of the weight
    for c in ["seg0_viscous_fx", "seg1_viscous_fy", "seg2_viscous_fy"] {
        assert!(f(c).abs() < 1e-6 * weight, "{c} = {:e}", f(c));
    }
}

/// The shipped tank filled with the paper's mud (Herschel-Bulkley, Papanastasiou m = 100 s: a
/// rest viscosity of 2,500 Pa s), implicit viscosity, at rest to 1 s with the wall velocity
/// `wall_velocity`: (bed viscous fy, bed probe, walls' total fy), the first and last as
/// fractions of the weight, the probe of rho g H.
fn mud_tank_at_rest(wall_velocity: &str) -> (f64, f64, f64) {
    let text = std::fs::read_to_string(data().join("scenes/hydrostatic.toml"))
        .unwrap()
        .replace(
            "times_s = [0.5, 1.0]",
            "times_s = [1.0]\nhistory_interval_s = 0.1\nvtu = false\n\
             pressure_probes_m = [[0.25, 0.0]]\nwall_forces = true",
        )
        .replace(
            "density_kg_m3 = 1000.0\nrheology = { model = \"newtonian\", viscosity_pa_s = 1.0e-3 }",
            "density_kg_m3 = 1200.0\nrheology = { model = \"herschel_bulkley\", yield_stress_pa = 25.0, \
             consistency_pa_sn = 0.07, index = 0.5, regularisation = { kind = \"papanastasiou\", m_s = 100.0 } }",
        )
        .replace(
            "time_step = {",
            &format!("viscosity = {{ wall_velocity = \"{wall_velocity}\" }}\ntime_step = {{"),
        );
    assert!(
        text.contains("herschel_bulkley") && text.contains("wall_forces") && text.contains("wall_velocity"),
        "the mud replaced the water"
    );
    let scene = Scene::from_toml_str(&text).unwrap();
    let out = scratch(&format!("loads-mud-tank-{wall_velocity}"));
    let (s, _) = run_with(scene, &out, true).unwrap();
    assert_eq!(s.status, "completed");
    let (rho, g, h) = (1200.0, 9.81, 0.5);
    let weight = rho * g * h * 0.5;
    let forces = out.join("wall_forces.csv");
    let f = |c: &str| *column(&forces, &format!("wall0_{c}_n_m")).last().unwrap();
    let bed = *column(&out.join("pressure_probes.csv"), "p_0_pa").last().unwrap();
    let fy: f64 = ["seg0", "seg1", "seg2"]
        .iter()
        .flat_map(|s| ["pressure_fy", "viscous_fy"].map(|part| f(&format!("{s}_{part}"))))
        .sum();
    (f("seg1_viscous_fy") / weight, bed / (rho * g * h), -fy / weight)
}

#[test]
fn mud_tank_at_rest_carries_its_weight_on_the_bed_by_pressure_with_the_tangential_mirror() {
    // `shepard_tangential` mirrors only the tangential part of the fluid's velocity at the wall
    // (boundary/adami2012.rs): the bed carries the mud by pressure. Measured: bed viscous force
    // 0.00 % of the weight, bed probe -1.2 % of rho g H, walls together -0.15 %. Bounds 0.5 %,
    // 3 % and 2 % (as for the water above): a tenth and a half of the default mirror's fault,
    // measured below.
    let (viscous, probe, total) = mud_tank_at_rest("shepard_tangential");
    assert!(
        viscous.abs() < 0.005,
        "the bed carries {:.2} % of the weight by viscous force",
        100.0 * viscous
    );
    assert!((probe - 1.0).abs() < 0.03, "bed pressure {:.3} rho g H", probe);
    assert!((total - 1.0).abs() < 0.02, "walls carry {:.4} of the weight", total);
    // The default (`shepard`, the full mirror of Adami et al. 2012, Eq. 22) holds back the
    // predictor's g dt at the bed: measured 5.1 % of the weight as a viscous force on the bed,
    // its pressure 6.7 % below rho g H. The docs state that bias (docs/validation.md, "ISPH's
    // wall loads on a viscous bed"); this holds the statement to the code.
    let (viscous, probe, total) = mud_tank_at_rest("shepard");
    assert!(
        viscous < -0.02,
        "the default mirror's bed viscous force: {:.2} %",
        100.0 * viscous
    );
    assert!(probe < 0.96, "the default mirror's bed pressure: {:.3} rho g H", probe);
    assert!((total - 1.0).abs() < 0.02, "walls carry {:.4} of the weight", total);
}

#[test]
fn lobovsky_plateau_and_impact_match_the_experiment_and_the_far_wall_load_the_vof() {
    // 6 mm (5,000 particles, half the scene's 3 mm) to t = 0.97 s, T = 5.55: the impact and the
    // plateau after it, with the scene's turbulent bed (Smagorinsky LES) and density relaxation
    let scene = Scene::from_file(&data().join("scenes/dambreak_water_lobovsky.toml")).unwrap();
    let mut scene = apply_overrides(
        scene,
        &RunOptions {
            dx_m: Some(0.006),
            t_end_s: Some(0.97),
            quiet: true,
        },
    )
    .unwrap();
    scene.output.vtu = false;
    scene.output.surface = false;
    let out = scratch("loads-lobovsky");
    let (s, _) = run_with(scene, &out, true).unwrap();
    assert_eq!(s.status, "completed");
    let (h, rho, g) = (compare::loads::LOBOVSKY_H_M, 997.0, 9.81);
    let (ts, ps) = ((g / h).sqrt(), rho * g * h);
    let probes = compare::loads::read_probes(&out, ts, ps).unwrap();
    let sensors =
        compare::loads::read_sensors(&data().join("experiments").join(compare::loads::LOBOVSKY_FILE)).unwrap();
    let isph = compare::loads::SensorMetrics::of(&probes[0]);
    let exp = compare::loads::SensorMetrics::of(&sensors[0].history);
    // Issue 22's plateau floor at S1: the mean P over 3.5 <= T <= 5.5 within 15 % of the
    // experiment's 0.593. Measured 0.630 (+6.2 %) here; runs that differ only in round-off
    // (Poisson tolerance 0.9 / 1.1e-8) read 0.658 / 0.630 (+11.0 / +6.2 %), and the other
    // spacings +5 / +11 / +7 % at 8 / 4 / 3 mm. A laminar bed (the scene without its
    // [turbulence]) reads 0.836, +41 %, and a free-slip bed +62 %: either trips it.
    let plateau_error = isph.plateau_mean_p / exp.plateau_mean_p - 1.0;
    assert!(
        plateau_error.abs() < 0.15,
        "S1 plateau P = {:.3}, experiment {:.3} ({:+.1} %)",
        isph.plateau_mean_p,
        exp.plateau_mean_p,
        100.0 * plateau_error
    );
    // The impact at S1 against the experiment's T = 2.427. The bed's eddy viscosity holds the
    // surge's tip back by what falls with dx: 0.107 / 0.075 / 0.033 / 0.022 T late at 8 / 6 / 4 /
    // 3 mm, so issue 22's 0.05 is met from 4 mm on (shown at the scene's 3 mm by `compare
    // reproduce`, a stated bound). At this 6 mm: 0.075 late, 0.080 / 0.069 in the two round-off
    // runs; a Smagorinsky constant 0.14 instead of 0.1 (twice the eddy viscosity) reads 0.098,
    // so 0.09 holds the round-off and trips a bed with twice the friction. The early edge is
    // the floor's own 0.05 (a free-slip bed, the least friction, arrives 0.018 early).
    assert!(
        (-0.05..0.09).contains(&(isph.impact_t - exp.impact_t)),
        "impact at T = {:.3}, experiment {:.3}",
        isph.impact_t,
        exp.impact_t
    );
    // the impact is a pressure peak well above the column's hydrostatic pressure
    assert!(isph.peak_p > 1.0, "peak P = {:.2}", isph.peak_p);
    // The load on the far wall over the plateau 3.5 <= T <= 5.5 against the committed 5 mm
    // interFoam reference (data/reference/dambreak_water_lobovsky), as F / (rho g H^2): ISPH
    // measured 0.273 / 0.277 / 0.240 / 0.263 at 8 / 6 / 4 / 3 mm (0.279 / 0.287 / 0.244 at
    // 8 / 6 / 4 mm with the laminar bed), the VOF 0.271, so ISPH lies within -11 % / +2 % of it
    // at every spacing; 15 % holds that spread with room for the coarse run's noise, and a load
    // that lost the far wall's share of the impact (a wall force
    // summed over the wrong segment, or a sign) misses it by far more.
    let plateau = |dir: &std::path::Path| {
        let f = compare::loads::read_wall_force(dir, 0, 2).unwrap();
        let v: Vec<f64> = f
            .iter()
            .filter(|p| (3.5..=5.5).contains(&(p.0 * ts)))
            .map(|p| p.1 / (rho * g * h * h))
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (fi, fv) = (
        plateau(&out),
        plateau(&data().join("reference/dambreak_water_lobovsky")),
    );
    assert!(
        (fi / fv - 1.0).abs() < 0.15,
        "far-wall load over the plateau {fi:.3} rho g H^2, VOF {fv:.3}"
    );
}

/// The horizontal force on the gate plate at the paper's 2.8 mm, ISPH against the committed
/// 2.5 mm interFoam reference over 0.05-0.2 s, as RMS relative to the VOF's mean force.
fn gate_plate_force_rms(name: &str) -> f64 {
    let mut scene = Scene::from_file(&data().join(format!("scenes/{name}.toml"))).unwrap();
    scene.output.vtu = false;
    let out = scratch(&format!("loads-{name}"));
    let (s, _) = run_with(scene.clone(), &out, true).unwrap();
    assert_eq!(s.status, "completed");
    let plate = scene
        .walls
        .iter()
        .position(|w| w.solid_side == isph::boundary::SolidSide::Both)
        .expect("the gate scene has a two-sided plate");
    let (c, _) = compare::loads::force_comparison(
        name,
        &out,
        &data().join("reference").join(name),
        plate,
        0,
        compare::gate::FORCE_WINDOW_S,
        &out,
    )
    .unwrap();
    c.relative_rms()
}

#[test]
fn gate_plate_force_agrees_with_the_vof_within_ten_percent_rms() {
    // Issue 22's floor: 10 % RMS of the VOF's mean force over 0.05-0.2 s. Measured 8.6 %
    // (submerged) and 9.9 % (regular) with each row the mean of two consecutive steps' loads,
    // as the VOF's rows are; one step's loads per row gave 18.2 / 21.0 % (the step-to-step
    // swing of the projection's pressure), the square lattice's 1.5 dx gap at the plate 24 /
    // 25 %. The bound is the floor itself: the regular gate meets it by 0.1 point.
    for name in ["gate_submerged", "gate_regular"] {
        let rms = gate_plate_force_rms(name);
        assert!(
            rms < 0.10,
            "{name}: plate force {:.1} % RMS of the VOF's mean",
            100.0 * rms
        );
    }
}
