//! Convergence studies (`compare converge`): one scene at several particle spacings (ISPH) and
//! cell sizes (VOF), with the cost of each level, the error of each against the finest VOF level
//! and against its own solver's finest level, the observed order of convergence, Roache's grid
//! convergence index and the Richardson-extrapolated value (the maths in `crate::gci`, Celik et
//! al. 2008; the functionals and norms in `crate::quantity`; the markdown and figures in
//! `report`).
//!
//! The tables (`levels.csv`, `errors.csv`, `orders.csv`, `slopes.csv`) are polars DataFrames;
//! the orders and slopes are computed from the errors DataFrame, one group per solver and time.
//!
//! Time step ([`DtRule`]): by default it scales with h, so that a level's time error falls with
//! its spatial one instead of staying at the coarse levels' value and flattening the measured
//! slope. ISPH: the scene's step times dx / dx_scene (the scene's Courant number dt / dx at every
//! level; an adaptive step's CFL, viscous and force limits already scale with h, its dt_max is
//! scaled the same way). interFoam: maxDeltaT = dt_f h / h_f through the finest level's
//! (h_f, dt_f), dt_f being the scene's vof.max_dt_s scaled to h_f, and at most `fine_vof_max_dt_s`
//! if h_f is finer than the scene's cell (the 1.25 mm cells need 1e-4 s, docs/validation.md);
//! its Courant limit maxCo h / |U| scales with h by itself. With a first-order time scheme and
//! dt proportional to h, the measured order is min(p_space, 1), not p_space alone: a slope
//! above 1 would need dt proportional to h^p.

mod levels;
mod report;

use crate::gci::{log_slope, richardson};
use crate::jobs::Mode;
use crate::profile::read_surface;
use crate::quantity::{SurfaceAt, SurfaceQuantity, FUNCTIONALS, NORMS, RMS_VS_OWN_FINEST, RMS_VS_VOF_FINEST};
use crate::table::{err, f64_column};
use crate::uncertainty::{self, Band};
use crate::vof::VofMode;
use crate::CompareError;
use isph::scene::TimeStep;
use isph::Scene;
use polars::prelude::*;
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
    /// How the time step follows h across the levels.
    pub dt_rule: DtRule,
    pub quiet: bool,
    /// Concurrent ISPH levels (`crate::jobs`); the tables are identical for any count but for
    /// their measured wall times.
    pub jobs: usize,
    /// Run the levels, write them as a job list, or read them from finished directories.
    pub mode: Mode,
}

/// How the time step of a level follows its spacing or cell size h.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DtRule {
    /// dt proportional to h (the module's doc): the time error falls with h as the spatial one.
    #[default]
    Scaled,
    /// The scene's step at every ISPH level and vof.max_dt_s at every VOF level
    /// (`fine_vof_max_dt_s` below the scene's cell): the studies of docs/convergence.md before
    /// the rule existed.
    Fixed,
}

impl DtRule {
    pub fn name(self) -> &'static str {
        match self {
            DtRule::Scaled => "scaled",
            DtRule::Fixed => "fixed",
        }
    }
}

/// The ISPH time step at spacing `dx` [m] under `rule`: the scene's step, times dx / dx_scene
/// when scaled (a fixed dt_s, or an adaptive step's dt_max_s).
pub fn isph_time_step(scene: &Scene, dx: f64, rule: DtRule) -> TimeStep {
    let f = match rule {
        DtRule::Scaled => dx / scene.numerics.dx_m,
        DtRule::Fixed => 1.0,
    };
    match scene.numerics.time_step {
        TimeStep::Fixed { dt_s } => TimeStep::Fixed { dt_s: dt_s * f },
        TimeStep::Adaptive {
            cfl,
            viscous_number,
            force_number,
            dt_max_s,
        } => TimeStep::Adaptive {
            cfl,
            viscous_number,
            force_number,
            dt_max_s: dt_max_s * f,
        },
    }
}

