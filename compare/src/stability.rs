//! The stability suite (`compare stability`): stiff and extreme scenes of
//! `data/scenes/stability/`, each run to its end time and checked against stated criteria.
//!
//! Every case that must run is checked for: completion (no non-finite value, no particle outside
//! the walls' extent: the run stops at the first), no fluid particle inside a wall's solid at the
//! end, exact mass, kinetic energy at most the potential energy the initial state can release
//! (sum of m |g| (y - y_lowest)), and the density error of Eq. (28) below 5 %. Each case adds its
//! physical expectation. `docs/stability.md` has the table and what each case teaches.

use crate::front::read_front;
use crate::quantity;
use crate::CompareError;
use isph::run::{apply_overrides, run_with, RunError, RunOptions};
use isph::simulation::SimError;
use isph::{Scene, Simulation};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `compare stability`.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// The data directory (holds `scenes/stability/` and `reference/`).
    pub data: PathBuf,
    /// Coarser spacing (x 1.5) and the long cases shortened: a check of the suite for CI.
    pub quick: bool,
    pub quiet: bool,
}

/// One line of the table.
#[derive(Debug, Clone)]
pub struct Row {
    pub case: String,
    pub criterion: String,
    pub measured: String,
    pub pass: bool,
}

/// What the suite found.
#[derive(Debug, Clone)]
pub struct Report {
    pub rows: Vec<Row>,
    /// (case, wall seconds, command that reruns it).
    pub cases: Vec<(String, f64, String)>,
    pub table: PathBuf,
}

impl Report {
    pub fn all_pass(&self) -> bool {
        self.rows.iter().all(|r| r.pass)
    }
}

/// Density error (Eq. 28) allowed in any case: the paper's runs stay near 1 %; 5 % is where the
/// projection has visibly failed (particles bunch or open gaps).
pub const MAX_DENSITY_ERROR: f64 = 0.05;

struct Rows<'a> {
    case: &'a str,
    rows: &'a mut Vec<Row>,
}

impl Rows<'_> {
    fn add(&mut self, criterion: impl Into<String>, measured: impl Into<String>, pass: bool) {
        self.rows.push(Row {
            case: self.case.to_string(),
            criterion: criterion.into(),
            measured: measured.into(),
            pass,
        });
    }
}

/// Potential energy the initial fluid can release [J/m]: sum of m |g| (y - y_lowest).
fn releasable_energy(sim: &Simulation) -> f64 {
    let p = &sim.particles;
    let g = sim.gravity.norm();
    let y0 = p.pos[..p.n_fluid].iter().map(|q| q.y).fold(f64::INFINITY, f64::min);
    p.pos[..p.n_fluid]
        .iter()
        .zip(&p.mass)
        .map(|(q, m)| m * g * (q.y - y0))
        .sum()
}

/// The spacing factor of `--quick`: 1.5, except the tank, whose 0.5 m depth must stay a whole
/// number of spacings (x 1.25: 20 rows) for its bottom pressure to be rho g H.
fn quick_factor(file: &str) -> f64 {
    if file.starts_with("hydrostatic") {
        1.25
    } else {
        1.5
    }
}

fn load(opts: &Options, file: &str, t_end: Option<f64>) -> Result<Scene, CompareError> {
    let scene = Scene::from_file(&opts.data.join("scenes").join("stability").join(file))?;
    let dx = opts.quick.then(|| quick_factor(file) * scene.numerics.dx_m);
    Ok(apply_overrides(
        scene,
        &RunOptions {
            dx_m: dx,
            t_end_s: t_end,
            quiet: true,
        },
    )?)
}

