//! Convergence studies (`compare converge`): one scene at several particle spacings (ISPH) and
//! cell sizes (VOF), with the cost of each level, the error of each against the finest VOF level
//! and against its own solver's finest level, the observed order of convergence, Roache's grid
//! convergence index and the Richardson-extrapolated value.
//!
//! Order and GCI follow Celik et al. (2008), "Procedure for estimation and reporting of
//! uncertainty due to discretization in CFD applications", J. Fluids Eng. 130, 078001: for three
//! levels h1 < h2 < h3 with r21 = h2/h1, r32 = h3/h2, e21 = phi2 - phi1, e32 = phi3 - phi2,
//!   p = |ln|e32/e21| + q(p)| / ln r21,  q(p) = ln((r21^p - s) / (r32^p - s)),  s = sign(e32/e21),
//!   phi_ext = (r21^p phi1 - phi2) / (r21^p - 1),  GCI21 = 1.25 |e21 / phi1| / (r21^p - 1),
//! and the three are in the asymptotic range when (|e32| / (r32^p - 1)) / (r21^p |e21| / (r21^p - 1))
//! (Roache's GCI32 / (r21^p GCI21) on absolute errors) is within 10 % of 1.

use crate::plot::{self, Series, Style, PALETTE};
use crate::profile::{elevation, height_difference, isoline_front, read_surface};
use crate::vof::VofMode;
use crate::CompareError;
use isph::run::{apply_overrides, run_with, RunOptions};
use isph::Scene;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Options of `compare converge`.
#[derive(Debug, Clone)]
pub struct Options {
    pub scene: Scene,
    /// Particle spacings of the ISPH levels [m].
    pub dx_m: Vec<f64>,
    /// Cell sizes of the VOF levels [m] (none: no VOF levels).
    pub cells_m: Vec<f64>,
    pub out: PathBuf,
    pub data: PathBuf,
    pub vof: VofMode,
    pub np: usize,
    /// interFoam's largest step for levels finer than the scene's cell [s] (1e-4 keeps the
    /// contact line clean at 1.25 mm, docs/validation.md).
    pub fine_vof_max_dt_s: f64,
    pub quiet: bool,
}

/// One run of the study.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Level {
    /// "isph" or "vof".
    pub solver: String,
    /// Particle spacing or cell size [m].
    pub h_m: f64,
    /// Particles (fluid) or cells.
    pub size: usize,
    pub steps: u64,
    /// Wall-clock seconds of the run (interFoam's execution time for VOF) [s].
    pub wall_s: f64,
    /// "live" or "committed" (VOF), "live" (ISPH).
    pub source: String,
    #[serde(skip)]
    pub dir: PathBuf,
}

/// The errors of one level at one output time.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ErrorRow {
    pub solver: String,
    pub h_m: f64,
    pub size: usize,
    pub wall_s: f64,
    pub t_s: f64,
    /// RMS of eta - eta of the finest VOF level [m] (NaN for that level itself).
    pub rms_vs_vof_finest_m: f64,
    /// RMS of eta - eta of this solver's finest level [m] (NaN for that level itself).
    pub rms_vs_own_finest_m: f64,
    /// Tip of the 0.5 isoline [m]; NaN where the fluid touches the end wall (no front).
    pub front_m: f64,
    /// Surface elevation at the stations 1/4, 1/2 and 3/4 of the tank length [m] (NaN where
    /// there is no surface).
    pub eta_quarter_m: f64,
    pub eta_half_m: f64,
    pub eta_three_quarters_m: f64,
}

/// A scalar of one level at one time.
type Functional = fn(&ErrorRow) -> f64;

/// The functionals whose order and GCI a study reports.
const FUNCTIONALS: [(&str, Functional); 4] = [
    ("front_m", |e| e.front_m),
    ("eta_quarter_m", |e| e.eta_quarter_m),
    ("eta_half_m", |e| e.eta_half_m),
    ("eta_three_quarters_m", |e| e.eta_three_quarters_m),
];

