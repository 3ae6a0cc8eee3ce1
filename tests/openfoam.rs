//! The OpenFOAM co-simulation: cases generated from the scene files pass OpenFOAM's own mesh
//! checks, a coarse gate case runs through interFoam end to end and reproduces its committed
//! reference, and bad input gives errors that name the problem.

use e2e::{data, openfoam_available, scratch};
use isph::Scene;
use openfoam_cases::case::write_case;
use openfoam_cases::run::utility;
use openfoam_cases::CaseError;

fn scene(file: &str) -> Scene {
    Scene::from_file(&data().join("scenes").join(file)).expect("shipped scene parses")
}

/// The cell centres of an ASCII volVectorField file (`C` of writeCellCentres).
fn read_centres(path: &std::path::Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let body = &text[text.find("internalField").unwrap()..];
    let open = body.find('(').unwrap();
    let close = body.find("\n)").unwrap();
    body[open + 1..close]
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l
                .trim()
                .trim_matches(|c| c == '(' || c == ')')
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            (v.len() == 3).then(|| (v[0], v[1]))
        })
        .collect()
}

/// Every shipped scene with a [vof] table gives a case that blockMesh builds and checkMesh
/// passes, whose cells blockMesh numbers as the layout says (their centres compared one by
/// one), holding the scene's initial mud volume; a scene without one gives no case.
#[test]
fn every_vof_scene_gives_a_case_checkmesh_accepts() {
    let mut cases = Vec::new();
    for entry in std::fs::read_dir(data().join("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue; // scenes/stability/ holds no VOF scene
        }
        let s = Scene::from_file(&path).unwrap();
        let dir = scratch(&format!("ofcase-{}", s.name));
        let Some(vof) = &s.vof else {
            assert!(
                matches!(write_case(&s, 0.01, &dir, 1), Err(CaseError::NoVof(_))),
                "{}",
                s.name
            );
            assert!(!dir.join("system").exists(), "{}: no case files without [vof]", s.name);
            continue;
        };
        let info = write_case(&s, vof.cell_m, &dir, 1).unwrap();
        // the initial mud volume of the case equals the scene's (partly filled cells included);
        // a case that splits its walls keeps the fields in 0.orig until the mesh is final
        let t0 = if dir.join("0").is_dir() { "0" } else { "0.orig" };
        let alpha =
            openfoam_cases::sample::read_scalar_field(&dir.join(t0).join("alpha.mud"), info.layout.n_cells()).unwrap();
        let (xe, ye) = (info.layout.x_edges(), info.layout.y_edges());
        let volume: f64 = info
            .layout
            .cell_order()
            .iter()
            .zip(&alpha)
            .map(|(&(i, j), a)| a * (xe[i + 1] - xe[i]) * (ye[j + 1] - ye[j]))
            .sum();
        let expected: f64 = s
            .fluid
            .regions
            .iter()
            .map(|r| match r {
                isph::scene::Region::Rectangle {
                    x_min_m,
                    x_max_m,
                    y_min_m,
                    y_max_m,
                } => (x_max_m - x_min_m) * (y_max_m - y_min_m),
                isph::scene::Region::Polygon { .. } => panic!("shipped VOF scenes use rectangles"),
            })
            .sum();
        // rectangles are integrated exactly; 1e-6 covers the 6-digit values in the file
        assert!(
            (volume - expected).abs() < 1e-6 * expected,
            "{}: {volume} vs {expected} m^2",
            s.name
        );
        cases.push((s.name.clone(), dir, info));
    }
    assert!(cases.len() >= 3, "the two gates and the mud dam break have VOF cases");
    if !openfoam_available("every_vof_scene_gives_a_case_checkmesh_accepts") {
        return;
    }
    for (name, dir, info) in cases {
        // blockMesh, the wall split of a scene with wall forces, checkMesh
        let log = openfoam_cases::run::mesh(&dir, &info).unwrap();
        assert!(log.contains("Mesh OK."), "{name}: checkMesh:\n{log}");
        let cells = format!("cells:            {}", info.layout.n_cells());
        assert!(log.contains(&cells), "{name}: expected '{cells}' in checkMesh's report");
        // the cell order the sampling assumes is the one blockMesh made
        cell_centres_match_the_layout(&dir, &info.layout, &name);
    }
}

