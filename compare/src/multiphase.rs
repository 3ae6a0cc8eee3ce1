//! `compare multiphase` (issue 8): runs the multi-phase scenes of `data/scenes/multiphase/` and
//! draws what a reader wants to see of them: the lock exchange's fronts against Benjamin's
//! speed, and the landslide's slide front, slide thickness and water surface against time, with
//! snapshots of both phases. Writes `<out>/multiphase.md` with the measured numbers.
//!
//! The lock-exchange Froude number is fitted over t in [1, 3] s, after the release transient and
//! before the fronts feel the end walls (they reach them after about 4.6 s at Fr = 0.5).

use crate::data::Dataset;
use crate::plot::{particle_chart, xy_chart, Series, Style, PALETTE};
use crate::CompareError;
use isph::run::run_with;
use isph::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `compare multiphase`.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// The data directory (holds `scenes/multiphase/`).
    pub data: PathBuf,
    pub quiet: bool,
}

/// What the run measured.
#[derive(Debug, Clone)]
pub struct Report {
    /// Froude numbers U / sqrt(g' H) of the heavy and the light front.
    pub lock_froude: (f64, f64),
    pub markdown: PathBuf,
    pub figures: Vec<PathBuf>,
}

fn load(opts: &Options, file: &str) -> Result<Scene, CompareError> {
    Ok(Scene::from_file(
        &opts.data.join("scenes").join("multiphase").join(file),
    )?)
}

/// Column `name` of a run's phases.csv against time.
pub fn phase_series(d: &Dataset, name: &str) -> Result<Vec<(f64, f64)>, CompareError> {
    let k = d
        .columns
        .iter()
        .position(|c| c == name)
        .ok_or_else(|| CompareError::Read {
            path: "phases.csv".into(),
            message: format!("no column {name}"),
        })?;
    Ok(d.rows.iter().map(|r| (r[0], r[k])).collect())
}

/// Least-squares slope of y(t) over t in [t0, t1].
pub fn slope(s: &[(f64, f64)], t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = s.iter().copied().filter(|(t, _)| *t >= t0 && *t <= t1).collect();
    crate::line_fit(&pts).0
}

fn line(label: &str, points: Vec<(f64, f64)>, k: usize, style: Style) -> Series {
    Series {
        label: label.into(),
        points,
        style,
        color: PALETTE[k % PALETTE.len()],
    }
}

/// Fluid particles (x, y, phase) of a VTU snapshot written by `isph`.
fn snapshot(path: &Path) -> Result<Vec<(f64, f64, f64)>, CompareError> {
    let f = crate::fields::read_particles(path)?;
    let phase = f.scalars.get("phase").ok_or_else(|| CompareError::Read {
        path: path.display().to_string(),
        message: "no phase field (not a multi-phase run)".into(),
    })?;
    Ok(f.pos.iter().zip(phase).map(|(&(x, y), &k)| (x, y, k)).collect())
}