/// The checks every case that must complete gets. Returns the final state if it completed.
fn common(
    rows: &mut Rows,
    result: Result<(isph::run::Summary, Simulation), RunError>,
    e_release: f64,
    out: &Path,
) -> Result<Option<(isph::run::Summary, Simulation)>, CompareError> {
    let (s, sim) = match result {
        Ok(r) => r,
        Err(RunError::Stopped { source, .. }) => {
            rows.add("runs to t_end (no NaN, no escape)", format!("stopped: {source}"), false);
            return Ok(None);
        }
        Err(e) => return Err(e.into()),
    };
    rows.add(
        "runs to t_end (no NaN, no escape)",
        format!("t = {:.3} s, {} steps", s.t_reached_s, s.steps),
        true,
    );
    let p = &sim.particles;
    let inside = (0..p.n_fluid)
        .filter(|&i| sim.walls.min_signed_distance(p.pos[i]) < 0.0)
        .count();
    rows.add("no fluid particle inside a wall", format!("{inside}"), inside == 0);
    rows.add("mass exact", format!("drift {:.1e}", s.mass_drift), s.mass_drift == 0.0);
    let ke_max = kinetic_energy(out)?.into_iter().fold(0.0, f64::max);
    let ratio = ke_max / e_release.max(1e-300);
    rows.add(
        "max kinetic energy <= releasable potential energy",
        format!("{:.3} of {:.3e} J/m", ratio, e_release),
        ratio <= 1.0,
    );
    let ed = (quantity::MAX_DENSITY_ERROR.eval)(&s);
    rows.add(
        format!("max density error (Eq. 28) < {:.0} %", 100.0 * MAX_DENSITY_ERROR),
        format!("{:.2} %", 100.0 * ed),
        ed < MAX_DENSITY_ERROR,
    );
    Ok(Some((s, sim)))
}

/// The kinetic-energy history of a run (column 4 of density_error.csv) [J/m].
fn kinetic_energy(out: &Path) -> Result<Vec<f64>, CompareError> {
    let d = crate::data::Dataset::read(&out.join("density_error.csv"))?;
    Ok(d.rows.iter().map(|r| r[4]).collect())
}

fn last_front(out: &Path) -> Result<(f64, f64), CompareError> {
    let f = read_front(out)?;
    Ok((f[0].1, f.last().map_or(f64::NAN, |r| r.1)))
}

type Check<'a> = dyn FnMut(&mut Rows, &isph::run::Summary, &Simulation, &Path) -> Result<(), CompareError> + 'a;

/// Runs one case: the common checks, then `check` if it completed.
fn run_case(
    opts: &Options,
    name: &str,
    t_end: Option<f64>,
    rows: &mut Vec<Row>,
    cases: &mut Vec<(String, f64, String)>,
    check: &mut Check,
) -> Result<(), CompareError> {
    let scene = load(opts, &format!("{name}.toml"), t_end)?;
    let out = opts.out.join("runs").join(name);
    let e_release = releasable_energy(&Simulation::new(scene.clone()).map_err(RunError::from)?);
    if !opts.quiet {
        eprintln!("[stability] {name}");
    }
    let start = Instant::now();
    let result = run_with(scene, &out, true);
    let wall = start.elapsed().as_secs_f64();
    let quick_flag = if opts.quick {
        format!(" --dx <{} dx>", quick_factor(name))
    } else {
        String::new()
    };
    let t_flag = t_end.map_or(String::new(), |t| format!(" --t-end {t}"));
    cases.push((
        name.to_string(),
        wall,
        format!("isph run data/scenes/stability/{name}.toml{quick_flag}{t_flag}"),
    ));
    let mut r = Rows { case: name, rows };
    if let Some((s, sim)) = common(&mut r, result, e_release, &out)? {
        check(&mut r, &s, &sim, &out)?;
    }
    Ok(())
}

/// Runs the suite and writes `<out>/stability.md` and `<out>/stability.csv`.
pub fn run(opts: &Options) -> Result<Report, CompareError> {
    let mut rows = Vec::new();
    let mut cases = Vec::new();
    rigid_column(opts, &mut rows, &mut cases)?;
    power_laws(opts, &mut rows, &mut cases)?;
    mud_stiff_regularisation(opts, &mut rows, &mut cases)?;
    water_les_impact(opts, "water_les_impact", &mut rows, &mut cases)?;
    water_les_impact(opts, "water_wall_function_impact", &mut rows, &mut cases)?;
    water_impact_fallback(opts, &mut rows, &mut cases)?;
    adaptive_step(opts, &mut rows, &mut cases)?;
    hydrostatic_20s(opts, &mut rows, &mut cases)?;
    gate_no_tailwater(opts, &mut rows, &mut cases)?;
    let table = opts.out.join("stability.md");
    isph::output::write_atomic(&table, markdown(&rows, &cases).as_bytes())?;
    crate::table::write_csv(&mut frame(&rows)?, &opts.out.join("stability.csv"))?;
    Ok(Report { rows, cases, table })
}

