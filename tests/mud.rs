//! The mud dam break of the paper (case 4a, `data/scenes/dambreak_mud.toml`) at coarse spacing,
//! and implicit against explicit viscosity (issue 3).

use compare::front::read_front;
use compare::mud::ritter_front as ritter;
use e2e::{assert_sane, data, newtonian_channel, scratch};
use isph::rheology::Regularisation;
use isph::run::{apply_overrides, run_with, RunOptions};
use isph::scene::Rheology;
use isph::Scene;

#[test]
fn implicit_mud_dam_break_is_stable_at_the_paper_dt_and_slower_than_ritter() {
    // dx = 11 mm (450 particles), to 0.45 s, inside the bound's validity (t < 0.48 s), with
    // Papanastasiou m = 1000 s (25,000 Pa s at rest; the scene's 100 s gives only 82 x at this dx)
    let dx = 0.011;
    let mut scene = Scene::from_file(&data().join("scenes").join("dambreak_mud.toml")).unwrap();
    if let Rheology::HerschelBulkley { regularisation, .. } = &mut scene.fluid.rheology {
        *regularisation = Regularisation::Papanastasiou { m_s: 1000.0 };
    }
    let scene = apply_overrides(
        scene,
        &RunOptions {
            dx_m: Some(dx),
            t_end_s: Some(0.45),
            quiet: true,
        },
    )
    .unwrap();
    let out = scratch("mud-dambreak");
    let (s, sim) = run_with(scene, &out, true).unwrap();
    assert_sane(&s, &sim, 0.0, 2.0, 0.0);
    assert_eq!(s.viscous_step, "implicit");
    // the paper's fixed dt = 0.001 s all the way, although the regularisation (Papanastasiou,
    // m = 100 s: 2,500 Pa s at rest) puts the explicit limit more than 100 times lower
    assert_eq!(s.max_dt_s, 0.001);
    assert!(s.min_dt_s > 0.999e-3, "dt shrank to {}", s.min_dt_s);
    let explicit = s.explicit_viscous_dt_limit_s.unwrap();
    eprintln!(
        "explicit viscous limit {explicit:.3e} s, {:.0} x below dt",
        1e-3 / explicit
    );
    assert!(explicit <= 1e-5, "explicit limit {explicit:.3e} s: not 100 x below dt");
    assert_eq!(s.viscous_not_converged, 0);
    let front = read_front(&out).unwrap();
    for &(t, x) in &front {
        // the front is the outermost particle plus dx/2, so it carries dx/2 of slack
        assert!(
            x <= ritter(t) + 0.5 * dx,
            "front {x:.4} m at t = {t:.3} s passes Ritter {:.4} m",
            ritter(t)
        );
    }
    // and it moves: a stuck plug would pass the test above
    let (t_last, x_last) = *front.last().unwrap();
    eprintln!("front at {t_last:.2} s: {x_last:.3} m (Ritter {:.3} m)", ritter(t_last));
    assert!(x_last > 0.6, "front only reached {x_last:.3} m");
    // the turbulence parameter of Eq. (8) is in the fields, with the viscosity and shear rate
    let vtu = std::fs::read_to_string(out.join("fields").join("t_0.2000.vtu")).unwrap();
    for field in [
        "turbulence_parameter",
        "viscosity_pa_s",
        "shear_rate_1_s",
        "pressure",
        "velocity",
    ] {
        assert!(vtu.contains(&format!("Name=\"{field}\"")), "no {field} in the VTU file");
    }
}

#[test]
fn a_scene_without_turbulence_writes_no_turbulence_field() {
    let mut scene = Scene::from_file(&data().join("scenes").join("dambreak_mud.toml")).unwrap();
    scene.turbulence = None;
    scene.numerics.dx_m = 0.02;
    scene.numerics.t_end_s = 0.01;
    scene.output.times_s = vec![0.01];
    let out = scratch("mud-no-les");
    let (s, _) = run_with(scene, &out, true).unwrap();
    assert_eq!(s.status, "completed");
    let vtu = std::fs::read_to_string(out.join("fields").join("t_0.0100.vtu")).unwrap();
    assert!(vtu.contains("Name=\"viscosity_pa_s\""));
    assert!(!vtu.contains("turbulence_parameter"));
}

