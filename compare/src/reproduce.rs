//! `compare reproduce`: runs the validation scenes with `isph`, compares them with every
//! reference, and writes `report.md` with its figures and tables.

use crate::cases::{data_dir, water_front_cases, FrontCase};
use crate::data::Dataset;
use crate::front::{compare_points, read_front, FrontError};
use crate::plot::{xy_chart, Series, Style, PALETTE};
use crate::CompareError;
use isph::run::{apply_overrides, run_with, RunOptions, Summary};
use isph::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    pub data: Option<PathBuf>,
    /// Coarse spacing and short runs, for tests of the harness itself.
    pub quick: bool,
    pub quiet: bool,
    /// Where the VOF references come from.
    pub vof: crate::vof::VofMode,
    /// MPI processes of a live interFoam run.
    pub np: usize,
}

/// The hydrostatic check of the report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct HydrostaticCheck {
    pub depth_m: f64,
    /// Bottom pressure extrapolated to the bed from a linear fit of P(y) [Pa].
    pub bottom_pressure_pa: f64,
    pub rho_g_h_pa: f64,
    pub bottom_pressure_error: f64,
    /// (-dP/dy - rho g) / (rho g) of the fit.
    pub gradient_error: f64,
    /// RMS deviation of P from the linear fit, relative to rho g H.
    pub profile_nonlinearity: f64,
    pub max_speed_m_s: f64,
    pub sqrt_gh_m_s: f64,
}