/// The cases run so far: (case, wall seconds, command that reruns it).
type Cases = Vec<(String, f64, String)>;

/// The rigid limit: the column must stand.
fn rigid_column(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 1. rigid limit: the column must stand
    run_case(opts, "rigid_column", None, rows, cases, &mut |r, s, sim, out| {
        let (x0, x1) = last_front(out)?;
        let dx = s.dx_m;
        r.add(
            "column stands: front moves < 0.1 dx",
            format!("{:.3} dx", (x1 - x0) / dx),
            (x1 - x0).abs() < 0.1 * dx,
        );
        // a Newtonian column of the plateau viscosity tau_B m creeps at about rho g H^2 / (tau_B m)
        let v = isph::diagnostics::max_speed(&sim.particles);
        let creep = 1200.0 * 9.81 * 0.1 * 0.1 / (1500.0 * 100.0);
        r.add(
            "speed at t_end < creep rate rho g H^2 / (tau_B m)",
            format!("{:.2e} m/s (creep {:.1e})", v, creep),
            v < creep,
        );
        Ok(())
    })?;
    Ok(())
}

/// Power law, n = 0.2 and n = 1.5: the front advances, slower than Ritter's.
fn power_laws(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 2. power law, n = 0.2 and n = 1.5: the front advances, slower than Ritter's
    for name in ["power_law_n02", "shear_thickening_n15"] {
        run_case(opts, name, None, rows, cases, &mut |r, s, _sim, out| {
            let (x0, x1) = last_front(out)?;
            let ritter = x0 + 2.0 * (9.81f64 * 0.1).sqrt() * s.t_reached_s;
            r.add(
                "front advances, not past the inviscid Ritter front",
                format!("{x1:.3} m (start {x0:.3}, Ritter {ritter:.3})"),
                x1 > x0 + 0.1 && x1 < ritter,
            );
            r.add(
                "viscous solves converged",
                format!(
                    "{} not converged ({}, max {} iterations)",
                    s.viscous_not_converged, s.viscous_step, s.max_viscous_iterations
                ),
                s.viscous_not_converged == 0,
            );
            Ok(())
        })?;
    }
    Ok(())
}

/// The paper's mud with apparent viscosity up to 1e6 Pa s, implicit at dt = 1 ms.
fn mud_stiff_regularisation(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 3. the paper's mud with apparent viscosity up to 1e6 Pa s, implicit at dt = 1 ms
    let vof_front = read_front(&opts.data.join("reference").join("dambreak_mud"))?;
    run_case(
        opts,
        "mud_stiff_regularisation",
        None,
        rows,
        cases,
        &mut |r, s, _sim, out| {
            r.add(
                "apparent viscosity reaches 1e6 Pa s",
                format!("{:.3e} Pa s", s.max_viscosity_pa_s),
                s.max_viscosity_pa_s >= 0.99e6,
            );
            r.add(
                "implicit viscous solves converged",
                format!(
                    "{} not converged, max {} iterations",
                    s.viscous_not_converged, s.max_viscous_iterations
                ),
                s.viscous_not_converged == 0,
            );
            let (x0, x1) = last_front(out)?;
            let t = s.t_reached_s;
            let xv = crate::front::interpolate(&vof_front, t).unwrap_or(f64::NAN);
            // the default m = 100 s run is 1.6 % of the travel from the VOF front at 0.6 s; 10 %
            // leaves room for the stiffer unyielded zones without letting a stalled run pass
            let err = (x1 - xv) / (xv - x0);
            r.add(
                format!("front at {t:.2} s within 10 % of the travel of the VOF reference"),
                format!("{x1:.3} m vs {xv:.3} m ({:+.1} %)", 100.0 * err),
                err.abs() < 0.10,
            );
            Ok(())
        },
    )?;
    Ok(())
}