/// Newtonian start-up Poiseuille flow (Morris et al. 1997 parameters) in both viscous modes.
fn poiseuille(mode: &str, t_end: f64) -> isph::Simulation {
    let scene = newtonian_channel(
        &format!("poiseuille_{mode}"),
        t_end,
        &format!("time_step = {{ mode = \"fixed\", dt_s = 2.5e-4 }}\nviscosity = {{ mode = \"{mode}\" }}"),
        "",
    );
    let (s, sim) = run_with(scene, &scratch(&format!("pois-{mode}")), true).unwrap();
    assert_eq!(s.status, "completed");
    assert_eq!(s.viscous_step, mode);
    sim
}

#[test]
fn implicit_and_explicit_viscosity_agree_where_both_are_stable() {
    // at t = 0.1125 s the profile is half developed (u_max / 2.5e-5 m/s ~ 0.7): a transient,
    // where the time integration matters
    let u_max = 2.5e-5;
    let ex = poiseuille("explicit", 0.1125);
    let im = poiseuille("implicit", 0.1125);
    let (pe, pi) = (&ex.particles, &im.particles);
    assert_eq!(pe.n_fluid, pi.n_fluid);
    let mut se = 0.0;
    for i in 0..pe.n_fluid {
        se += (pe.vel[i].x - pi.vel[i].x).powi(2);
    }
    let diff = (se / pe.n_fluid as f64).sqrt() / u_max;
    eprintln!("implicit - explicit: L2 {diff:.2e} of u_max");
    // same operator, same fixed dt = 2.5e-4 s (half the explicit limit 0.125 h^2 / nu = 5.3e-4 s);
    // forward and backward Euler differ by O(dt^2) per step in the resolved modes, and the
    // profile is smooth: 0.5 % of u_max bounds that with margin
    assert!(diff < 5e-3, "implicit and explicit differ by {diff:.3e} of u_max");
}

#[test]
fn the_mud_stops_in_the_long_flume_beyond_the_analytic_bound() {
    // issue 21: dambreak_mud_arrest.toml at dx = 9 mm (672 particles), until arrest
    let scene = Scene::from_file(&data().join("scenes").join("dambreak_mud_arrest.toml")).unwrap();
    let mut scene = apply_overrides(
        scene,
        &RunOptions {
            dx_m: Some(0.009),
            t_end_s: None,
            quiet: true,
        },
    )
    .unwrap();
    scene.output.vtu = false;
    let out = scratch("mud-arrest");
    let (s, _) = run_with(scene.clone(), &out, true).unwrap();
    assert_eq!(s.status, "completed");
    let (runout, t_stop) = (s.runout_m.expect("the mud stops"), s.arrest_time_s.unwrap());
    // the run ends at the arrest, well before t_end: the window of 0.2 s after the stop
    assert!(
        s.t_reached_s < scene.numerics.t_end_s && (s.t_reached_s - t_stop - 0.2).abs() < 0.02,
        "stopped at {} s, arrest at {t_stop} s",
        s.t_reached_s
    );
    // Coussot, Proust & Ancey (1996) shallow-layer arrested shape holding the reservoir's
    // volume: 1.170 m, a lower bound (inertia carries the mud further); the 4 m flume's end
    // must not be reached (its fluid would pile against it, not stop)
    let bound = compare::arrest::CoussotShape::of_scene(&scene).unwrap().runout_m;
    assert!((bound - 1.170).abs() < 1e-3, "Coussot runout {bound} m");
    assert!(runout > bound && runout < 3.9, "runout {runout} m");
    let front = read_front(&out).unwrap();
    let last = front.last().unwrap();
    assert!(
        (last.1 - runout).abs() < 1e-3,
        "front at the end {} m, runout {runout} m",
        last.1
    );
    // `compare arrest` against the committed interFoam level at 10 mm (data/reference)
    let vof = data().join("reference").join("dambreak_mud_arrest").join("cell_10mm");
    let rep = compare::arrest::report(
        &scene,
        std::slice::from_ref(&out),
        &[vof],
        &scratch("mud-arrest-report"),
    )
    .unwrap();
    let v = rep.vof.finest().and_then(|l| l.runout_m).unwrap();
    eprintln!(
        "runout ISPH 9 mm {runout:.4} m, VOF 10 mm {v:.4} m ({:+.2} %), surfaces {:.2} mm RMS apart",
        100.0 * rep.finest_difference,
        1e3 * rep.surface_rms_m[0]
    );
    // measured: ISPH 1.770 m, VOF 1.798 m, 1.6 % apart; 3 % is the agreement issue 21 asks of
    // the finest levels (at 4 / 5 mm they are 3.3 % apart, docs/validation.md): at these coarse
    // levels both solvers lose about as much of the tongue
    assert!(rep.finest_difference.abs() < 0.03, "runouts {runout} and {v} m");
    assert!(v > bound, "VOF runout {v} m");
    // the arrested surfaces over the shorter runout: measured 1.39 mm RMS here (1.9 mm at
    // 4 / 5 mm); the bound, 5 mm, is about half the 9-10 mm spacing, the largest difference the
    // particle lattice and the VOF's staircase isoline can make without the shapes differing
    assert!(
        rep.surface_rms_m[0] < 5e-3,
        "surfaces {} m RMS apart",
        rep.surface_rms_m[0]
    );
}