/// interFoam's largest step (maxDeltaT) [s] at cell size `cell` [m] in a study whose VOF levels
/// are `cells` [m], under `rule` (the module's doc); None without a [vof] table.
pub fn vof_max_dt(scene: &Scene, cells: &[f64], cell: f64, rule: DtRule, fine_max_dt_s: f64) -> Option<f64> {
    let vof = scene.vof.as_ref()?;
    let capped = |c: f64, dt: f64| {
        if c < vof.cell_m * (1.0 - 1e-9) {
            dt.min(fine_max_dt_s)
        } else {
            dt
        }
    };
    Some(match rule {
        DtRule::Fixed => capped(cell, vof.max_dt_s),
        DtRule::Scaled => {
            let finest = cells.iter().copied().fold(cell, f64::min);
            capped(finest, vof.max_dt_s * finest / vof.cell_m) * cell / finest
        }
    })
}

/// One run of the study.
#[derive(Debug, Clone)]
pub struct Level {
    /// "isph" or "vof".
    pub solver: String,
    /// Particle spacing or cell size [m].
    pub h_m: f64,
    /// Particles (fluid) or cells.
    pub size: usize,
    /// The step the rule gave the level [s]: ISPH's fixed step (or adaptive dt_max), interFoam's
    /// maxDeltaT.
    pub dt_s: f64,
    pub steps: u64,
    /// Wall-clock seconds of the run (interFoam's execution time for VOF) [s].
    pub wall_s: f64,
    /// "live" or "committed" (VOF), "live" (ISPH).
    pub source: String,
    pub dir: PathBuf,
}

/// The errors of one level at one output time.
#[derive(Debug, Clone)]
pub struct ErrorRow {
    pub solver: String,
    pub h_m: f64,
    pub size: usize,
    pub wall_s: f64,
    pub t_s: f64,
    /// [`RMS_VS_VOF_FINEST`] [m] (NaN for that level itself).
    pub rms_vs_vof_finest_m: f64,
    /// [`RMS_VS_OWN_FINEST`] [m] (NaN for that level itself).
    pub rms_vs_own_finest_m: f64,
    /// The value of each of `quantity::FUNCTIONALS`, in that order.
    pub functionals: Vec<f64>,
}

impl ErrorRow {
    /// The value of functional `q` (NaN if it is not one of `quantity::FUNCTIONALS`).
    pub fn functional(&self, q: &SurfaceQuantity) -> f64 {
        FUNCTIONALS
            .iter()
            .position(|f| f.name == q.name)
            .map_or(f64::NAN, |k| self.functionals[k])
    }
}

/// Observed order and GCI of one quantity over the three finest levels of one solver.
#[derive(Debug, Clone)]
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
#[derive(Debug, Clone)]
pub struct SlopeRow {
    pub solver: String,
    pub norm: String,
    pub t_s: f64,
    pub levels: usize,
    pub slope: f64,
}

/// One ISPH level against the reference's band in one region at one time.
#[derive(Debug, Clone)]
pub struct BandRow {
    pub t_s: f64,
    /// The ISPH level's spacing [m].
    pub isph_h_m: f64,
    pub band: Band,
}

/// What the study produced.
#[derive(Debug, Clone)]
pub struct Study {
    pub levels: Vec<Level>,
    pub errors: Vec<ErrorRow>,
    pub orders: Vec<OrderRow>,
    pub slopes: Vec<SlopeRow>,
    /// Every ISPH level against the finest VOF level's uncertainty band, per time and region
    /// (`crate::uncertainty`; empty with fewer than three VOF levels).
    pub bands: Vec<BandRow>,
    pub figures: Vec<PathBuf>,
    pub report: PathBuf,
    /// The job list of `--plan` (the study then has no levels and no report).
    pub plan: Vec<String>,
}