/// Observed order and GCI of one quantity over the three finest levels of one solver.
#[derive(Debug, Clone, serde::Serialize)]
pub struct OrderRow {
    pub solver: String,
    pub quantity: String,
    pub t_s: f64,
    /// h of the three levels used, fine to coarse [m].
    pub h1_m: f64,
    pub h2_m: f64,
    pub h3_m: f64,
    pub phi1: f64,
    pub phi2: f64,
    pub phi3: f64,
    /// Observed order (NaN when it cannot be computed).
    pub order: f64,
    /// Richardson-extrapolated value (NaN outside the asymptotic range).
    pub extrapolated: f64,
    /// GCI of the finest level, relative.
    pub gci_fine: f64,
    /// Roache's GCI32 / (r21^p GCI21) on absolute errors: 1 in the asymptotic range.
    pub asymptotic_ratio: f64,
    /// Plain statement of what the numbers mean.
    pub verdict: String,
}

/// Observed order of an error norm: the least-squares slope of ln(error) against ln(h).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SlopeRow {
    pub solver: String,
    pub norm: String,
    pub t_s: f64,
    pub levels: usize,
    pub slope: f64,
}

/// What the study produced.
#[derive(Debug, Clone)]
pub struct Study {
    pub levels: Vec<Level>,
    pub errors: Vec<ErrorRow>,
    pub orders: Vec<OrderRow>,
    pub slopes: Vec<SlopeRow>,
    pub figures: Vec<PathBuf>,
    pub report: PathBuf,
}

/// The free-surface polylines of a surface file.
type Isolines = Vec<Vec<(f64, f64)>>;

/// Safety factor of the GCI for three or more levels (Roache 1998).
pub const GCI_SAFETY: f64 = 1.25;

/// Observed order of three levels (fine to coarse h1 < h2 < h3, values phi1..3), by the
/// fixed-point iteration of Celik et al. (2008). None when the changes vanish or the iteration
/// does not settle.
pub fn observed_order(h: [f64; 3], phi: [f64; 3]) -> Option<f64> {
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    let (e21, e32) = (phi[1] - phi[0], phi[2] - phi[1]);
    if e21 == 0.0 || e32 == 0.0 || !(r21 > 1.0 && r32 > 1.0) {
        return None;
    }
    let s = (e32 / e21).signum();
    let mut p = ((e32 / e21).abs().ln() / r21.ln()).abs();
    for _ in 0..200 {
        let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
        let next = (((e32 / e21).abs().ln() + q) / r21.ln()).abs();
        if !next.is_finite() {
            return None;
        }
        if (next - p).abs() < 1e-10 * p.max(1.0) {
            return Some(next);
        }
        p = next;
    }
    None
}

/// Order, extrapolation, GCI and the verdict of three levels.
pub fn richardson(solver: &str, quantity: &str, t: f64, h: [f64; 3], phi: [f64; 3]) -> OrderRow {
    let mut row = OrderRow {
        solver: solver.into(),
        quantity: quantity.into(),
        t_s: t,
        h1_m: h[0],
        h2_m: h[1],
        h3_m: h[2],
        phi1: phi[0],
        phi2: phi[1],
        phi3: phi[2],
        order: f64::NAN,
        extrapolated: f64::NAN,
        gci_fine: f64::NAN,
        asymptotic_ratio: f64::NAN,
        verdict: String::new(),
    };
    let (e21, e32) = (phi[1] - phi[0], phi[2] - phi[1]);
    if !phi.iter().all(|v| v.is_finite()) {
        row.verdict = "a level has no value".into();
        return row;
    }
    if e21 * e32 < 0.0 {
        row.verdict = format!(
            "oscillatory: the value moves by {e32:+.3e} then {e21:+.3e}, so no order; the spread {:.3e} bounds the discretisation error",
            phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - phi.iter().cloned().fold(f64::INFINITY, f64::min)
        );
        return row;
    }
    let Some(p) = observed_order(h, phi) else {
        row.verdict = "no order: the changes between levels vanish or the iteration does not settle".into();
        return row;
    };
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    row.order = p;
    let gci21 = GCI_SAFETY * (e21 / phi[0]).abs() / (r21.powf(p) - 1.0);
    row.gci_fine = gci21;
    // Roache's check on the absolute error bands: |e32| / (r32^p - 1) = r21^p |e21| / (r21^p - 1)
    // when phi = phi_ext + C h^p exactly
    row.asymptotic_ratio = (e32.abs() / (r32.powf(p) - 1.0)) / (r21.powf(p) * e21.abs() / (r21.powf(p) - 1.0));
    if (row.asymptotic_ratio - 1.0).abs() <= 0.1 && p > 0.3 {
        row.extrapolated = (r21.powf(p) * phi[0] - phi[1]) / (r21.powf(p) - 1.0);
        row.verdict = format!(
            "asymptotic: order {p:.2}, extrapolated {:.4e}, fine-level uncertainty {:.2} %",
            row.extrapolated,
            100.0 * gci21
        );
    } else if (e21 / e32).abs() < 1.0 {
        row.verdict = format!(
            "converging but not in the asymptotic range (GCI ratio {:.2}, order {p:.2}): no extrapolation",
            row.asymptotic_ratio
        );
    } else {
        row.verdict = format!(
            "not converging: the change grows as h falls ({:.3e} then {:.3e})",
            e32, e21
        );
    }
    row
}