/// Runs the lock exchange and the landslide, writes figures and `<out>/multiphase.md`.
pub fn run(opts: &Options) -> Result<Report, CompareError> {
    let mut figures = Vec::new();
    let mut md = String::from("# Multi-phase runs (`compare multiphase`)\n\n");

    // lock exchange
    let scene = load(opts, "lock_exchange.toml")?;
    let (rho_l, rho_h) = (scene.fluid.density_kg_m3, scene.phases[0].density_kg_m3);
    let depth = 0.1;
    let u_ref = (9.81 * (rho_h - rho_l) / rho_h * depth).sqrt();
    let out = opts.out.join("lock_exchange");
    if !opts.quiet {
        eprintln!("[multiphase] lock_exchange");
    }
    let t0 = Instant::now();
    let (s, _) = run_with(scene, &out, true)?;
    let lock_wall = t0.elapsed().as_secs_f64();
    let d = Dataset::read(&out.join("phases.csv"))?;
    let heavy = phase_series(&d, "heavy_x_max_m")?;
    let light = phase_series(&d, "light_x_min_m")?;
    let fr = (slope(&heavy, 1.0, 3.0) / u_ref, -slope(&light, 1.0, 3.0) / u_ref);
    let benjamin = |sign: f64| -> Vec<(f64, f64)> {
        (0..=40)
            .map(|k| {
                let t = 0.1 * k as f64;
                (t, 0.5 + sign * 0.5 * u_ref * t)
            })
            .collect()
    };
    figures.extend(xy_chart(
        &opts.out.join("lock_exchange_fronts"),
        "Lock exchange (density ratio 1.05): front positions",
        "t [s]",
        "x [m]",
        &[
            line("ISPH heavy front", heavy, 0, Style::Markers),
            line("ISPH light front", light, 1, Style::Markers),
            line("Benjamin (1968), Fr = 0.5, heavy", benjamin(1.0), 2, Style::Line),
            line("Benjamin (1968), Fr = 0.5, light", benjamin(-1.0), 3, Style::Line),
        ],
    )?);
    let _ = writeln!(
        md,
        "## Lock exchange\n\n`isph run data/scenes/multiphase/lock_exchange.toml`: {} fluid particles, {} steps, {:.0} s wall.\n\n\
         | front | Froude U / sqrt(g' H), t = 1-3 s | Benjamin (1968) | Shin et al. (2004), measured |\n|---|---:|---:|---:|\n\
         | heavy (bottom) | {:.3} | 0.5 | 0.47-0.48 |\n| light (top) | {:.3} | 0.5 | 0.47-0.48 |\n",
        s.fluid_particles, s.steps, lock_wall, fr.0, fr.1
    );

    // landslide
    let scene = load(opts, "landslide.toml")?;
    let out = opts.out.join("landslide");
    if !opts.quiet {
        eprintln!("[multiphase] landslide");
    }
    let dx = scene.numerics.dx_m;
    let t0 = Instant::now();
    let (s, _) = run_with(scene, &out, true)?;
    let slide_wall = t0.elapsed().as_secs_f64();
    let d = Dataset::read(&out.join("phases.csv"))?;
    let front = phase_series(&d, "slide_x_max_m")?;
    let thick = phase_series(&d, "slide_thickness_m")?;
    let water = phase_series(&d, "water_y_max_m")?;
    figures.extend(xy_chart(
        &opts.out.join("landslide_slide"),
        "Landslide: slide front and largest vertical thickness",
        "t [s]",
        "[m]",
        &[
            line("slide front x", front.clone(), 0, Style::Line),
            line("slide thickness", thick.clone(), 1, Style::Line),
        ],
    )?);
    figures.extend(xy_chart(
        &opts.out.join("landslide_water"),
        "Landslide: highest point of the water surface",
        "t [s]",
        "y [m]",
        &[line("water surface top", water.clone(), 0, Style::Line)],
    )?);
    let mut snaps: Vec<PathBuf> = std::fs::read_dir(out.join("fields"))
        .map_err(|e| CompareError::Read {
            path: out.join("fields").display().to_string(),
            message: e.to_string(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "vtu") && p.to_string_lossy().contains("t_"))
        .collect();
    snaps.sort();
    for path in &snaps {
        // fields/t_0.2500.vtu: the time is in the name
        let name = path.file_name().unwrap_or_default().to_string_lossy().to_string();
        let t: f64 = name
            .trim_start_matches("t_")
            .trim_end_matches(".vtu")
            .parse()
            .map_err(|_| CompareError::Read {
                path: path.display().to_string(),
                message: "not a t_<time>.vtu name".into(),
            })?;
        let pts = snapshot(path)?;
        figures.push(particle_chart(
            &opts.out.join(format!("landslide_t{:04}ms", (t * 1e3).round() as i64)),
            &format!("Landslide at t = {t:.2} s: water (dark), slide (yellow)"),
            &pts,
            (0.0, 1.0),
            ((0.0, 4.0), (0.0, 2.0)),
        )?);
    }
    let last = |v: &[(f64, f64)]| v.last().map_or(f64::NAN, |p| p.1);
    let _ = writeln!(
        md,
        "## Landslide\n\n`isph run data/scenes/multiphase/landslide.toml`: {} fluid particles (dx = {} m), {} steps, {:.0} s wall.\n\n\
         | t [s] | slide front [m] | slide thickness [m] | water surface top [m] |\n|---:|---:|---:|---:|",
        s.fluid_particles, dx, s.steps, slide_wall
    );
    for k in (0..front.len()).step_by((front.len() / 10).max(1)) {
        let _ = writeln!(
            md,
            "| {:.2} | {:.3} | {:.3} | {:.3} |",
            front[k].0, front[k].1, thick[k].1, water[k].1
        );
    }
    let _ = writeln!(
        md,
        "| {:.2} | {:.3} | {:.3} | {:.3} |\n\nPhases at the end: {}.\n",
        front.last().map_or(f64::NAN, |p| p.0),
        last(&front),
        last(&thick),
        last(&water),
        s.phases
            .iter()
            .map(|p| format!("{} {} particles, {:.3} kg/m", p.name, p.particles, p.mass_kg_per_m))
            .collect::<Vec<_>>()
            .join("; ")
    );
    let _ = writeln!(md, "Figures:\n");
    for f in &figures {
        let _ = writeln!(md, "- {}", f.file_name().unwrap().to_string_lossy());
    }
    let markdown = opts.out.join("multiphase.md");
    isph::output::write_atomic(&markdown, md.as_bytes())?;
    Ok(Report {
        lock_froude: fr,
        markdown,
        figures,
    })
}