#[test]
fn budget_shifts_are_zero_for_a_no_op_a_free_slip_bed_runs_further_and_plans_gather() {
    // `compare budget` at 9 mm to 0.2 s, ISPH only: an option that sets a field to its own
    // value must give a run identical to the base (shift 0 to the bit, surface shift 0), and a
    // free-slip bed, which removes the bed's shear stress, lets the front run further (measured
    // +8.2 mm at 0.2 s, 1.1 % of the front); an option that removes a table the scene lacks is
    // refused by name before anything runs.
    let out = scratch("budget");
    let mut opts = compare::budget::Options {
        scene: data().join("scenes/dambreak_mud.toml"),
        options: vec![
            "same: fluid.density_kg_m3=1200.0".into(),
            "free-slip bed: walls[0].slip=\"free_slip\"".into(),
        ],
        dx_m: vec![0.009],
        cell_m: vec![],
        t_end_s: Some(0.2),
        vof: compare::vof::VofMode::Committed,
        np: 1,
        jobs: 1,
        out: Some(out.clone()),
        data: data(),
        mode: compare::jobs::Mode::Run,
        quiet: true,
    };
    let compare::budget::Outcome::Report(w) = compare::budget::run(&opts).unwrap() else {
        panic!("a run makes a report")
    };
    let csv = std::fs::read_to_string(&w.csv).unwrap();
    let value = |option: &str, quantity: &str| -> f64 {
        let row = csv
            .lines()
            .find(|l| l.starts_with(&format!("isph,0.009,{option},{quantity},0.2,")))
            .unwrap_or_else(|| panic!("{option} {quantity} in\n{csv}"));
        row.rsplit(',').next().unwrap().parse().unwrap()
    };
    assert_eq!(value("same", "front_m"), 0.0);
    assert_eq!(value("same", "surface_rms_shift_m"), 0.0);
    let slip = value("free-slip bed", "front_m");
    assert!(slip > 0.002, "free-slip bed moved the front by {slip:.4} m");
    // the same study as a job list (base and two options at one spacing, ISPH only), and
    // gathered from the directories the run wrote: the same table, byte for byte
    opts.mode = compare::jobs::Mode::Plan(out.join("jobs.txt"));
    let compare::budget::Outcome::Plan(file, lines) = compare::budget::run(&opts).unwrap() else {
        panic!("a plan makes a job list")
    };
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(
        lines.iter().all(|l| l.contains(" run ") && l.contains("--out")),
        "{lines:?}"
    );
    assert_eq!(std::fs::read_to_string(file).unwrap().lines().count(), 3);
    opts.mode = compare::jobs::Mode::Gather(out.clone());
    let compare::budget::Outcome::Report(g) = compare::budget::run(&opts).unwrap() else {
        panic!("a gather makes a report")
    };
    assert_eq!(std::fs::read_to_string(&g.csv).unwrap(), csv);
    opts.mode = compare::jobs::Mode::Run;
    opts.options = vec!["bad: !porosity".into()];
    let e = compare::budget::run(&opts).unwrap_err().to_string();
    assert!(e.contains("bad") && e.contains("porosity"), "{e}");
}