/// Least-squares slope of ln(y) against ln(x) over the finite positive points.
pub fn log_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    crate::line_fit(&pts).0
}

fn say(opts: &Options, msg: &str) {
    if !opts.quiet {
        eprintln!("[converge] {msg}");
    }
}

fn label(h: f64) -> String {
    format!("{:.3}mm", h * 1e3).replace('.', "p")
}

/// The ISPH level at spacing `dx`.
fn isph_level(opts: &Options, dx: f64) -> Result<Level, CompareError> {
    let scene = apply_overrides(
        opts.scene.clone(),
        &RunOptions {
            dx_m: Some(dx),
            t_end_s: None,
            quiet: true,
        },
    )?;
    let dir = opts.out.join("isph").join(label(dx));
    say(opts, &format!("isph dx = {} mm", dx * 1e3));
    let (s, _) = run_with(scene, &dir, opts.quiet)?;
    Ok(Level {
        solver: "isph".into(),
        h_m: dx,
        size: s.fluid_particles,
        steps: s.steps,
        wall_s: s.wall_time_s,
        source: "live".into(),
        dir,
    })
}

/// The VOF level at cell size `cell`: a committed reference made at that cell if there is one
/// (and the mode allows), else a live interFoam run.
fn vof_level(opts: &Options, cell: f64) -> Result<Level, CompareError> {
    let mut scene = opts.scene.clone();
    let base_cell = scene.vof.as_ref().map(|v| v.cell_m).unwrap_or(cell);
    if let Some(v) = scene.vof.as_mut() {
        v.cell_m = cell;
        if cell < base_cell * (1.0 - 1e-9) {
            v.max_dt_s = v.max_dt_s.min(opts.fine_vof_max_dt_s);
        }
    }
    let committed = crate::vof::committed_at(&scene, &opts.data, cell)?;
    let use_committed = match opts.vof {
        VofMode::Committed => true,
        VofMode::Live => false,
        VofMode::Auto => committed.is_some() || openfoam_cases::locate().is_none(),
    };
    let r = if use_committed {
        committed.ok_or_else(|| {
            CompareError::Vof(format!(
                "no committed VOF result of {} at {} mm cells in {} (and interFoam {})",
                scene.name,
                cell * 1e3,
                opts.data.join("reference").join(&scene.name).display(),
                if openfoam_cases::locate().is_some() {
                    "not asked for: --vof committed"
                } else {
                    "not on PATH"
                }
            ))
        })?
    } else {
        let dir = opts.out.join("vof").join(label(cell));
        say(opts, &format!("interFoam cell = {} mm", cell * 1e3));
        openfoam_cases::run::run(&scene, &dir, cell, opts.np).map_err(|e| CompareError::Vof(e.to_string()))?;
        crate::vof::read_result(dir, "live")?
    };
    Ok(Level {
        solver: "vof".into(),
        h_m: cell,
        size: r.cells,
        steps: 0,
        wall_s: r.execution_time_s,
        source: r.source.into(),
        dir: r.dir,
    })
}