fn say(opts: &Options, msg: &str) {
    if !opts.quiet {
        eprintln!("[converge] {msg}");
    }
}

fn label(h: f64) -> String {
    format!("{:.3}mm", h * 1e3).replace('.', "p")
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
    let (levels, plan) = levels::levels(opts, &dx, &cells)?;
    if let Mode::Plan(_) = opts.mode {
        return Ok(Study {
            levels,
            errors: Vec::new(),
            orders: Vec::new(),
            slopes: Vec::new(),
            bands: Vec::new(),
            figures: Vec::new(),
            report: PathBuf::new(),
            plan,
        });
    }
    let times: Vec<f64> = opts.scene.output.times_s.iter().copied().filter(|&t| t > 0.0).collect();
    let errors = measure(opts, &levels, &times);
    let mut error_table = errors_frame(&errors)?;
    let (orders, slopes) = orders(&error_table, &times)?;
    let bands = bands(opts, &levels, &times);
    let figures = report::figures(opts, &levels, &errors, &times)?;
    crate::table::write_csv(&mut levels_frame(&levels)?, &opts.out.join("levels.csv"))?;
    crate::table::write_csv(&mut error_table, &opts.out.join("errors.csv"))?;
    crate::table::write_csv(&mut orders_frame(&orders)?, &opts.out.join("orders.csv"))?;
    crate::table::write_csv(&mut slopes_frame(&slopes)?, &opts.out.join("slopes.csv"))?;
    if !bands.is_empty() {
        crate::table::write_csv(&mut bands_frame(&bands)?, &opts.out.join("bands.csv"))?;
    }
    let report = opts.out.join("converge.md");
    let md = report::markdown(opts, &levels, &errors, &orders, &slopes, &bands, &figures);
    isph::output::write_atomic(&report, md.as_bytes())?;
    Ok(Study {
        levels,
        errors,
        orders,
        slopes,
        bands,
        figures,
        report,
        plan: Vec::new(),
    })
}

/// The norms and functionals of every level at every time (a level without a surface at a
/// time has no row there). The whole tank: RMS over the x both surfaces cover, stations at
/// fractions of its length.
fn measure(opts: &Options, levels: &[Level], times: &[f64]) -> Vec<ErrorRow> {
    let window = crate::gate::tank_x(&opts.scene);
    let finest = |solver: &str| {
        levels
            .iter()
            .enumerate()
            .filter(|(_, l)| l.solver == solver)
            .min_by(|a, b| a.1.h_m.partial_cmp(&b.1.h_m).expect("finite"))
            .map(|(k, _)| k)
    };
    let (vof_finest, isph_finest) = (finest("vof"), finest("isph"));
    let mut errors = Vec::new();
    for &t in times {
        let surfaces: Vec<Option<SurfaceAt>> = levels
            .iter()
            .map(|l| {
                read_surface(&l.dir, t).ok().map(|lines| SurfaceAt {
                    lines,
                    window,
                    h_m: l.h_m,
                })
            })
            .collect();
        for (k, l) in levels.iter().enumerate() {
            let Some(s) = &surfaces[k] else { continue };
            let norm = |q: &crate::quantity::NormQuantity, other: Option<usize>| match other {
                Some(j) if j != k => surfaces[j].as_ref().map_or(f64::NAN, |o| (q.eval)(s, o)),
                _ => f64::NAN,
            };
            let own = if l.solver == "vof" { vof_finest } else { isph_finest };
            errors.push(ErrorRow {
                solver: l.solver.clone(),
                h_m: l.h_m,
                size: l.size,
                wall_s: l.wall_s,
                t_s: t,
                rms_vs_vof_finest_m: norm(&RMS_VS_VOF_FINEST, vof_finest),
                rms_vs_own_finest_m: norm(&RMS_VS_OWN_FINEST, own),
                functionals: FUNCTIONALS.iter().map(|q| (q.eval)(s)).collect(),
            });
        }
    }
    errors
}