/// What `reproduce` produced.
#[derive(Debug, Clone)]
pub struct Report {
    pub report: PathBuf,
    pub figures: Vec<PathBuf>,
    pub front_errors: Vec<(String, FrontError)>,
    pub hydrostatic: HydrostaticCheck,
    pub summaries: Vec<Summary>,
    /// ISPH against VOF free surfaces of the gate scenes.
    pub profile_differences: Vec<crate::gate::ProfileDifference>,
    /// (scene, "live" or "committed") of every VOF reference used.
    pub vof_sources: Vec<(String, &'static str)>,
    /// Every row of errors.csv.
    pub errors: Vec<crate::errors::ErrorRow>,
}

fn say(opts: &Options, msg: &str) {
    if !opts.quiet {
        eprintln!("[reproduce] {msg}");
    }
}

/// Least-squares line P = a y + b over the fluid particles; the check of a tank at rest.
pub fn hydrostatic_check(sim: &isph::Simulation, depth_m: f64) -> HydrostaticCheck {
    let p = &sim.particles;
    let n = p.n_fluid as f64;
    let pts: Vec<(f64, f64)> = (0..p.n_fluid).map(|i| (p.pos[i].y, p.pressure[i])).collect();
    let (a, b) = crate::line_fit(&pts);
    let g = sim.gravity.norm();
    let rho0 = p.rest_density[0];
    let rho_g_h = rho0 * g * depth_m;
    let resid = ((0..p.n_fluid)
        .map(|i| (p.pressure[i] - (a * p.pos[i].y + b)).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    HydrostaticCheck {
        depth_m,
        bottom_pressure_pa: b,
        rho_g_h_pa: rho_g_h,
        bottom_pressure_error: (b - rho_g_h) / rho_g_h,
        gradient_error: (-a - rho0 * g) / (rho0 * g),
        profile_nonlinearity: resid / rho_g_h,
        max_speed_m_s: isph::diagnostics::max_speed(p),
        sqrt_gh_m_s: (g * depth_m).sqrt(),
    }
}

fn load_scene(data: &Path, file: &str, quick: bool) -> Result<Scene, CompareError> {
    let scene = Scene::from_file(&data.join("scenes").join(file))?;
    if !quick {
        return Ok(scene);
    }
    // twice the spacing and, for the dam breaks, up to T = 2.5 only
    let dx = scene.numerics.dx_m * 1.5;
    let t_end = match file {
        "dambreak_water_ko.toml" => 0.57,
        "dambreak_water_mm.toml" => 0.14,
        _ => scene.numerics.t_end_s.min(0.5),
    };
    Ok(apply_overrides(
        scene,
        &RunOptions {
            dx_m: Some(dx),
            t_end_s: Some(t_end),
            quiet: true,
        },
    )?)
}

/// Runs everything and writes the report.
pub fn reproduce(opts: &Options) -> Result<Report, CompareError> {
    let data = data_dir(opts.data.as_deref());
    let figs = opts.out.join("figures");
    let mut figures = Vec::new();
    let mut front_errors = Vec::new();
    let mut summaries = Vec::new();
    let mut md = String::new();
    writeln!(md, "# Validation report\n").unwrap();
    writeln!(
        md,
        "Produced by `compare reproduce`{}; ISPH results by `isph` {} (divergence-free projection, paper Sec. 3b).\n",
        if opts.quick {
            " --quick (coarse, short runs)"
        } else {
            ""
        },
        env!("CARGO_PKG_VERSION")
    )
    .unwrap();
    writeln!(md, "Scope: the water cases of the ISPH core (tank at rest, two dam breaks), the mud dam break of the paper (case 4a), mud under a gate (case 4b) and the submarine landslide (the paper's third case), the last three against OpenFOAM VOF references (interFoam, multiphaseInterFoam for the landslide) generated from the same scene files.\n").unwrap();

    // the tank at rest
    say(opts, "running hydrostatic.toml");
    let scene = load_scene(&data, "hydrostatic.toml", opts.quick)?;
    let depth = 0.5;
    let (s, sim) = run_with(scene, &opts.out.join("runs").join("hydrostatic"), opts.quiet)?;
    let hydro = hydrostatic_check(&sim, depth);
    summaries.push(s);
    writeln!(md, "## Tank at rest (`hydrostatic.toml`)\n").unwrap();
    writeln!(md, "| quantity | value | criterion |\n|---|---:|---|").unwrap();
    writeln!(
        md,
        "| bottom pressure from a linear fit of P(y) | {:.1} Pa | rho g H = {:.1} Pa within 2 % |",
        hydro.bottom_pressure_pa, hydro.rho_g_h_pa
    )
    .unwrap();
    writeln!(md, "| its error | {:+.2} % | |", 100.0 * hydro.bottom_pressure_error).unwrap();
    writeln!(
        md,
        "| error of the fitted gradient -dP/dy against rho g | {:+.2} % | |",
        100.0 * hydro.gradient_error
    )
    .unwrap();
    writeln!(
        md,
        "| RMS deviation from the linear profile / rho g H | {:.2} % | |",
        100.0 * hydro.profile_nonlinearity
    )
    .unwrap();
    writeln!(
        md,
        "| largest speed / sqrt(g H) at t_end | {:.2} % | below 1 % |\n",
        100.0 * hydro.max_speed_m_s / hydro.sqrt_gh_m_s
    )
    .unwrap();

    for (k, case) in water_front_cases().into_iter().enumerate() {
        say(opts, &format!("running {}", case.scene));
        let scene = load_scene(&data, case.scene, opts.quick)?;
        let name = scene.name.clone();
        let run_dir = opts.out.join("runs").join(&name);
        let (s, _) = run_with(scene, &run_dir, opts.quiet)?;
        let z = case.nondim(&read_front(&run_dir)?);
        let (series, errs) = front_case(&data, &case, &z, &s, PALETTE[k % PALETTE.len()])?;
        let stem = figs.join(format!("front_{name}"));
        figures.extend(xy_chart(
            &stem,
            case.title,
            "T = t sqrt(2g/L)",
            "Z = x_front / L",
            &series,
        )?);
        writeln!(md, "## {} (`{}`)\n", case.title, case.scene).unwrap();
        writeln!(
            md,
            "{} fluid particles, dx = {:.5} m, {} steps, {:.1} s wall.\n",
            s.fluid_particles, s.dx_m, s.steps, s.wall_time_s
        )
        .unwrap();
        writeln!(md, "![front](figures/front_{name}.png)\n").unwrap();
        writeln!(
            md,
            "| reference | T | Z reference | Z ISPH | error |\n|---|---:|---:|---:|---:|"
        )
        .unwrap();
        for e in &errs {
            writeln!(
                md,
                "| {} | {:.3} | {:.3} | {:.3} | {:+.1} % |",
                e.reference,
                e.t_nondim,
                e.z_reference,
                e.z_simulated,
                100.0 * e.relative_error
            )
            .unwrap();
        }
        writeln!(md).unwrap();
        front_errors.extend(errs.into_iter().map(|e| (name.clone(), e)));
        summaries.push(s);
    }

    // the mud dam break, paper case 4a
    say(opts, "running dambreak_mud.toml");
    let scene = load_scene(&data, "dambreak_mud.toml", opts.quick)?;
    let run_dir = opts.out.join("runs").join("dambreak_mud");
    let mut vof_sources = Vec::new();
    let vof = crate::vof::vof_result(
        &scene,
        &data,
        &opts.out.join("vof").join("dambreak_mud"),
        opts.vof,
        opts.np,
    )?;
    say(opts, &format!("VOF reference of dambreak_mud: {}", vof.source));
    vof_sources.push(("dambreak_mud".to_string(), vof.source));
    let (s, _) = run_with(scene.clone(), &run_dir, opts.quiet)?;
    let mud = crate::mud::report(&data, &run_dir, &figs, &s, Some(&vof), Some(&scene))?;
    figures.extend(mud.figures);
    md.push_str(&mud.markdown);
    let mut errors = mud.errors;
    surface_error_rows(&mut errors, &mud.surface_differences, vof.source);
    summaries.push(s);

    // mud under a gate, paper case 4b
    let mut profile_differences = Vec::new();
    for file in ["gate_submerged.toml", "gate_regular.toml"] {
        say(opts, &format!("running {file}"));
        let scene = load_scene(&data, file, opts.quick)?;
        let name = scene.name.clone();
        let vof = crate::vof::vof_result(&scene, &data, &opts.out.join("vof").join(&name), opts.vof, opts.np)?;
        say(opts, &format!("VOF reference of {name}: {}", vof.source));
        vof_sources.push((name.clone(), vof.source));
        let run_dir = opts.out.join("runs").join(&name);
        let (s, _) = run_with(scene.clone(), &run_dir, opts.quiet)?;
        let g = crate::gate::report(&scene, &run_dir, &vof, &figs, &s)?;
        figures.extend(g.figures);
        md.push_str(&g.markdown);
        surface_error_rows(&mut errors, &g.differences, vof.source);
        profile_differences.extend(g.differences);
        summaries.push(s);
    }
    // the submarine landslide, the paper's third case (issue 8), against multiphaseInterFoam
    say(opts, "running multiphase/landslide.toml");
    let scene = load_scene(&data, "multiphase/landslide.toml", opts.quick)?;
    let vof = crate::vof::vof_result(
        &scene,
        &data,
        &opts.out.join("vof").join("landslide"),
        opts.vof,
        opts.np,
    )?;
    say(opts, &format!("VOF reference of landslide: {}", vof.source));
    vof_sources.push(("landslide".to_string(), vof.source));
    let run_dir = opts.out.join("runs").join("landslide");
    let (s, _) = run_with(scene.clone(), &run_dir, opts.quiet)?;
    let l = crate::multiphase::landslide_report(&scene, &run_dir, &s, &vof, &figs, "figures/")?;
    figures.extend(l.figures);
    md.push_str(&l.markdown);
    landslide_error_rows(
        &mut errors,
        &l.comparison,
        &format!("VOF multiphaseInterFoam ({})", vof.source),
        scene.numerics.t_end_s,
    );
    summaries.push(s);

    writeln!(
        md,
        "VOF references used: {}.\n",
        vof_sources
            .iter()
            .map(|(n, s)| format!("{n} ({s})"))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();

    writeln!(md, "## Computational demand (cf. paper Table 2)\n").unwrap();
    writeln!(md, "| scene | fluid particles | steps | wall time [s] | mean Poisson iterations | threads |\n|---|---:|---:|---:|---:|---:|").unwrap();
    for s in &summaries {
        writeln!(
            md,
            "| {} | {} | {} | {:.1} | {:.1} | {} |",
            s.scene, s.fluid_particles, s.steps, s.wall_time_s, s.mean_poisson_iterations, s.threads
        )
        .unwrap();
    }
    let mut csv = String::from("scene,reference,t_nondim,z_reference,z_simulated,relative_error\n");
    for (scene, e) in &front_errors {
        writeln!(
            csv,
            "{scene},{},{},{},{},{}",
            e.reference, e.t_nondim, e.z_reference, e.z_simulated, e.relative_error
        )
        .unwrap();
    }
    isph::output::write_atomic(&opts.out.join("front_errors.csv"), csv.as_bytes())?;
    let water_rows = front_errors.iter().map(|(scene, e)| crate::errors::ErrorRow {
        scene: scene.clone(),
        reference: e.reference.clone(),
        quantity: "front_relative_error_at_T".into(),
        t: e.t_nondim,
        value: e.relative_error,
        unit: "1",
    });
    let errors: Vec<_> = water_rows.chain(errors).collect();
    crate::errors::write_csv(&opts.out.join("errors.csv"), &errors)?;
    writeln!(
        md,
        "\nAll error values: `errors.csv` ({} rows: scene, reference, quantity, time).",
        errors.len()
    )
    .unwrap();
    let report = opts.out.join("report.md");
    isph::output::write_atomic(&report, md.as_bytes())?;
    say(opts, &format!("wrote {}", report.display()));
    Ok(Report {
        report,
        figures,
        front_errors,
        hydrostatic: hydro,
        summaries,
        profile_differences,
        vof_sources,
        errors,
    })
}

/// Rows of errors.csv for the landslide against its VOF reference: the slide front and
/// thickness over the whole history (t = the end time), each gauge, each output time's surface.
fn landslide_error_rows(
    errors: &mut Vec<crate::errors::ErrorRow>,
    c: &crate::multiphase::LandslideComparison,
    reference: &str,
    t_end: f64,
) {
    let mut push = |quantity: String, t: f64, value: f64| {
        errors.push(crate::errors::ErrorRow {
            scene: "landslide".into(),
            reference: reference.to_string(),
            quantity,
            t,
            value,
            unit: "m",
        })
    };
    push("slide_front_rms".into(), t_end, c.front_rms_m);
    push("slide_front_max".into(), t_end, c.front_max_m);
    push("slide_thickness_rms".into(), t_end, c.thickness_rms_m);
    for &(x, rms, _) in &c.gauges {
        push(format!("gauge_x{x}m_surface_rms"), t_end, rms);
    }
    for &(t, rms, _) in &c.surfaces {
        push("surface_rms".into(), t, rms);
    }
}

/// Rows of errors.csv for surface differences against a VOF reference.
fn surface_error_rows(
    errors: &mut Vec<crate::errors::ErrorRow>,
    differences: &[crate::gate::ProfileDifference],
    source: &str,
) {
    for d in differences {
        for (quantity, value, unit) in [
            ("surface_rms", d.rms_m, "m"),
            ("surface_max", d.max_m, "m"),
            ("surface_rms_relative_to_depth", d.rms_m / d.depth_m, "1"),
            ("surface_max_relative_to_depth", d.max_m / d.depth_m, "1"),
            ("isoline_mean_distance", d.mean_distance_m, "m"),
            ("isoline_hausdorff", d.hausdorff_m, "m"),
        ] {
            errors.push(crate::errors::ErrorRow {
                scene: d.scene.clone(),
                reference: format!("VOF interFoam ({source})"),
                quantity: quantity.into(),
                t: d.t_s,
                value,
                unit,
            });
        }
    }
}

/// The series of one front figure and the error points against every reference.
fn front_case(
    data: &Path,
    case: &FrontCase,
    z: &[(f64, f64)],
    s: &Summary,
    color: plotters::style::RGBColor,
) -> Result<(Vec<Series>, Vec<FrontError>), CompareError> {
    let mut series = vec![Series {
        label: format!("ISPH, {} particles", s.fluid_particles),
        points: z.to_vec(),
        style: Style::Line,
        color,
    }];
    let mut errs = Vec::new();
    let t_max = z.last().map(|p| p.0).unwrap_or(0.0);
    for (k, (label, file)) in case.experiments.iter().enumerate() {
        let d = Dataset::read(&data.join("experiments").join(file))?;
        let pts: Vec<(f64, f64)> = d
            .rows
            .iter()
            .map(|r| (r[0], r[1]))
            .filter(|p| p.0 <= t_max * 1.05)
            .collect();
        errs.extend(compare_points(label, z, &pts, case.window));
        series.push(Series {
            label: label.to_string(),
            points: pts,
            style: Style::Markers,
            color: PALETTE[(k + 1) % PALETTE.len()],
        });
    }
    if !case.consensus.is_empty() {
        errs.extend(compare_points(
            "SPH consensus (PySPH, SPlisHSPlasH IISPH)",
            z,
            &case.consensus,
            (0.0, f64::INFINITY),
        ));
        series.push(Series {
            label: format!("SPH consensus +- {} L", case.consensus_spread),
            points: case.consensus.clone(),
            style: Style::MarkersWithBars(case.consensus_spread),
            color: PALETTE[4],
        });
    }
    Ok((series, errs))
}
