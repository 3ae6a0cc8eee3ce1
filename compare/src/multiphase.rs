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

/// Options of `compare multiphase`.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// The data directory (holds `scenes/multiphase/`).
    pub data: PathBuf,
    pub quiet: bool,
    /// Where the landslide's VOF reference comes from.
    pub vof: crate::vof::VofMode,
    /// MPI processes of a live multiphaseInterFoam run.
    pub np: usize,
}

/// What the run measured.
#[derive(Debug, Clone)]
pub struct Report {
    /// Froude numbers U / sqrt(g' H) of the heavy and the light front.
    pub lock_froude: (f64, f64),
    /// The landslide against its VOF reference.
    pub landslide: LandslideComparison,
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

/// RMS and largest difference of series `a` from series `b` at a's times (b interpolated
/// linearly; times outside b or NaN values skipped): (rms, max |difference|, points).
pub fn history_difference(a: &[(f64, f64)], b: &[(f64, f64)]) -> (f64, f64, usize) {
    let d: Vec<f64> = a
        .iter()
        .filter_map(|&(t, y)| crate::front::interpolate(b, t).map(|yb| y - yb))
        .filter(|d| d.is_finite())
        .collect();
    if d.is_empty() {
        return (f64::NAN, f64::NAN, 0);
    }
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    (rms, d.iter().map(|x| x.abs()).fold(0.0, f64::max), d.len())
}

/// The landslide of ISPH against VOF (both in the isph output format).
#[derive(Debug, Clone, Default)]
pub struct LandslideComparison {
    /// Slide front (largest x of the slide) [m]: RMS and largest difference over the histories.
    pub front_rms_m: f64,
    pub front_max_m: f64,
    /// Largest vertical slide thickness [m]: RMS difference.
    pub thickness_rms_m: f64,
    /// Each gauge: (x [m], RMS difference of the surface elevation [m], points).
    pub gauges: Vec<(f64, f64, usize)>,
    /// Each output time: (t [s], RMS height difference of the free surfaces [m], points).
    pub surfaces: Vec<(f64, f64, usize)>,
    /// The histories: ISPH and VOF slide fronts and thicknesses, (t, value).
    pub front: [Vec<(f64, f64)>; 2],
    pub thickness: [Vec<(f64, f64)>; 2],
    /// Gauge elevations of ISPH and VOF, one series per gauge.
    pub gauge_series: [Vec<Vec<(f64, f64)>>; 2],
}

/// Compares the ISPH landslide in `isph_dir` with the VOF result in `vof_dir`: the slide
/// front and thickness from `phases.csv` (phase `slide`), the gauges of `gauges.csv`, the free
/// surfaces at the common output times on a grid of `step` [m].
pub fn compare_landslide(isph_dir: &Path, vof_dir: &Path, step: f64) -> Result<LandslideComparison, CompareError> {
    let read = |dir: &Path, column: &str| -> Result<Vec<(f64, f64)>, CompareError> {
        phase_series(&Dataset::read(&dir.join("phases.csv"))?, column)
    };
    let front = [read(isph_dir, "slide_x_max_m")?, read(vof_dir, "slide_x_max_m")?];
    let thickness = [
        read(isph_dir, "slide_thickness_m")?,
        read(vof_dir, "slide_thickness_m")?,
    ];
    let (front_rms_m, front_max_m, _) = history_difference(&front[0], &front[1]);
    let thickness_rms_m = history_difference(&thickness[0], &thickness[1]).0;
    let (ga, gb) = (
        Dataset::read(&isph_dir.join("gauges.csv"))?,
        Dataset::read(&vof_dir.join("gauges.csv"))?,
    );
    let mut gauges = Vec::new();
    let mut gauge_series = [Vec::new(), Vec::new()];
    for name in ga.columns.iter().skip(1) {
        let x: f64 = name
            .strip_prefix("y_surface_x")
            .and_then(|r| r.strip_suffix("_m"))
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| CompareError::Read {
                path: isph_dir.join("gauges.csv").display().to_string(),
                message: format!("column {name} is not y_surface_x<x>_m"),
            })?;
        let (a, b) = (phase_series(&ga, name)?, phase_series(&gb, name)?);
        let (rms, _, n) = history_difference(&a, &b);
        gauges.push((x, rms, n));
        gauge_series[0].push(a);
        gauge_series[1].push(b);
    }
    let surfaces = crate::profile::compare_dirs(isph_dir, vof_dir, step)?;
    Ok(LandslideComparison {
        front_rms_m,
        front_max_m,
        thickness_rms_m,
        gauges,
        surfaces,
        front,
        thickness,
        gauge_series,
    })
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
    let (s, _) = run_with(scene, &out, true)?;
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
        s.fluid_particles, s.steps, s.wall_time_s, fr.0, fr.1
    );
    let _ = writeln!(md, "![lock exchange fronts](lock_exchange_fronts.png)\n");

    // landslide
    let scene = load(opts, "landslide.toml")?;
    let out = opts.out.join("landslide");
    if !opts.quiet {
        eprintln!("[multiphase] landslide");
    }
    let (s, _) = run_with(scene.clone(), &out, true)?;
    if !opts.quiet {
        eprintln!("[multiphase] landslide VOF reference ({:?})", opts.vof);
    }
    let vof = crate::vof::vof_result(&scene, &opts.data, &opts.out.join("landslide_vof"), opts.vof, opts.np)?;
    let l = landslide_report(&scene, &out, &s, &vof, &opts.out, "")?;
    md.push_str(&l.markdown);
    figures.extend(l.figures);
    let markdown = opts.out.join("multiphase.md");
    isph::output::write_atomic(&markdown, md.as_bytes())?;
    Ok(Report {
        lock_froude: fr,
        landslide: l.comparison,
        markdown,
        figures,
    })
}