/// Water with LES through the impact and the plunging jet (`name`: `water_les_impact`, or
/// `water_wall_function_impact`, the same with the log-law walls and side walls).
fn water_les_impact(opts: &Options, name: &str, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 4. water with LES through the impact and the plunging jet
    let t_les = opts.quick.then_some(0.8);
    run_case(opts, name, t_les, rows, cases, &mut |r, s, _sim, out| {
        let f = read_front(out)?;
        let hit = f.iter().find(|&&(_, x)| x >= 0.3 - 0.02).map(|&(t, _)| t);
        r.add(
            "front reaches the far wall (x = 0.3 m)",
            hit.map_or("never".into(), |t| format!("at t = {t:.3} s")),
            hit.is_some(),
        );
        let ke = kinetic_energy(out)?;
        let ke_max = ke.iter().copied().fold(0.0, f64::max);
        let ke_end = ke.last().copied().unwrap_or(f64::NAN);
        r.add(
            "impacts and breaking dissipate: KE at t_end < 1/2 max KE",
            format!("{:.3} of max at t = {:.2} s", ke_end / ke_max, s.t_reached_s),
            ke_end < 0.5 * ke_max,
        );
        Ok(())
    })?;
    Ok(())
}

/// A dam break's run-up on the far wall falling back onto the flow (issue 20): the case that
/// stopped the shipped water numerics (no shifting, no density relaxation) at 0.83 s; with its
/// [shifting] it must run through. The quick run stops at 1.2 s, after the fall-back.
fn water_impact_fallback(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    let t_end = opts.quick.then_some(1.2);
    run_case(
        opts,
        "water_impact_fallback",
        t_end,
        rows,
        cases,
        &mut |r, s, _sim, out| {
            let f = read_front(out)?;
            let hit = f.iter().find(|&&(_, x)| x >= 4.0 - 0.05).map(|&(t, _)| t);
            r.add(
                "front reaches the far wall (x = 4 m)",
                hit.map_or("never".into(), |t| format!("at t = {t:.3} s")),
                hit.is_some(),
            );
            // a collapsing step is what stopped the run without the remedy: the smallest step of
            // the run with it was 2.5e-4 s at 5,000 particles; 1e-5 s leaves a factor of 25
            r.add(
                "smallest step > 1e-5 s (no collapse at the fall-back)",
                format!("{:.2e} s", s.min_dt_s),
                s.min_dt_s > 1e-5,
            );
            Ok(())
        },
    )?;
    Ok(())
}

/// The largest adaptive step, then a fixed step twice it.
fn adaptive_step(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 5. the largest adaptive step, then a fixed step twice it
    let mut largest = None;
    run_case(opts, "adaptive_largest", None, rows, cases, &mut |r, s, _sim, out| {
        largest = Some(s.max_dt_s);
        let (x0, x1) = last_front(out)?;
        // the same scene with the default controller (cfl 0.2, force 0.25, dt_max 2 ms)
        let mut scene = load(opts, "adaptive_largest.toml", None)?;
        scene.name = "adaptive_default".into();
        scene.numerics.time_step = isph::scene::TimeStep::Adaptive {
            cfl: 0.2,
            viscous_number: 0.125,
            force_number: 0.25,
            dt_max_s: 0.002,
        };
        let dout = opts.out.join("runs").join("adaptive_default");
        run_with(scene, &dout, true)?;
        let (_, xd) = last_front(&dout)?;
        // a step 2.5x longer moves the front by 0.1 % here; 3 % of the travel is far above that
        let err = (x1 - xd) / (xd - x0);
        r.add(
            "front as with the default controller (within 3 % of travel)",
            format!(
                "{x1:.4} m vs {xd:.4} m ({:+.2} %), largest dt {:.2e} s, mean {:.2e} s",
                100.0 * err,
                s.max_dt_s,
                s.mean_dt_s
            ),
            err.abs() < 0.03,
        );
        Ok(())
    })?;
    if let Some(dt) = largest {
        let name = "adaptive_twice";
        let mut scene = load(opts, "adaptive_largest.toml", None)?;
        scene.name = name.into();
        scene.numerics.time_step = isph::scene::TimeStep::Fixed { dt_s: 2.0 * dt };
        let out = opts.out.join("runs").join(name);
        let start = Instant::now();
        let result = run_with(scene, &out, true);
        cases.push((
            name.to_string(),
            start.elapsed().as_secs_f64(),
            format!("isph run data/scenes/stability/adaptive_largest.toml (time_step = {{ mode = \"fixed\", dt_s = {:.4e} }})", 2.0 * dt),
        ));
        let (measured, pass) = match result {
            Err(RunError::Stopped {
                source: e @ SimError::StepTooLarge { .. },
                ..
            }) => (format!("refused: {e}"), true),
            Err(RunError::Stopped { source, .. }) => (format!("blew up: {source}"), false),
            Ok((s, _)) => (
                format!("ran to t = {:.3} s (neither refused nor reduced)", s.t_reached_s),
                false,
            ),
            Err(e) => return Err(e.into()),
        };
        rows.push(Row {
            case: name.into(),
            criterion: format!("fixed dt = 2 x largest adaptive step ({:.3e} s) is refused", 2.0 * dt),
            measured,
            pass,
        });
    }
    Ok(())
}

