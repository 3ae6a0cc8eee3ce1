//! `compare reproduce`: runs the validation scenes with `isph`, compares them with every
//! reference, and writes `report.md` (rendered by `report`) with its figures, `errors.csv` (every
//! row a quantity of `crate::quantity`), `front_errors.csv` and `bounds.csv` (the bounds the
//! README and docs state, `data/benchmark_bounds.toml`, evaluated on the errors by `bounds`).

pub mod bounds;
mod report;
mod runs;

use crate::cases::{data_dir, water_front_cases, FrontCase};
use crate::data::Dataset;
use crate::errors::ErrorRow;
use crate::front::{compare_points, read_front, FrontError};
use crate::multiphase::LandslideComparison;
use crate::plot::{xy_chart, Series, Style, PALETTE};
use crate::quantity;
use crate::CompareError;
use isph::run::{apply_overrides, RunOptions, Summary};
use isph::Scene;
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
    /// Concurrent ISPH runs (`runs`); the tables are identical for any count.
    pub jobs: usize,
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
    /// The stated bounds evaluated on `errors`, every row of bounds.csv.
    pub bounds: Vec<bounds::BoundRow>,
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
    // 1.5 times the spacing and, for the dam breaks, up to T = 2.5 only; the Lobovsky dam break
    // three times its 3 mm (which the impact's convergence sets), the 9 mm its quick run had at 6 mm
    let coarsening = if file == "dambreak_water_lobovsky.toml" {
        3.0
    } else {
        1.5
    };
    let dx = scene.numerics.dx_m * coarsening;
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

/// One water dam break of the report: its case, run and front errors.
#[derive(Debug, Clone)]
pub struct WaterCase {
    pub title: &'static str,
    pub scene_file: &'static str,
    pub name: String,
    pub summary: Summary,
    pub errors: Vec<FrontError>,
}