/// The cell centres OpenFOAM reports for the meshed case in `dir` (writeCellCentres) are the
/// layout's, one by one in the layout's order; returns them.
fn cell_centres_match_the_layout(
    dir: &std::path::Path,
    layout: &openfoam_cases::layout::Layout,
    name: &str,
) -> Vec<(f64, f64)> {
    utility(
        dir,
        "postProcess",
        "postProcess",
        &["-func", "writeCellCentres", "-time", "0"],
        None,
    )
    .unwrap();
    let c = read_centres(&dir.join("0").join("C"));
    assert_eq!(c.len(), layout.n_cells(), "{name}");
    let (xc, yc) = layout.centres();
    for (k, (&(i, j), &(x, y))) in layout.cell_order().iter().zip(&c).enumerate() {
        assert!(
            (x - xc[i]).abs() < 1e-7 && (y - yc[j]).abs() < 1e-7,
            "{name}: cell {k} is at ({x}, {y}), the layout puts ({i}, {j}) at ({}, {})",
            xc[i],
            yc[j]
        );
    }
    c
}

/// The regular-jump gate at 5 mm cells through interFoam, sampled, against the committed coarse
/// reference (data/reference/gate_regular/coarse_5mm, written by the same command), with the
/// viscosity model that reference was made with (its summary.json): like with like, so that a
/// change of the case or of the sampling shows. The two models differ by more than the bound
/// here (measured: 0.05 / 0.75 / 0.32 mm RMS at 0.05 / 0.12 / 0.19 s between the table and the
/// cap).
#[test]
fn coarse_gate_runs_through_interfoam_like_its_committed_reference() {
    if !openfoam_available("coarse_gate_runs_through_interfoam_like_its_committed_reference") {
        return;
    }
    let reference = data().join("reference").join("gate_regular").join("coarse_5mm");
    let summary = std::fs::read_to_string(reference.join("summary.json")).unwrap();
    let key = "\"viscosity_model\": \"";
    let from = summary.find(key).expect("summary.json names the viscosity model") + key.len();
    let model = &summary[from..from + summary[from..].find('"').unwrap()];
    let mut gate = scene("gate_regular.toml");
    gate.vof.as_mut().unwrap().viscosity_model = if model.starts_with("strainRateFunction") {
        isph::scene::VofViscosity::Table
    } else {
        assert_eq!(model, "HerschelBulkley");
        isph::scene::VofViscosity::OpenfoamCap
    };
    let out = scratch("ofrun-gate");
    let s = openfoam_cases::run::run(&gate, &out, 0.005, 1).unwrap();
    assert_eq!(s.status, "completed");
    assert_eq!(s.viscosity_model, model, "the reference's model");
    assert!(s.openfoam_version.contains("1912"), "{}", s.openfoam_version);
    for f in ["log.blockMesh", "log.checkMesh", "log.interFoam"] {
        assert!(out.join("case").join(f).is_file(), "{f} kept");
    }
    for t in [0.05, 0.12, 0.19] {
        let a = compare::profile::read_surface(&out, t).unwrap();
        let b = compare::profile::read_surface(&reference, t).unwrap();
        let d = compare::profile::height_difference(&a, &b, 0.0, 0.7, 0.001);
        let (rms, n) = (d.rms_m, d.points);
        assert!(n > 500, "t = {t}: profiles overlap on {n} points only");
        // the same OpenFOAM build on the same case is deterministic in serial; a tenth of a cell
        // (0.5 mm) leaves room for another CPU's floating point, and catches any change of the
        // case or of the sampling (a one-cell shift of the surface is 5 mm)
        assert!(
            rms < 5e-4,
            "t = {t}: surface moved by {:.2} mm RMS from the reference",
            1e3 * rms
        );
    }
    // The walls' vertical load against the mud's weight (rho g times the regions' area: the
    // mud's vertical momentum changes by under 1 % of it after 0.1 s, measured from the
    // fields). interFoam's pressure alternates from one step to the next on this case; each row
    // is the mean of two steps (openfoam_cases/src/loads/read.rs). Measured: the mean over
    // 0.1-0.2 s 1.8 % above the weight, rows 0.6 % of it apart (RMS of consecutive rows over
    // 0.05-0.2 s); one step's value a row, as before, gave rows 13.4 % apart. Bounds 3 % and 2 %.
    let text = std::fs::read_to_string(out.join("wall_forces.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            let fy = header
                .iter()
                .zip(&v)
                .filter(|(h, _)| h.ends_with("_fy_n_m"))
                .map(|(_, x)| x)
                .sum();
            (v[0], fy)
        })
        .collect();
    let area: f64 = gate
        .fluid
        .regions
        .iter()
        .map(|r| {
            // the gate's regions are rectangles: their bounding boxes
            let (lo, hi) = r.bbox();
            (hi.x - lo.x) * (hi.y - lo.y)
        })
        .sum();
    let weight = gate.fluid.density_kg_m3 * 9.81 * area;
    let window = |a: f64| {
        rows.iter()
            .filter(move |r| r.0 >= a - 1e-9 && r.0 <= 0.2 + 1e-9)
            .map(|r| r.1)
    };
    let mean = window(0.1).sum::<f64>() / window(0.1).count() as f64;
    assert!(
        (-mean / weight - 1.0).abs() < 0.03,
        "walls carry {mean:.1} N/m over 0.1-0.2 s, the mud weighs {weight:.1} N/m"
    );
    let w: Vec<f64> = window(0.05).collect();
    let jumps = (w.windows(2).map(|p| (p[1] - p[0]).powi(2)).sum::<f64>() / (w.len() - 1) as f64).sqrt();
    assert!(
        jumps < 0.02 * weight,
        "consecutive rows of the walls' vertical load differ by {jumps:.1} N/m RMS, {:.1} % of the weight",
        100.0 * jumps / weight
    );
}