/// Every ISPH level against the band of the three finest VOF levels, at every time and in every
/// region of the flow (`crate::uncertainty`; the dam break's regions from the finest VOF front).
fn bands(opts: &Options, levels: &[Level], times: &[f64]) -> Vec<BandRow> {
    let mut vof: Vec<(f64, PathBuf)> = levels
        .iter()
        .filter(|l| l.solver == "vof")
        .map(|l| (l.h_m, l.dir.clone()))
        .collect();
    vof.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut rows = Vec::new();
    for l in levels.iter().filter(|l| l.solver == "isph") {
        for (t, band) in uncertainty::bands_at(&opts.scene, &vof, &l.dir, times) {
            rows.push(BandRow {
                t_s: t,
                isph_h_m: l.h_m,
                band,
            });
        }
    }
    // by time, then spacing, as the other tables
    rows.sort_by(|a, b| a.t_s.total_cmp(&b.t_s).then(b.isph_h_m.total_cmp(&a.isph_h_m)));
    rows
}

/// The column of norm `q` in the errors table.
fn norm_column(q: &crate::quantity::NormQuantity) -> String {
    format!("{}_m", q.name)
}

/// Orders of every functional over the three finest levels of each solver, and slopes of the
/// error norms over all levels, from the errors table grouped by solver and time.
fn orders(errors: &DataFrame, times: &[f64]) -> Result<(Vec<OrderRow>, Vec<SlopeRow>), CompareError> {
    let mut orders = Vec::new();
    let mut slopes = Vec::new();
    for solver in ["isph", "vof"] {
        for &t in times {
            let mask = errors.column("solver").map_err(err)?.str().map_err(err)?.equal(solver)
                & errors.column("t_s").map_err(err)?.f64().map_err(err)?.equal(t);
            let group = errors
                .filter(&mask)
                .map_err(err)?
                .sort(["h_m"], SortMultipleOptions::default().with_maintain_order(true))
                .map_err(err)?;
            let h = f64_column(&group, "h_m")?;
            if h.len() >= 3 {
                for q in &FUNCTIONALS {
                    let v = f64_column(&group, q.name)?;
                    let phi = [v[0], v[1], v[2]];
                    // a functional no level has (a front in a full tank) gets no row
                    if phi.iter().any(|v| v.is_finite()) {
                        orders.push(order_row(solver, q.name, t, [h[0], h[1], h[2]], phi));
                    }
                }
            }
            for q in &NORMS {
                let v = f64_column(&group, &norm_column(q))?;
                let pts: Vec<(f64, f64)> = h.iter().copied().zip(v).collect();
                let n = pts.iter().filter(|p| p.1.is_finite() && p.1 > 0.0).count();
                if n >= 2 {
                    slopes.push(SlopeRow {
                        solver: solver.into(),
                        norm: q.name.into(),
                        t_s: t,
                        levels: n,
                        slope: log_slope(&pts),
                    });
                }
            }
        }
    }
    Ok((orders, slopes))
}

/// The order row of one quantity: `crate::gci::richardson` of its three finest levels.
fn order_row(solver: &str, quantity: &str, t: f64, h: [f64; 3], phi: [f64; 3]) -> OrderRow {
    let r = richardson(h, phi);
    OrderRow {
        solver: solver.into(),
        quantity: quantity.into(),
        t_s: t,
        h1_m: h[0],
        h2_m: h[1],
        h3_m: h[2],
        phi1: phi[0],
        phi2: phi[1],
        phi3: phi[2],
        order: r.order,
        extrapolated: r.extrapolated,
        gci_fine: r.gci_fine,
        asymptotic_ratio: r.asymptotic_ratio,
        verdict: r.verdict,
    }
}