/// A tank at rest for 20 s.
fn hydrostatic_20s(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 6. a tank at rest for 20 s
    run_case(opts, "hydrostatic_20s", None, rows, cases, &mut |r, s, sim, _out| {
        let h = crate::reproduce::hydrostatic_check(sim, 0.5);
        // at 1 s the tank's test measures 0.84 % (tests/hydrostatic.rs bounds it by 1 %); 20 s
        // may let round-off grow, 2 % still means at rest
        r.add(
            "at rest: speed < 2 % of sqrt(g H)",
            format!("{:.2} %", 100.0 * h.max_speed_m_s / h.sqrt_gh_m_s),
            h.max_speed_m_s < 0.02 * h.sqrt_gh_m_s,
        );
        // as tests/hydrostatic.rs: RMS deviation from a line < 1 % of rho g H
        r.add(
            "pressure linear: RMS deviation < 1 % of rho g H",
            format!("{:.3} %", 100.0 * h.profile_nonlinearity),
            h.profile_nonlinearity < 0.01,
        );
        r.add(
            "bottom pressure within 2 % of rho g H",
            format!("{:+.2} %", 100.0 * h.bottom_pressure_error),
            h.bottom_pressure_error.abs() < 0.02,
        );
        r.add(
            "Poisson solves converged",
            format!("{} not converged", s.poisson_not_converged),
            s.poisson_not_converged == 0,
        );
        Ok(())
    })?;
    Ok(())
}

/// The gate with no tailwater.
fn gate_no_tailwater(opts: &Options, rows: &mut Vec<Row>, cases: &mut Cases) -> Result<(), CompareError> {
    // 7. the gate with no tailwater
    run_case(opts, "gate_no_tailwater", None, rows, cases, &mut |r, s, _sim, out| {
        let (_, x1) = last_front(out)?;
        // a frictionless jet leaves the 0.15 m reservoir at sqrt(2 g H) = 1.7 m/s
        let bound = 0.156 + (2.0 * 9.81f64 * 0.15).sqrt() * s.t_reached_s;
        r.add(
            "jet runs downstream: front past 0.3 m, behind the frictionless jet",
            format!("{x1:.3} m (bound {bound:.3})"),
            x1 > 0.3 && x1 < bound,
        );
        Ok(())
    })?;
    Ok(())
}

/// `stability.md`: every criterion, then the cases' wall times and commands.
fn markdown(rows: &[Row], cases: &[(String, f64, String)]) -> String {
    let mut md = String::from("| case | criterion | measured | pass |\n|---|---|---|---|\n");
    for r in rows {
        writeln!(
            md,
            "| {} | {} | {} | {} |",
            r.case,
            r.criterion,
            r.measured.replace('|', "/"),
            if r.pass { "pass" } else { "FAIL" }
        )
        .unwrap();
    }
    md.push_str("\n| case | wall time [s] | command |\n|---|---:|---|\n");
    for (c, w, cmd) in cases {
        writeln!(md, "| {c} | {w:.1} | `{cmd}` |").unwrap();
    }
    md
}

/// `stability.csv`: case, criterion, measured, pass.
fn frame(rows: &[Row]) -> Result<polars::prelude::DataFrame, CompareError> {
    polars::df!(
        "case" => rows.iter().map(|r| r.case.as_str()).collect::<Vec<_>>(),
        "criterion" => rows.iter().map(|r| r.criterion.as_str()).collect::<Vec<_>>(),
        "measured" => rows.iter().map(|r| r.measured.as_str()).collect::<Vec<_>>(),
        "pass" => rows.iter().map(|r| r.pass).collect::<Vec<_>>(),
    )
    .map_err(crate::table::err)
}