/// A failing utility stops the run and quotes OpenFOAM's fatal error.
#[test]
fn a_failing_utility_is_reported_with_its_log_lines() {
    if !openfoam_available("a_failing_utility_is_reported_with_its_log_lines") {
        return;
    }
    let dir = scratch("ofcase-empty");
    // a case with no mesh: checkMesh cannot run
    std::fs::create_dir_all(dir.join("system")).unwrap();
    match utility(&dir, "checkMesh", "checkMesh", &[], None) {
        Err(CaseError::Failed { utility, log, lines }) => {
            assert_eq!(utility, "checkMesh");
            assert!(log.is_file());
            assert!(lines.contains("FOAM FATAL"), "quotes the fatal error:\n{lines}");
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    match utility(&dir, "nothere", "no-such-openfoam-utility", &[], None) {
        Err(CaseError::Missing(p)) => assert_eq!(p, "no-such-openfoam-utility"),
        other => panic!("expected Missing, got {other:?}"),
    }
}

/// Geometry and rheology the VOF case cannot represent are refused, naming the wall or field.
#[test]
fn unsupported_geometry_names_the_wall() {
    let text = std::fs::read_to_string(data().join("scenes").join("gate_regular.toml")).unwrap();
    // a gate on a sloped bed (a staircase bed takes no plates)
    let sloped = text.replace("[0.0, 0.0], [0.7, 0.0]", "[0.0, 0.0], [0.7, -0.05]");
    let s = Scene::from_toml_str(&sloped).unwrap();
    let e = write_case(&s, 0.0025, &scratch("ofcase-sloped"), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("walls[1]") && e.contains("flat bed"), "{e}");
    // a step in the bed
    let step = text.replace(
        "[0.0, 0.0], [0.7, 0.0]",
        "[0.0, 0.0], [0.3, 0.0], [0.3, 0.01], [0.7, 0.01]",
    );
    let s = Scene::from_toml_str(&step).unwrap();
    let e = write_case(&s, 0.0025, &scratch("ofcase-step"), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("walls[0]") && e.contains("vertical step"), "{e}");
    // an inclined gate
    let tilted = text.replace("[[0.153, 0.034], [0.153, 0.2]]", "[[0.153, 0.034], [0.16, 0.2]]");
    let s = Scene::from_toml_str(&tilted).unwrap();
    let e = write_case(&s, 0.0025, &scratch("ofcase-tilted"), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("walls[1]") && e.contains("vertical plate"), "{e}");
    // a shear-thickening law has no viscosity cap for OpenFOAM's powerLaw: refused, not made
    // inviscid; the default table holds it as it is
    let mut thick = Scene::from_toml_str(&text).unwrap();
    thick.fluid.rheology = isph::scene::Rheology::PowerLaw {
        consistency_pa_sn: 0.07,
        index: 1.5,
        regularisation: isph::scene::default_regularisation(),
    };
    let info = write_case(&thick, 0.0025, &scratch("ofcase-thick"), 1).unwrap();
    assert!(
        info.viscosity_model.starts_with("strainRateFunction"),
        "{}",
        info.viscosity_model
    );
    thick.vof.as_mut().unwrap().viscosity_model = isph::scene::VofViscosity::OpenfoamCap;
    let e = write_case(&thick, 0.0025, &scratch("ofcase-thick"), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("fluid.rheology") && e.contains("at rest is 0"), "{e}");
    // a cell size out of range is refused before any cell is counted
    let s = Scene::from_toml_str(&text).unwrap();
    let e = write_case(&s, 1e-300, &scratch("ofcase-tiny"), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--cell"), "{e}");
    // a bad [vof] value is a scene error naming the field
    let bad = text.replace("cell_m = 0.0025", "cell_m = -1.0");
    let e = Scene::from_toml_str(&bad).unwrap_err().to_string();
    assert!(e.contains("vof.cell_m") && e.contains("-1"), "{e}");
}

/// Area of a polygon [m^2] (shoelace).
fn polygon_area(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    0.5 * (0..n)
        .map(|k| {
            let (a, b) = (points[k], points[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        .abs()
}

/// A sloped bed is a staircase: the case keeps the cells whose centre is above the bed, holds
/// each phase's volume, and after blockMesh, topoSet and subsetMesh its cells are the layout's,
/// one by one in the layout's order (which the sampling relies on).
#[test]
fn a_sloped_bed_becomes_a_staircase_that_holds_each_phase() {
    let s = Scene::from_file(&data().join("scenes").join("multiphase").join("landslide_small.toml")).unwrap();
    let dir = scratch("ofcase-landslide_small");
    let cell = s.vof.as_ref().unwrap().cell_m;
    let info = write_case(&s, cell, &dir, 1).unwrap();
    assert_eq!(info.solver, "multiphaseInterFoam");
    assert_eq!(info.phases, ["water", "slide"]);
    let l = &info.layout;
    assert!(!l.flat_bed());
    let (xe, ye) = (l.x_edges(), l.y_edges());
    let volume = |name: &str| -> f64 {
        let a =
            openfoam_cases::sample::read_scalar_field(&dir.join(format!("0.orig/alpha.{name}")), l.n_cells()).unwrap();
        l.cell_order()
            .iter()
            .zip(&a)
            .map(|(&(i, j), a)| a * (xe[i + 1] - xe[i]) * (ye[j + 1] - ye[j]))
            .sum()
    };
    let poly = |r: &isph::scene::Region| match r {
        isph::scene::Region::Polygon { points_m } => polygon_area(points_m),
        _ => panic!("the landslide's regions are polygons"),
    };
    let slide = poly(&s.phases[0].regions[0]);
    let water = poly(&s.fluid.regions[0]) - slide;
    // the staircase keeps or removes each cell the bed crosses whole. The 45-degree slope passes
    // through cell corners, so each cell it cuts is cut in half, its centre lies on the slope and
    // it is buried: each phase loses exactly half a cell per column along its contact with the
    // bed, x extent of the contact times cell / 2 (1e-9 for the rounding of the sums). The
    // slide lies on the slope from x = 0 to 0.1625 m, the water from 0.1625 to 0.4 m.
    let (vw, vs) = (volume("water"), volume("slide"));
    for (name, v, exact, contact) in [("slide", vs, slide, 0.1625), ("water", vw, water, 0.4 - 0.1625)] {
        let expected = exact - contact * cell / 2.0;
        assert!(
            (v - expected).abs() <= 1e-9 * exact,
            "{name}: {v} m^2, expected {expected} m^2"
        );
    }
    let air = openfoam_cases::sample::read_scalar_field(&dir.join("0.orig/alpha.air"), l.n_cells()).unwrap();
    assert!(air.iter().all(|a| (0.0..=1.0).contains(a)));
    if !openfoam_available("a_sloped_bed_becomes_a_staircase_that_holds_each_phase") {
        return;
    }
    let log = openfoam_cases::run::mesh(&dir, &info).unwrap();
    assert!(log.contains(&format!("cells:            {}", l.n_cells())), "{log}");
    let c = cell_centres_match_the_layout(&dir, l, "landslide_small");
    for (k, &(x, y)) in c.iter().enumerate() {
        assert!(y > l.bed_at(x), "cell {k} at ({x}, {y}) is not above the bed");
    }
}

/// The small landslide (quarter scale) against multiphaseInterFoam on cells of the particle
/// spacing: the slide front, the water surface at the four gauges and the free surface at the
/// output times. Measured: front RMS 7.5 mm (0.6 dx) over a travel of 0.2 m, gauges 2.5-3.5 mm
/// against waves of 14-37 mm, free surfaces 3.1 and 5.0 mm; the same with the slide's law as a
/// strainRateFunction table (2026-12-17) as with OpenFOAM's capped HerschelBulkley before.
#[test]
fn the_small_landslide_agrees_with_multiphase_interfoam() {
    if !openfoam_available("the_small_landslide_agrees_with_multiphase_interfoam") {
        return;
    }
    let mut s = Scene::from_file(&data().join("scenes").join("multiphase").join("landslide_small.toml")).unwrap();
    s.output.vtu = false;
    let dx = s.numerics.dx_m;
    let vof_dir = scratch("ofrun-landslide_small");
    let v = openfoam_cases::run::run(&s, &vof_dir, s.vof.as_ref().unwrap().cell_m, 1).unwrap();
    assert_eq!(
        (v.solver.as_str(), v.status.as_str()),
        ("multiphaseInterFoam", "completed")
    );
    let isph_dir = scratch("landslide_small_vs_vof");
    let (sum, _) = isph::run::run_with(s.clone(), &isph_dir, true).unwrap();
    assert_eq!(sum.status, "completed");
    let c = compare::multiphase::compare_landslide(&isph_dir, &vof_dir, 0.5 * dx).unwrap();
    // not vacuous: the VOF slide travels more than 8 dx and the wave passes every gauge by
    // more than dx (14 mm at least, measured)
    let travel = c.front[1].last().unwrap().1 - c.front[1][0].1;
    assert!(travel > 8.0 * dx, "VOF slide front travelled {travel} m");
    for (k, g) in c.gauge_series[1].iter().enumerate() {
        let wave = g.iter().map(|p| (p.1 - 0.4).abs()).fold(0.0, f64::max);
        assert!(wave > dx, "gauge {k}: the VOF surface moved by {wave} m only");
    }
    // each solver places the front to within half a spacing (ISPH: the particle edge; VOF: the
    // 0.5 isoline on a staircase slope of cells dx wide), so two fronts at one resolution may
    // differ by dx; 2 dx leaves room for the different discretisations (measured 0.6 dx)
    assert!(
        c.front_rms_m < 2.0 * dx,
        "slide front RMS {} m (dx {dx})",
        c.front_rms_m
    );
    // the surface elevations: both isolines are linear interpolations between samples dx/2
    // (ISPH) and dx (VOF) apart, so half a spacing bounds the sampling; measured 0.2-0.4 dx
    for &(x, rms, n) in &c.gauges {
        assert!(n >= 40, "gauge at {x} m: {n} common times");
        assert!(rms < 0.5 * dx, "gauge at {x} m: RMS {rms} m");
    }
    for &(t, rms, n) in &c.surfaces {
        assert!(n > 0, "surface at {t} s: no common points");
        assert!(rms < 0.5 * dx, "free surface at {t} s: RMS {rms} m");
    }
    eprintln!(
        "landslide_small vs VOF: front RMS {:.4} m, gauges {:?}, surfaces {:?}",
        c.front_rms_m, c.gauges, c.surfaces
    );
}

/// A tank at rest (0.4 m wide, 0.2 m of water under 0.2 m of air, 2 cm cells) through interFoam
/// with pressure probes and wall forces: the probes read the hydrostatic pressure and the walls
/// carry the weight of the water and rho g h^2 / 2, pushing outwards, in the files and columns
/// isph writes.
#[test]
fn a_tank_at_rest_gives_hydrostatic_probes_and_wall_forces() {
    if !openfoam_available("a_tank_at_rest_gives_hydrostatic_probes_and_wall_forces") {
        return;
    }
    let s = Scene::from_toml_str(TANK_LOADS).unwrap();
    check_tank_loads(&s, "ofrun-tank-loads");
}

/// The same tank with a start phase (`vof.start_max_dt_s`, to 0.12 s, rounded up to the write
/// time 0.15 s): the run restarts from it and gives the same history rows, read across both
/// runs' function-object files, and the same hydrostatic loads; its summary counts both runs'
/// steps. `openfoam_cases sample` on the finished case writes the files `run` wrote.
#[test]
fn a_run_restarted_after_its_start_phase_gives_the_whole_history_and_sample_rereads_it() {
    if !openfoam_available("a_run_restarted_after_its_start_phase_gives_the_whole_history_and_sample_rereads_it") {
        return;
    }
    let text = TANK_LOADS.replace("[vof]", "[vof]\nstart_max_dt_s = 5e-4\nstart_until_s = 0.12");
    let s = Scene::from_toml_str(&text).unwrap();
    let (out, v) = check_tank_loads(&s, "ofrun-tank-restart");
    let case = out.join("case");
    let steps = |log: &str| {
        std::fs::read_to_string(case.join(log))
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("Time = "))
            .count()
    };
    let (first, rest) = (steps("log.interFoam.start"), steps("log.interFoam"));
    // 0.15 s at 0.5 ms at most: about 300 steps before the restart (interFoam shortens the
    // steps before a write time)
    assert!(first >= 295 && rest > 0, "{first} + {rest} steps");
    assert_eq!(v.time_steps, first + rest);
    assert!(case.join("postProcessing/pressureProbes/0.15").is_dir());
    let again = scratch("ofrun-tank-restart-sampled");
    openfoam_cases::run::sample(&s, &case, &again, 0.02, 1).unwrap();
    for file in ["front.csv", "pressure_probes.csv", "wall_forces.csv"] {
        assert_eq!(
            std::fs::read(out.join(file)).unwrap(),
            std::fs::read(again.join(file)).unwrap(),
            "{file}"
        );
    }
}

const TANK_LOADS: &str = r#"
name = "tank_loads"
[numerics]
dx_m = 0.02
t_end_s = 0.5
time_step = { mode = "fixed", dt_s = 0.001 }
[fluid]
density_kg_m3 = 1000.0
rheology = { model = "newtonian", viscosity_pa_s = 1.0e-3 }
regions = [{ shape = "rectangle", x_min_m = 0.0, x_max_m = 0.4, y_min_m = 0.0, y_max_m = 0.2 }]
[[walls]]
points_m = [[0.0, 0.4], [0.0, 0.0], [0.4, 0.0], [0.4, 0.4]]
solid_side = "right"
[output]
times_s = [0.5]
history_interval_s = 0.05
# the bed, the right wall between two faces, the water, the air
pressure_probes_m = [[0.2, 0.0], [0.4, 0.06], [0.2, 0.1], [0.2, 0.3]]
wall_forces = true
[vof]
cell_m = 0.02
"#;

/// Runs the tank of `TANK_LOADS` (or a variant) into `name` and checks its probes and wall
/// forces against hydrostatics; returns the output directory and the run's summary.
fn check_tank_loads(s: &Scene, name: &str) -> (std::path::PathBuf, openfoam_cases::run::VofSummary) {
    let out = scratch(name);
    let v = openfoam_cases::run::run(s, &out, 0.02, 1).unwrap();
    assert_eq!(v.status, "completed");
    let boundary = std::fs::read_to_string(out.join("case/constant/polyMesh/boundary")).unwrap();
    for patch in ["wall0_seg0", "wall0_seg1", "wall0_seg2"] {
        assert!(
            boundary.contains(&format!("    {patch}\n")),
            "{patch} missing:\n{boundary}"
        );
    }
    let read = |file: &str| -> (Vec<String>, Vec<Vec<f64>>) {
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(str::to_string).collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        (header, rows)
    };
    let (header, probes) = read("pressure_probes.csv");
    assert_eq!(header, ["t_s", "p_0_pa", "p_1_pa", "p_2_pa", "p_3_pa"]);
    // one row per history time after the start (0.05 .. 0.5 s)
    assert_eq!(probes.len(), 10);
    for (k, r) in probes.iter().enumerate() {
        assert!((r[0] - 0.05 * (k + 1) as f64).abs() < 1e-9, "row {k} at t = {}", r[0]);
    }
    let (rho, rho_air, g, h, top, width) = (1000.0, 1.0, 9.81, 0.2, 0.4, 0.4);
    // gauge pressure: the water's head plus the 0.2 m of air above it (1.96 Pa), which interFoam
    // has and isph has not
    let p = |y: f64| rho * g * (h - y) + rho_air * g * (top - h);
    let last = probes.last().unwrap();
    for (k, (y, tol)) in [
        // p is linear in y in each phase and the interface lies on a row of faces, so cellPoint
        // sampling is exact up to the p_rgh solver's tolerance (measured: within 0.02 Pa of
        // rho g h at 1 and 2 cm). 1 Pa is 0.05 % of rho g h; a sampling error of the kinds
        // measured (a cell-centre value, a nearest-face value) is half a cell of head, 98 Pa
        (0.0, 1.0),
        (0.06, 1.0),
        (0.1, 1.0),
        // in air: rho_air g (top - y), 0.98 Pa, read as it is (not zeroed)
        (0.3, 0.05),
    ]
    .into_iter()
    .enumerate()
    {
        let expected = if y > h { rho_air * g * (top - y) } else { p(y) };
        assert!(
            (last[k + 1] - expected).abs() < tol,
            "probe {k} at y = {y}: {} Pa, hydrostatic {expected} Pa",
            last[k + 1]
        );
    }
    let (header, forces) = read("wall_forces.csv");
    assert_eq!(header.len(), 1 + 3 * 4);
    assert_eq!(header[5], "wall0_seg1_pressure_fx_n_m");
    assert_eq!(header[8], "wall0_seg1_viscous_fy_n_m");
    assert_eq!(forces.len(), 10);
    let f = forces.last().unwrap();
    // the bed carries the weight of the water (784.8 N/m) and of the air (0.78 N/m): downwards
    let bed = -(rho * h + rho_air * (top - h)) * g * width;
    // each side: rho g h^2 / 2 = 196.2 N/m, outwards, plus the air's 0.59 N/m
    let side = rho * g * h * h / 2.0 + rho_air * g * (top - h) * h + rho_air * g * (top - h).powi(2) / 2.0;
    // the wall faces' p of a linear field are exact at their centres, so their sum is the
    // integral (measured: 785.5848 and 196.7886 N/m, the hydrostatic values to 7 digits); 0.05 %
    // leaves room for the p_rgh solver's tolerance on another CPU and is a tenth of the error a
    // half-cell shift of the surface would give (10 % of the side force, which goes as h^2)
    for (name, col, expected) in [
        ("left side fx", 1, -side),
        ("bed fy", 6, bed),
        ("right side fx", 9, side),
    ] {
        assert!(
            (f[col] - expected).abs() < 5e-4 * expected.abs(),
            "{name}: {} N/m, hydrostatic {expected} N/m",
            f[col]
        );
    }
    // the other components: no pressure across the walls' own direction, and no viscous force
    // at rest (spurious currents of 1e-5 m/s at most give 1e-6 N/m)
    for col in [2, 5, 10] {
        assert!(f[col].abs() < 1e-9, "column {}: {}", header[col], f[col]);
    }
    for col in [3, 4, 7, 8, 11, 12] {
        assert!(f[col].abs() < 1e-4, "column {}: {}", header[col], f[col]);
    }
    (out, v)
}