/// The landslide section of a report: figures and markdown.
#[derive(Debug, Clone)]
pub struct LandslideReport {
    pub markdown: String,
    pub figures: Vec<PathBuf>,
    pub comparison: LandslideComparison,
}

/// The extent of a scene's walls [m]: ((x_min, x_max), (y_min, y_max)), y_max the VOF top
/// where there is one.
fn wall_extent(scene: &Scene) -> ((f64, f64), (f64, f64)) {
    let pts = scene.walls.iter().flat_map(|w| w.points_m.iter());
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let top = scene.vof.as_ref().and_then(|v| v.top_m).unwrap_or(hi[1]);
    ((lo[0], hi[0]), (lo[1], top))
}

/// Compares the ISPH landslide in `run_dir` (its summary `s`) with the VOF result `vof`, draws
/// the slide front and thickness, the gauges, the free surfaces and snapshots with the VOF
/// interfaces into `figs`, and writes the section, linking figures as `<link_prefix><file>`.
pub fn landslide_report(
    scene: &Scene,
    run_dir: &Path,
    s: &isph::run::Summary,
    vof: &crate::vof::VofResult,
    figs: &Path,
    link_prefix: &str,
) -> Result<LandslideReport, CompareError> {
    let mut figures = Vec::new();
    let mut md = String::new();
    let out = run_dir;
    let dx = scene.numerics.dx_m;
    let extent = wall_extent(scene);
    let cmp = compare_landslide(out, &vof.dir, 0.5 * dx)?;
    let (front, thick) = (&cmp.front[0], &cmp.thickness[0]);
    let water = phase_series(&Dataset::read(&out.join("phases.csv"))?, "water_y_max_m")?;
    figures.extend(xy_chart(
        &figs.join("landslide_slide"),
        "Landslide: slide front and largest vertical thickness, ISPH and VOF",
        "t [s]",
        "[m]",
        &[
            line("ISPH slide front x", cmp.front[0].clone(), 0, Style::Markers),
            line("VOF slide front x", cmp.front[1].clone(), 0, Style::Line),
            line("ISPH slide thickness", cmp.thickness[0].clone(), 1, Style::Markers),
            line("VOF slide thickness", cmp.thickness[1].clone(), 1, Style::Line),
        ],
    )?);
    let mut gauge_lines = Vec::new();
    for (k, &(x, _, _)) in cmp.gauges.iter().enumerate() {
        gauge_lines.push(line(
            &format!("ISPH x = {x} m"),
            cmp.gauge_series[0][k].clone(),
            k,
            Style::Markers,
        ));
        gauge_lines.push(line(
            &format!("VOF x = {x} m"),
            cmp.gauge_series[1][k].clone(),
            k,
            Style::Line,
        ));
    }
    figures.extend(xy_chart(
        &figs.join("landslide_gauges"),
        "Landslide: water surface at the gauges, ISPH and VOF",
        "t [s]",
        "y [m]",
        &gauge_lines,
    )?);
    let mut surface_lines = Vec::new();
    for (k, &t) in scene.output.times_s.iter().enumerate().skip(1) {
        for (solver, dir, style) in [("ISPH", out, Style::Markers), ("VOF", vof.dir.as_path(), Style::Line)] {
            let lines = crate::profile::read_surface(dir, t)?;
            surface_lines.push(line(
                &format!("{solver} t = {t} s"),
                crate::profile::profile(&lines, extent.0 .0, extent.0 .1, dx),
                k,
                style,
            ));
        }
    }
    figures.extend(xy_chart(
        &figs.join("landslide_surfaces"),
        "Landslide: free surface at the output times, ISPH and VOF",
        "x [m]",
        "y [m]",
        &surface_lines,
    )?);
    // the VTU snapshots isph wrote at the output times of the run (up to its end time)
    for &t in &scene.output.times_s {
        let path = out.join("fields").join(format!("{}.vtu", isph::output::time_label(t)));
        if !path.is_file() {
            continue;
        }
        let pts = snapshot(&path)?;
        // the VOF slide's interface and free surface over the particles, where it has them
        let mut overlay = Vec::new();
        for sub in ["surface_slide", "surface"] {
            let file = vof.dir.join(sub).join(format!("{}.csv", isph::output::time_label(t)));
            if file.is_file() {
                overlay.extend(crate::profile::read_isolines(&file)?);
            }
        }
        figures.push(particle_chart(
            &figs.join(format!("landslide_t{:04}ms", (t * 1e3).round() as i64)),
            &format!("Landslide at t = {t:.2} s: ISPH water (dark), slide (yellow); VOF interfaces (red)"),
            &pts,
            (0.0, 1.0),
            extent,
            &overlay,
        )?);
    }
    let last = |v: &[(f64, f64)]| v.last().map_or(f64::NAN, |p| p.1);
    let _ = writeln!(
        md,
        "## Submarine landslide (`multiphase/{}.toml`)\n\nISPH: {} fluid particles (dx = {} m), {} steps, {:.0} s wall.\n\n\
         | t [s] | slide front [m] | slide thickness [m] | water surface top [m] |\n|---:|---:|---:|---:|",
        scene.name, s.fluid_particles, dx, s.steps, s.wall_time_s
    );
    let every = (front.len() / 10).max(1);
    for k in (0..front.len()).step_by(every).filter(|&k| k + 1 < front.len()) {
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
        last(front),
        last(thick),
        last(&water),
        s.phases
            .iter()
            .map(|p| format!("{} {} particles, {:.3} kg/m", p.name, p.particles, p.mass_kg_per_m))
            .collect::<Vec<_>>()
            .join("; ")
    );
    let c = &cmp;
    let _ = writeln!(
        md,
        "### Against the VOF reference\n\nmultiphaseInterFoam ({} reference, {} cells of {} m, {:.0} CPU-s): water, slide \
         (Herschel-Bulkley, kinematic coefficients) and air; the slope a staircase of cells.\n\n\
         | quantity | RMS difference ISPH - VOF | largest |\n|---|---:|---:|\n\
         | slide front [m] | {:.4} | {:.4} |\n| slide thickness [m] | {:.4} | |",
        vof.source, vof.cells, vof.cell_m, vof.execution_time_s, c.front_rms_m, c.front_max_m, c.thickness_rms_m
    );
    for &(x, rms, n) in &c.gauges {
        let _ = writeln!(md, "| surface at gauge x = {x} m [m], {n} times | {rms:.4} | |");
    }
    for &(t, rms, n) in &c.surfaces {
        let _ = writeln!(md, "| free surface at t = {t} s [m], {n} points | {rms:.4} | |");
    }
    let _ = writeln!(md);
    for f in figures.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        let name = f.file_name().unwrap_or_default().to_string_lossy();
        let _ = writeln!(md, "![{}]({link_prefix}{name})\n", name.trim_end_matches(".png"));
    }
    Ok(LandslideReport {
        markdown: md,
        figures,
        comparison: cmp,
    })
}