/// Runs the study and writes `<out>/converge.md`, `levels.csv`, `errors.csv`, `orders.csv`,
/// `slopes.csv` and the figures.
pub fn run(opts: &Options) -> Result<Study, CompareError> {
    let mut dx = opts.dx_m.clone();
    dx.sort_by(|a, b| b.partial_cmp(a).expect("finite"));
    let mut cells = opts.cells_m.clone();
    cells.sort_by(|a, b| b.partial_cmp(a).expect("finite"));
    if dx.len() < 2 {
        return Err(CompareError::Table(format!(
            "--dx: give at least two spacings (three for an order), got {}",
            dx.len()
        )));
    }
    if !cells.is_empty() && opts.scene.vof.is_none() {
        return Err(CompareError::Vof(format!(
            "--cell: scene {} has no [vof] table",
            opts.scene.name
        )));
    }
    let mut levels = Vec::new();
    for &h in &dx {
        levels.push(isph_level(opts, h)?);
    }
    for &c in &cells {
        levels.push(vof_level(opts, c)?);
    }
    let times: Vec<f64> = opts.scene.output.times_s.iter().copied().filter(|&t| t > 0.0).collect();
    // the whole tank: RMS over the x both surfaces cover, stations at fractions of its length
    let window = crate::gate::tank_x(&opts.scene);
    let step = crate::gate::PROFILE_STEP_M;

    // surfaces of every level at every time
    let mut errors = Vec::new();
    for &t in &times {
        let surfaces: Vec<Option<Isolines>> = levels.iter().map(|l| read_surface(&l.dir, t).ok()).collect();
        let station = |f: f64| window.0 + f * (window.1 - window.0);
        let finest = |solver: &str| {
            levels
                .iter()
                .enumerate()
                .filter(|(_, l)| l.solver == solver)
                .min_by(|a, b| a.1.h_m.partial_cmp(&b.1.h_m).expect("finite"))
                .map(|(k, _)| k)
        };
        let (vof_finest, isph_finest) = (finest("vof"), finest("isph"));
        for (k, l) in levels.iter().enumerate() {
            let Some(s) = &surfaces[k] else { continue };
            let rms_to = |other: Option<usize>| match other {
                Some(j) if j != k => surfaces[j]
                    .as_ref()
                    .map_or(f64::NAN, |o| height_difference(s, o, window.0, window.1, step).rms_m),
                _ => f64::NAN,
            };
            let own = if l.solver == "vof" { vof_finest } else { isph_finest };
            let eta = |f: f64| elevation(s, station(f)).unwrap_or(f64::NAN);
            // an isoline that ends within two spacings of the end wall is the wall, not a front
            let front = isoline_front(s)
                .filter(|&x| x < window.1 - 2.0 * l.h_m)
                .unwrap_or(f64::NAN);
            errors.push(ErrorRow {
                solver: l.solver.clone(),
                h_m: l.h_m,
                size: l.size,
                wall_s: l.wall_s,
                t_s: t,
                rms_vs_vof_finest_m: rms_to(vof_finest),
                rms_vs_own_finest_m: rms_to(own),
                front_m: front,
                eta_quarter_m: eta(0.25),
                eta_half_m: eta(0.5),
                eta_three_quarters_m: eta(0.75),
            });
        }
    }

    // orders: three finest levels of each solver; slopes of the error norms over all levels
    let mut orders = Vec::new();
    let mut slopes = Vec::new();
    for solver in ["isph", "vof"] {
        for &t in &times {
            let mut rows: Vec<&ErrorRow> = errors.iter().filter(|e| e.solver == solver && e.t_s == t).collect();
            rows.sort_by(|a, b| a.h_m.partial_cmp(&b.h_m).expect("finite"));
            if rows.len() >= 3 {
                let h = [rows[0].h_m, rows[1].h_m, rows[2].h_m];
                for (q, get) in FUNCTIONALS {
                    let phi = [get(rows[0]), get(rows[1]), get(rows[2])];
                    // a functional no level has (a front in a full tank) gets no row
                    if phi.iter().any(|v| v.is_finite()) {
                        orders.push(richardson(solver, q, t, h, phi));
                    }
                }
            }
            for (norm, get) in [
                (
                    "rms_vs_vof_finest",
                    (|e: &ErrorRow| e.rms_vs_vof_finest_m) as fn(&ErrorRow) -> f64,
                ),
                ("rms_vs_own_finest", |e: &ErrorRow| e.rms_vs_own_finest_m),
            ] {
                let pts: Vec<(f64, f64)> = rows.iter().map(|e| (e.h_m, get(e))).collect();
                let n = pts.iter().filter(|p| p.1.is_finite() && p.1 > 0.0).count();
                if n >= 2 {
                    slopes.push(SlopeRow {
                        solver: solver.into(),
                        norm: norm.into(),
                        t_s: t,
                        levels: n,
                        slope: log_slope(&pts),
                    });
                }
            }
        }
    }

    let figures = figures(opts, &levels, &errors, &times)?;
    let report = write_tables(opts, &levels, &errors, &orders, &slopes, &figures)?;
    Ok(Study {
        levels,
        errors,
        orders,
        slopes,
        figures,
        report,
    })
}