/// Runs everything and writes the report.
pub fn reproduce(opts: &Options) -> Result<Report, CompareError> {
    let data = data_dir(opts.data.as_deref());
    // read before the runs: a bad file is an error now, not after minutes of runs
    let stated = bounds::read(&data)?;
    let figs = opts.out.join("figures");
    let mut figures = Vec::new();
    let mut summaries = Vec::new();
    // the markdown of the mud, gate and landslide sections, in order
    let mut sections = Vec::new();

    // every ISPH run first, --jobs at a time
    let ran = runs::run_all(opts, &data)?;
    // the tank at rest
    let hydro = ran.hydrostatic.clone();
    summaries.push(ran.summary("hydrostatic.toml"));

    let mut water = Vec::new();
    for (k, case) in water_front_cases().into_iter().enumerate() {
        let w = water_case(opts, &data, &case, k, &ran, &mut figures)?;
        summaries.push(w.summary.clone());
        water.push(w);
    }

    // the mud dam break, paper case 4a
    let scene = load_scene(&data, "dambreak_mud.toml", opts.quick)?;
    let run_dir = opts.out.join("runs").join("dambreak_mud");
    let mut vof_sources = Vec::new();
    let vof = vof_reference(opts, &data, &scene, "dambreak_mud", &mut vof_sources)?;
    let s = ran.summary("dambreak_mud.toml");
    let mud = crate::mud::report(&data, &run_dir, &figs, &s, Some(&vof), Some(&scene))?;
    figures.extend(mud.figures);
    sections.push(mud.markdown);
    let mut errors = mud.errors;
    surface_error_rows(&mut errors, &mud.surface_differences, vof.source);
    summaries.push(s);

    // mud under a gate, paper case 4b
    let mut profile_differences = Vec::new();
    for file in ["gate_submerged.toml", "gate_regular.toml"] {
        let scene = load_scene(&data, file, opts.quick)?;
        let name = scene.name.clone();
        let vof = vof_reference(opts, &data, &scene, &name, &mut vof_sources)?;
        let run_dir = opts.out.join("runs").join(&name);
        let s = ran.summary(file);
        let levels = crate::uncertainty::committed_levels(&data.join("reference").join(&name));
        let g = crate::gate::report(&scene, &run_dir, &vof, &levels, &figs, &s)?;
        figures.extend(g.figures);
        sections.push(g.markdown);
        surface_error_rows(&mut errors, &g.differences, vof.source);
        if let Some(c) = &g.force {
            errors.push(ErrorRow::of(
                &name,
                &format!("VOF interFoam ({})", vof.source),
                c.window_s.1,
                &quantity::WALL_FORCE_RMS_RELATIVE,
                c,
            ));
        }
        profile_differences.extend(g.differences);
        summaries.push(s);
    }
    // the submarine landslide, the paper's third case (issue 8), against multiphaseInterFoam
    let scene = load_scene(&data, "multiphase/landslide.toml", opts.quick)?;
    let vof = vof_reference(opts, &data, &scene, "landslide", &mut vof_sources)?;
    let run_dir = opts.out.join("runs").join(&scene.name);
    let s = ran.summary("multiphase/landslide.toml");
    let l = crate::multiphase::landslide_report(&scene, &run_dir, &s, &vof, &figs, "figures/")?;
    figures.extend(l.figures);
    sections.push(l.markdown);
    landslide_error_rows(
        &mut errors,
        &l.comparison,
        &format!("VOF multiphaseInterFoam ({})", vof.source),
        scene.numerics.t_end_s,
    );
    summaries.push(s);

    // wall pressure of a water impact against experiment and VOF (issue 22)
    let file = "dambreak_water_lobovsky.toml";
    let scene = load_scene(&data, file, opts.quick)?;
    let vof = vof_reference(opts, &data, &scene, &scene.name.clone(), &mut vof_sources)?;
    let run_dir = opts.out.join("runs").join(&scene.name);
    let s = ran.summary(file);
    let imp = crate::loads::report(
        &scene.name,
        &scene.output.pressure_probes_m,
        &run_dir,
        Some(&vof.dir),
        Some(&data.join("experiments").join(crate::loads::LOBOVSKY_FILE)),
        crate::loads::LOBOVSKY_H_M,
        scene.fluid.density_kg_m3,
        -scene.gravity_m_s2[1],
        &figs,
    )?;
    figures.extend(imp.figures);
    let mut md = imp.markdown.clone();
    for p in &imp.probes {
        md.push_str(&format!(
            "![pressure at probe {k}](figures/pressure_{}_p{k}.png)\n\n",
            scene.name,
            k = p.probe
        ));
    }
    sections.push(md);
    errors.extend(probe_error_rows(&scene.name, &imp.probes, vof.source));
    summaries.push(s);

    let front_errors: Vec<(String, FrontError)> = water
        .iter()
        .flat_map(|w| w.errors.iter().map(|e| (w.name.clone(), e.clone())))
        .collect();
    crate::table::write_csv(&mut front_frame(&front_errors)?, &opts.out.join("front_errors.csv"))?;
    let water_rows = front_errors
        .iter()
        .map(|(scene, e)| ErrorRow::of(scene, &e.reference, e.t_nondim, &quantity::FRONT_RELATIVE_ERROR_AT_T, e));
    let errors: Vec<_> = water_rows.chain(errors).collect();
    crate::errors::write_csv(&opts.out.join("errors.csv"), &errors)?;
    let bound_rows = bounds::evaluate(&stated, &errors);
    bounds::write_csv(&opts.out.join("bounds.csv"), &bound_rows)?;
    let md = report::markdown(&report::Contents {
        quick: opts.quick,
        version: env!("CARGO_PKG_VERSION"),
        hydrostatic: &hydro,
        water: &water,
        sections: &sections,
        vof_sources: &vof_sources,
        summaries: &summaries,
        error_rows: errors.len(),
        bounds: &bound_rows,
    });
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
        bounds: bound_rows,
    })
}

/// One water dam break of the runs: its front figure and its errors against every reference.
fn water_case(
    opts: &Options,
    data: &Path,
    case: &FrontCase,
    k: usize,
    ran: &runs::Ran,
    figures: &mut Vec<PathBuf>,
) -> Result<WaterCase, CompareError> {
    let scene = load_scene(data, case.scene, opts.quick)?;
    let name = scene.name.clone();
    let run_dir = opts.out.join("runs").join(&name);
    let s = ran.summary(case.scene);
    let z = case.nondim(&read_front(&run_dir)?);
    let (series, errors) = front_case(data, case, &z, &s, PALETTE[k % PALETTE.len()])?;
    let stem = opts.out.join("figures").join(format!("front_{name}"));
    figures.extend(xy_chart(
        &stem,
        case.title,
        "T = t sqrt(2g/L)",
        "Z = x_front / L",
        &series,
    )?);
    Ok(WaterCase {
        title: case.title,
        scene_file: case.scene,
        name,
        summary: s,
        errors,
    })
}