/// `levels.csv`.
fn levels_frame(levels: &[Level]) -> Result<DataFrame, CompareError> {
    df!(
        "solver" => levels.iter().map(|l| l.solver.as_str()).collect::<Vec<_>>(),
        "h_m" => levels.iter().map(|l| l.h_m).collect::<Vec<_>>(),
        "size" => levels.iter().map(|l| l.size as u64).collect::<Vec<_>>(),
        "dt_s" => levels.iter().map(|l| l.dt_s).collect::<Vec<_>>(),
        "steps" => levels.iter().map(|l| l.steps).collect::<Vec<_>>(),
        "wall_s" => levels.iter().map(|l| l.wall_s).collect::<Vec<_>>(),
        "source" => levels.iter().map(|l| l.source.as_str()).collect::<Vec<_>>(),
    )
    .map_err(err)
}

/// `errors.csv`: the level, the norms (columns `<norm>_m`), one column per functional.
fn errors_frame(errors: &[ErrorRow]) -> Result<DataFrame, CompareError> {
    let col = |f: fn(&ErrorRow) -> f64| errors.iter().map(f).collect::<Vec<_>>();
    let mut df = df!(
        "solver" => errors.iter().map(|e| e.solver.as_str()).collect::<Vec<_>>(),
        "h_m" => col(|e| e.h_m),
        "size" => errors.iter().map(|e| e.size as u64).collect::<Vec<_>>(),
        "wall_s" => col(|e| e.wall_s),
        "t_s" => col(|e| e.t_s),
        norm_column(&RMS_VS_VOF_FINEST) => col(|e| e.rms_vs_vof_finest_m),
        norm_column(&RMS_VS_OWN_FINEST) => col(|e| e.rms_vs_own_finest_m),
    )
    .map_err(err)?;
    for (k, q) in FUNCTIONALS.iter().enumerate() {
        let values: Vec<f64> = errors.iter().map(|e| e.functionals[k]).collect();
        df.with_column(Column::new(q.name.into(), values)).map_err(err)?;
    }
    Ok(df)
}

/// `orders.csv`.
fn orders_frame(orders: &[OrderRow]) -> Result<DataFrame, CompareError> {
    let col = |f: fn(&OrderRow) -> f64| orders.iter().map(f).collect::<Vec<_>>();
    let text = |f: fn(&OrderRow) -> &str| orders.iter().map(f).collect::<Vec<_>>();
    df!(
        "solver" => text(|o| &o.solver),
        "quantity" => text(|o| &o.quantity),
        "t_s" => col(|o| o.t_s),
        "h1_m" => col(|o| o.h1_m),
        "h2_m" => col(|o| o.h2_m),
        "h3_m" => col(|o| o.h3_m),
        "phi1" => col(|o| o.phi1),
        "phi2" => col(|o| o.phi2),
        "phi3" => col(|o| o.phi3),
        "order" => col(|o| o.order),
        "extrapolated" => col(|o| o.extrapolated),
        "gci_fine" => col(|o| o.gci_fine),
        "asymptotic_ratio" => col(|o| o.asymptotic_ratio),
        "verdict" => text(|o| &o.verdict),
    )
    .map_err(err)
}

/// `bands.csv`.
fn bands_frame(rows: &[BandRow]) -> Result<DataFrame, CompareError> {
    let col = |f: fn(&BandRow) -> f64| rows.iter().map(f).collect::<Vec<_>>();
    df!(
        "t_s" => col(|r| r.t_s),
        "isph_h_m" => col(|r| r.isph_h_m),
        "region" => rows.iter().map(|r| r.band.region).collect::<Vec<_>>(),
        "x_min_m" => col(|r| r.band.x_min_m),
        "x_max_m" => col(|r| r.band.x_max_m),
        "stations" => rows.iter().map(|r| r.band.stations as u64).collect::<Vec<_>>(),
        "monotone_stations" => rows.iter().map(|r| r.band.monotone as u64).collect::<Vec<_>>(),
        "order" => col(|r| r.band.order),
        "band_rms_m" => col(|r| r.band.band_rms_m),
        "difference_rms_m" => col(|r| r.band.difference_rms_m),
        "inside_fraction" => col(|r| r.band.inside_fraction),
        "verdict" => rows.iter().map(|r| r.band.verdict()).collect::<Vec<_>>(),
    )
    .map_err(err)
}