/// Error against h (log-log, with slopes 1 and 2) and error against wall time (both solvers).
fn figures(opts: &Options, levels: &[Level], errors: &[ErrorRow], times: &[f64]) -> Result<Vec<PathBuf>, CompareError> {
    let name = &opts.scene.name;
    let dir = opts.out.join("figures");
    let mut out = Vec::new();
    let mut series = Vec::new();
    let mut anchor: Option<(f64, f64)> = None;
    for (k, &t) in times.iter().enumerate() {
        for (solver, marker) in [("isph", "ISPH"), ("vof", "VOF")] {
            let pts: Vec<(f64, f64)> = errors
                .iter()
                .filter(|e| e.solver == solver && e.t_s == t && e.rms_vs_vof_finest_m.is_finite())
                .map(|e| (e.h_m * 1e3, e.rms_vs_vof_finest_m * 1e3))
                .collect();
            if pts.is_empty() {
                continue;
            }
            if solver == "isph" && anchor.is_none() {
                anchor = pts.iter().cloned().reduce(|a, b| if a.0 > b.0 { a } else { b });
            }
            series.push(Series {
                label: format!("{marker}, t = {t} s"),
                points: pts,
                style: if solver == "isph" { Style::Line } else { Style::Markers },
                color: PALETTE[(2 * k + (solver == "vof") as usize) % PALETTE.len()],
            });
        }
    }
    let h_min = levels.iter().map(|l| l.h_m * 1e3).fold(f64::INFINITY, f64::min);
    if let Some((h0, e0)) = anchor {
        for (p, c) in [(1.0, plot::GREY), (2.0, plot::BLACK_LINE)] {
            series.push(Series {
                label: format!("slope {p}"),
                points: vec![(h0, e0), (h_min, e0 * (h_min / h0).powf(p))],
                style: Style::Line,
                color: c,
            });
        }
    }
    if !series.is_empty() {
        out.extend(plot::loglog_chart(
            &dir.join(format!("{name}_error_vs_h")),
            &format!("{name}: free-surface RMS against the finest VOF"),
            "particle spacing or cell size [mm]",
            "RMS of eta - eta_VOF,finest [mm]",
            &series,
        )?);
    }
    // cost-accuracy: the error at the last time against wall time
    if let Some(&t) = times.last() {
        let mut series = Vec::new();
        for (k, (solver, lab)) in [("isph", "ISPH"), ("vof", "VOF (interFoam)")].iter().enumerate() {
            let pts: Vec<(f64, f64)> = errors
                .iter()
                .filter(|e| e.solver == *solver && e.t_s == t && e.rms_vs_vof_finest_m.is_finite() && e.wall_s > 0.0)
                .map(|e| (e.wall_s, e.rms_vs_vof_finest_m * 1e3))
                .collect();
            if !pts.is_empty() {
                series.push(Series {
                    label: lab.to_string(),
                    points: pts,
                    style: Style::Line,
                    color: PALETTE[k],
                });
            }
        }
        if !series.is_empty() {
            out.extend(plot::loglog_chart(
                &dir.join(format!("{name}_error_vs_time")),
                &format!("{name}: error against cost at t = {t} s (2 cores)"),
                "wall time [s]",
                "RMS of eta - eta_VOF,finest [mm]",
                &series,
            )?);
        }
    }
    Ok(out)
}