/// The VOF reference of `scene` (live or committed, as the options say), noted in `sources`.
fn vof_reference(
    opts: &Options,
    data: &Path,
    scene: &Scene,
    name: &str,
    sources: &mut Vec<(String, &'static str)>,
) -> Result<crate::vof::VofResult, CompareError> {
    let vof = crate::vof::vof_result(scene, data, &opts.out.join("vof").join(name), opts.vof, opts.np)?;
    say(opts, &format!("VOF reference of {name}: {}", vof.source));
    sources.push((name.to_string(), vof.source));
    Ok(vof)
}

/// The rows of `errors.csv` of every probe (quantities `quantity::PROBE`, at t = the end of the
/// plateau in T): ISPH against the experiment and against the VOF, and the VOF against the
/// experiment (scene `<name> VOF`), each reference naming the probe.
fn probe_error_rows(name: &str, probes: &[crate::loads::ProbeComparison], vof_source: &str) -> Vec<ErrorRow> {
    let mut rows = Vec::new();
    for p in probes {
        let at = format!("probe {} at y = {:.0} mm", p.probe, p.y_m * 1000.0);
        let mut push = |scene: &str,
                        reference: String,
                        sim: crate::loads::SensorMetrics,
                        r: crate::loads::SensorMetrics,
                        rms: f64| {
            let input = quantity::ProbeAgainst {
                sim,
                reference: r,
                plateau_rms: rms,
            };
            for q in &quantity::PROBE {
                let row = ErrorRow::of(scene, &reference, crate::loads::PLATEAU.1, q, &input);
                // a quantity the run did not reach (a plateau past its end time) has no row
                if row.value.is_finite() {
                    rows.push(row);
                }
            }
        };
        if let Some((id, e)) = &p.experiment {
            let reference = format!("Lobovsky et al. (2014) {id}, {at}");
            push(name, reference.clone(), p.isph, *e, p.isph_plateau_rms);
            if let Some(v) = p.vof {
                push(&format!("{name} VOF"), reference, v, *e, p.vof_plateau_rms);
            }
        }
        if let Some(v) = p.vof {
            push(
                name,
                format!("VOF interFoam ({vof_source}), {at}"),
                p.isph,
                v,
                p.isph_vof_plateau_rms,
            );
        }
    }
    rows
}

/// `front_errors.csv`: every water front point against its reference.
fn front_frame(front_errors: &[(String, FrontError)]) -> Result<polars::prelude::DataFrame, CompareError> {
    let col = |f: fn(&FrontError) -> f64| front_errors.iter().map(|(_, e)| f(e)).collect::<Vec<_>>();
    polars::df!(
        "scene" => front_errors.iter().map(|(s, _)| s.as_str()).collect::<Vec<_>>(),
        "reference" => front_errors.iter().map(|(_, e)| e.reference.as_str()).collect::<Vec<_>>(),
        "t_nondim" => col(|e| e.t_nondim),
        "z_reference" => col(|e| e.z_reference),
        "z_simulated" => col(|e| e.z_simulated),
        "relative_error" => col(|e| e.relative_error),
    )
    .map_err(crate::table::err)
}

/// Rows of errors.csv for the landslide against its VOF reference: the slide front and
/// thickness over the whole history (t = the end time), each gauge, each output time's surface.
fn landslide_error_rows(errors: &mut Vec<ErrorRow>, c: &LandslideComparison, reference: &str, t_end: f64) {
    for q in &quantity::LANDSLIDE {
        errors.push(ErrorRow::of("landslide", reference, t_end, q, c));
    }
    for g in &c.gauges {
        let mut row = ErrorRow::of("landslide", reference, t_end, &quantity::GAUGE_SURFACE_RMS, g);
        row.quantity = quantity::gauge_name(g.0);
        errors.push(row);
    }
    for s in &c.surfaces {
        errors.push(ErrorRow::of(
            "landslide",
            reference,
            s.0,
            &quantity::LANDSLIDE_SURFACE_RMS,
            s,
        ));
    }
}

/// Rows of errors.csv for surface differences against a VOF reference.
fn surface_error_rows(errors: &mut Vec<ErrorRow>, differences: &[crate::gate::ProfileDifference], source: &str) {
    let reference = format!("VOF interFoam ({source})");
    for d in differences {
        for q in &quantity::SURFACE {
            errors.push(ErrorRow::of(&d.scene, &reference, d.t_s, q, d));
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