/// `slopes.csv`.
fn slopes_frame(slopes: &[SlopeRow]) -> Result<DataFrame, CompareError> {
    df!(
        "solver" => slopes.iter().map(|s| s.solver.as_str()).collect::<Vec<_>>(),
        "norm" => slopes.iter().map(|s| s.norm.as_str()).collect::<Vec<_>>(),
        "t_s" => slopes.iter().map(|s| s.t_s).collect::<Vec<_>>(),
        "levels" => slopes.iter().map(|s| s.levels as u64).collect::<Vec<_>>(),
        "slope" => slopes.iter().map(|s| s.slope).collect::<Vec<_>>(),
    )
    .map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dt(ts: TimeStep) -> f64 {
        ts.reference_s()
    }

    #[test]
    fn the_scaled_isph_step_keeps_the_scenes_courant_number() {
        // the gate: 1 ms at 2.8 mm
        let s = crate::testdata::scene("gate_regular");
        for dx in [0.006, 0.0042, 0.0028, 0.002] {
            let scaled = dt(isph_time_step(&s, dx, DtRule::Scaled));
            assert!((scaled / dx - 1e-3 / 0.0028).abs() < 1e-12 / 0.0028, "{dx}: {scaled}");
            assert_eq!(dt(isph_time_step(&s, dx, DtRule::Fixed)), 1e-3);
        }
        // an adaptive step keeps its limits and scales its dt_max
        let mut a = s.clone();
        a.numerics.time_step = TimeStep::Adaptive {
            cfl: 0.2,
            viscous_number: 0.125,
            force_number: 0.25,
            dt_max_s: 2e-3,
        };
        match isph_time_step(&a, 0.0014, DtRule::Scaled) {
            TimeStep::Adaptive { cfl, dt_max_s, .. } => {
                assert_eq!(cfl, 0.2);
                assert!((dt_max_s - 1e-3).abs() < 1e-15, "{dt_max_s}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_scaled_vof_cap_runs_through_the_finest_levels_stable_step() {
        let s = crate::testdata::scene("gate_regular"); // vof: 2.5 mm cells, max dt 1e-3 s
        let cells = [0.005, 0.0025, 0.00125];
        let got: Vec<f64> = cells
            .iter()
            .map(|&c| vof_max_dt(&s, &cells, c, DtRule::Scaled, 1e-4).unwrap())
            .collect();
        // the 1.25 mm level needs 1e-4 s; the others follow dt / h = 0.08 s/m
        for (g, want) in got.iter().zip([4e-4, 2e-4, 1e-4]) {
            assert!((g - want).abs() < 1e-15, "{got:?}");
        }
        // the committed studies: 1e-3 s at and above the scene's cell, 1e-4 s below
        let fixed: Vec<f64> = cells
            .iter()
            .map(|&c| vof_max_dt(&s, &cells, c, DtRule::Fixed, 1e-4).unwrap())
            .collect();
        assert_eq!(fixed, [1e-3, 1e-3, 1e-4]);
        // no level finer than the scene's cell: the scene's own (cell, max dt) is the line
        let mud = crate::testdata::scene("dambreak_mud");
        let two = [0.005, 0.0025];
        let got: Vec<f64> = two
            .iter()
            .map(|&c| vof_max_dt(&mud, &two, c, DtRule::Scaled, 1e-4).unwrap())
            .collect();
        assert!(
            (got[0] - 2e-3).abs() < 1e-15 && (got[1] - 1e-3).abs() < 1e-15,
            "{got:?}"
        );
    }
}