fn write_tables(
    opts: &Options,
    levels: &[Level],
    errors: &[ErrorRow],
    orders: &[OrderRow],
    slopes: &[SlopeRow],
    figures: &[PathBuf],
) -> Result<PathBuf, CompareError> {
    crate::write_table(levels, &opts.out.join("levels.csv"))?;
    crate::write_table(errors, &opts.out.join("errors.csv"))?;
    crate::write_table(orders, &opts.out.join("orders.csv"))?;
    crate::write_table(slopes, &opts.out.join("slopes.csv"))?;
    let mut md = format!("# Convergence study: {}\n\n", opts.scene.name);
    md.push_str(
        "| solver | h [mm] | particles or cells | steps | wall [s] | source |\n|---|---:|---:|---:|---:|---|\n",
    );
    for l in levels {
        writeln!(
            md,
            "| {} | {:.3} | {} | {} | {:.1} | {} |",
            l.solver,
            l.h_m * 1e3,
            l.size,
            l.steps,
            l.wall_s,
            l.source
        )
        .unwrap();
    }
    md.push_str(
        "\nFree-surface RMS differences (mm) against the finest VOF level and the solver's own finest level:\n\n",
    );
    let (x0, x1) = crate::gate::tank_x(&opts.scene);
    let st = |f: f64| (x0 + f * (x1 - x0)) * 1e3;
    writeln!(
        md,
        "| solver | h [mm] | t [s] | vs finest VOF | vs own finest | front [m] | eta({:.0} mm) | eta({:.0} mm) | eta({:.0} mm) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        st(0.25),
        st(0.5),
        st(0.75)
    )
    .unwrap();
    for e in errors {
        writeln!(
            md,
            "| {} | {:.3} | {} | {:.2} | {:.2} | {:.4} | {:.2} | {:.2} | {:.2} |",
            e.solver,
            e.h_m * 1e3,
            e.t_s,
            e.rms_vs_vof_finest_m * 1e3,
            e.rms_vs_own_finest_m * 1e3,
            e.front_m,
            e.eta_quarter_m * 1e3,
            e.eta_half_m * 1e3,
            e.eta_three_quarters_m * 1e3
        )
        .unwrap();
    }
    md.push_str("\nObserved order of the error norms (least-squares slope of ln RMS against ln h):\n\n| solver | norm | t [s] | levels | slope |\n|---|---|---:|---:|---:|\n");
    for s in slopes {
        writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} |",
            s.solver, s.norm, s.t_s, s.levels, s.slope
        )
        .unwrap();
    }
    md.push_str("\nRichardson order and GCI (three finest levels; Celik et al. 2008, safety factor 1.25):\n\n| solver | quantity | t [s] | phi1 | phi2 | phi3 | order | GCI fine | ratio | verdict |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for o in orders {
        writeln!(
            md,
            "| {} | {} | {} | {:.5} | {:.5} | {:.5} | {:.2} | {:.2} % | {:.2} | {} |",
            o.solver,
            o.quantity,
            o.t_s,
            o.phi1,
            o.phi2,
            o.phi3,
            o.order,
            100.0 * o.gci_fine,
            o.asymptotic_ratio,
            o.verdict
        )
        .unwrap();
    }
    md.push_str("\nFigures:\n\n");
    for f in figures.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        let rel = f.strip_prefix(&opts.out).unwrap_or(f);
        writeln!(md, "![{}]({})", rel.display(), rel.display()).unwrap();
    }
    let path = opts.out.join("converge.md");
    isph::output::write_atomic(&path, md.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_order_of_a_known_power_law_is_recovered() {
        // phi = 1 + 0.5 h^2 on h = 1, 2, 4 (and a non-constant ratio 1, 1.5, 3)
        for h in [[1.0, 2.0, 4.0], [1.0, 1.5, 3.0]] {
            let phi = h.map(|x: f64| 1.0 + 0.5 * x * x);
            let p = observed_order(h, phi).unwrap();
            assert!((p - 2.0).abs() < 1e-8, "{p}");
            let r = richardson("x", "q", 0.0, h, phi);
            assert!((r.extrapolated - 1.0).abs() < 1e-8, "{r:?}");
            assert!((r.asymptotic_ratio - 1.0).abs() < 1e-8, "{r:?}");
        }
        // first order with a non-constant ratio
        let h = [0.003, 0.0045, 0.006];
        let p = observed_order(h, h.map(|x| 2.0 + 3.0 * x)).unwrap();
        assert!((p - 1.0).abs() < 1e-8, "{p}");
    }

    #[test]
    fn oscillating_and_diverging_levels_are_called_so() {
        let r = richardson("x", "q", 0.0, [1.0, 2.0, 4.0], [1.0, 1.2, 1.1]);
        assert!(r.verdict.starts_with("oscillatory") && r.order.is_nan(), "{r:?}");
        let r = richardson("x", "q", 0.0, [1.0, 2.0, 4.0], [1.0, 1.5, 1.6]);
        assert!(
            r.verdict.starts_with("not converging") || r.verdict.contains("not in the asymptotic"),
            "{r:?}"
        );
        assert!(r.extrapolated.is_nan());
    }

    #[test]
    fn log_slope_is_the_power() {
        let pts: Vec<(f64, f64)> = [1.0f64, 2.0, 4.0, 8.0]
            .iter()
            .map(|&h| (h, 3.0 * h.powf(1.5)))
            .collect();
        assert!((log_slope(&pts) - 1.5).abs() < 1e-12);
    }
}
