//! The CI gate: scenes at a coarse spacing (or results already run) against their committed
//! VOF references, every threshold a [`Limit`] of a limits file (`data/gate_limits.toml`, the
//! shipped one, with the measurement that justifies each), and `compare gate`, the command that
//! runs it and writes `gate.md` and `gate.xml` (JUnit).
//!
//! Coarse means 1.5 times the scene's spacing (4.2 mm for the gates, 6.75 mm for the dam break),
//! so the three shipped scenes cost about 20 s of CI. A run that stops (an instability the
//! solver catches) fails the gate on `run_stopped`, and its rows without a result are NaN,
//! which fails too.
//!
//! Submodules: `limits` (the limits file, read strictly), `report` (the markdown table and the
//! JUnit XML).

pub mod limits;
pub mod report;

pub use limits::{Bound, Gated, Limit};

use crate::profile::{isoline_front, read_surface};
use crate::quantity::{FrontAt, RunOutcome};
use crate::CompareError;
use isph::run::run_with;
use isph::Scene;
use std::path::{Path, PathBuf};

/// Free-surface polylines of one time, as `profile::read_surface` gives them [m].
type Lines = Vec<Vec<(f64, f64)>>;

/// Spacing of the gate runs relative to the scene's.
pub const COARSE_DX_FACTOR: f64 = 1.5;

/// The region every row is evaluated over today: the x range within the walls.
pub const WHOLE_TANK: &str = "whole tank";

/// One checked value: a limit at one time.
#[derive(Debug, Clone)]
pub struct GateRow {
    pub scene: String,
    /// Name of the quantity (`crate::quantity`).
    pub quantity: &'static str,
    /// The output time [s]; None for a whole-run quantity.
    pub t_s: Option<f64>,
    /// The x range the value is evaluated over.
    pub region: &'static str,
    /// In `unit`; NaN where the run has no result to evaluate.
    pub value: f64,
    pub bound: Bound,
    pub limit: f64,
    pub unit: &'static str,
    pub why: String,
    pub passed: bool,
}

/// The scene at the gate's coarse spacing.
pub fn coarse(scene: Scene) -> Result<Scene, CompareError> {
    let dx = scene.numerics.dx_m * COARSE_DX_FACTOR;
    Ok(isph::run::apply_overrides(
        scene,
        &isph::run::RunOptions {
            dx_m: Some(dx),
            t_end_s: None,
            quiet: true,
        },
    )?)
}

/// Runs `scene` as given (already coarse, possibly altered by a test) into `out` (emptied
/// first) and checks it against `<references>/<name>/` with `limits`. Err for bad input (no
/// limit for the scene, a missing reference) or a run that wrote no summary; a run that stopped
/// is rows that fail.
pub fn check(scene: Scene, limits: &[Limit], references: &Path, out: &Path) -> Result<Vec<GateRow>, CompareError> {
    let name = scene.name.clone();
    let _ = std::fs::remove_dir_all(out);
    if let Err(e) = run_with(scene, out, true) {
        if !out.join("summary.json").is_file() {
            return Err(e.into());
        }
        eprintln!("CI gate: {name} stopped: {e}");
    }
    evaluate(out, limits, references)
}

/// Reads what `evaluate` needs of a result's `summary.json`.
fn outcome(results: &Path) -> Result<RunOutcome, CompareError> {
    let path = results.join("summary.json");
    let err = |message: String| CompareError::Gate(format!("{}: {message}", path.display()));
    let text = std::fs::read_to_string(&path).map_err(|e| err(format!("{e} (an isph output directory?)")))?;
    serde_json::from_str(&text).map_err(|e| err(format!("not an isph summary: {e}")))
}

/// The committed reference of scene `name`: its directory and the scene it was made from (its
/// `scene.toml`, whose walls and initial fluid give the compared x range and depth).
fn reference(references: &Path, name: &str) -> Result<(PathBuf, Scene), CompareError> {
    let dir = references.join(name);
    let path = dir.join("scene.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CompareError::Gate(format!(
            "no reference for scene {name}: {}: {e} (give the references' directory with --references)",
            path.display()
        ))
    })?;
    let scene = Scene::from_toml_str(&text).map_err(|e| CompareError::Gate(format!("{}: {e}", path.display())))?;
    Ok((dir, scene))
}

/// A reference's surface at `t`: its absence is bad input.
fn reference_surface(dir: &Path, t: f64) -> Result<Lines, CompareError> {
    read_surface(dir, t).map_err(|e| CompareError::Gate(format!("reference: {e}")))
}

/// Checks the result directory `results` (an isph output, its summary naming the scene) against
/// `<references>/<scene>/` with every limit of that scene. A surface missing from a run that
/// stopped is a NaN row; from a completed run it is bad input (other output times), an Err.
pub fn evaluate(results: &Path, limits: &[Limit], references: &Path) -> Result<Vec<GateRow>, CompareError> {
    let run = outcome(results)?;
    let name = run.scene.clone();
    let mine: Vec<&Limit> = limits.iter().filter(|l| l.scene == name).collect();
    if mine.is_empty() {
        return Err(CompareError::Gate(format!(
            "{}: the limits have no entry for scene {name}",
            results.display()
        )));
    }
    let (ref_dir, scene) = reference(references, &name)?;
    let window = crate::gate::tank_x(&scene);
    let depth = crate::gate::initial_depth(&scene);
    let completed = run.status == "completed";
    let surface = |t: f64| -> Result<Option<Lines>, CompareError> {
        match read_surface(results, t) {
            Ok(s) => Ok(Some(s)),
            Err(_) if !completed => Ok(None),
            Err(e) => Err(CompareError::Gate(format!(
                "{e} (the run has no surface at the gated time {t} s)"
            ))),
        }
    };
    let mut rows = Vec::new();
    for l in mine {
        let row = |t_s: Option<f64>, value: f64| GateRow {
            scene: name.clone(),
            quantity: l.quantity.name(),
            t_s,
            region: WHOLE_TANK,
            value,
            bound: l.bound,
            limit: l.limit,
            unit: l.quantity.unit(),
            why: l.why.clone(),
            passed: value.is_finite() && l.bound.passes(value, l.limit),
        };
        match l.quantity {
            Gated::Run(q) => rows.push(row(None, (q.eval)(&run))),
            Gated::Surface(q) => {
                for &t in &l.times_s {
                    let b = reference_surface(&ref_dir, t)?;
                    let value = surface(t)?.map_or(f64::NAN, |a| {
                        (q.eval)(&crate::gate::difference(&name, t, &a, &b, window, depth))
                    });
                    rows.push(row(Some(t), value));
                }
            }
            Gated::IsolineFront(q) => {
                let start = isoline_front(&reference_surface(&ref_dir, 0.0)?).unwrap_or(f64::NAN);
                for &t in &l.times_s {
                    let reference_m = isoline_front(&reference_surface(&ref_dir, t)?).unwrap_or(f64::NAN);
                    let x_m = surface(t)?.and_then(|a| isoline_front(&a)).unwrap_or(f64::NAN);
                    let front = FrontAt {
                        x_m,
                        reference_m,
                        reference_start_m: start,
                    };
                    rows.push(row(Some(t), (q.eval)(&front)));
                }
            }
        }
    }
    Ok(rows)
}

/// The result in `results` against its reference's own uncertainty, per region, at the times
/// its surface limits check (`uncertainty::bands_at`), as a markdown section of `gate.md`;
/// a line saying so where the reference has fewer than three levels. It informs and does not gate: the
/// limits are set by fault injection at the gate's coarse spacing, the band says how much of a
/// difference the reference itself cannot resolve (issue 18 item 4).
fn reference_bands(results: &Path, limits: &[Limit], references: &Path) -> String {
    let Ok(run) = outcome(results) else {
        return String::new();
    };
    let Ok((dir, scene)) = reference(references, &run.scene) else {
        return String::new();
    };
    let mut times: Vec<f64> = limits
        .iter()
        .filter(|l| l.scene == run.scene && matches!(l.quantity, Gated::Surface(_)))
        .flat_map(|l| l.times_s.iter().copied())
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let levels = crate::uncertainty::committed_levels(&dir);
    if levels.len() < 3 {
        return format!(
            "\n## {}: no band of the reference's own uncertainty\n\nIts reference has {} VOF level(s) in {}; a band needs three.\n",
            run.scene,
            levels.len(),
            dir.display()
        );
    }
    let bands = crate::uncertainty::bands_at(&scene, &levels, results, &times);
    if bands.is_empty() {
        return String::new();
    }
    let cells = [levels[0].0, levels[1].0, levels[2].0];
    format!(
        "\n## {}: against the reference's own uncertainty (informative, not gated)\n\n{}",
        run.scene,
        crate::uncertainty::band_markdown(&bands, cells)
    )
}

/// What `compare gate` checks and where it writes.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scene files to run at the coarse spacing; with `results` empty too: the scenes the limits
    /// name, from `<data>/scenes/<name>.toml`.
    pub scenes: Vec<PathBuf>,
    /// isph output directories already run (not run again).
    pub results: Vec<PathBuf>,
    /// The limits file.
    pub limits: PathBuf,
    /// The directory holding `<scene name>/` references.
    pub references: PathBuf,
    /// The data directory (default scenes).
    pub data: PathBuf,
    /// Where `gate.md`, `gate.xml` and the runs (`runs/<scene name>/`) go.
    pub out: PathBuf,
}

/// What `compare gate` found and wrote.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub rows: Vec<GateRow>,
    pub markdown: PathBuf,
    pub junit: PathBuf,
}

impl Outcome {
    /// Whether every row passed.
    pub fn passed(&self) -> bool {
        self.rows.iter().all(|r| r.passed)
    }
}

/// `compare gate`: reads the limits, runs or reads every result, evaluates it and writes
/// `<out>/gate.md` and `<out>/gate.xml`. Err for bad input (before any run where it can be
/// seen: the limits, the scene files, the references).
pub fn run(opts: &Options) -> Result<Outcome, CompareError> {
    let limits = limits::read(&opts.limits)?;
    let mut scenes = opts.scenes.clone();
    if scenes.is_empty() && opts.results.is_empty() {
        let mut names: Vec<&str> = Vec::new();
        for l in &limits {
            if !names.contains(&l.scene.as_str()) {
                names.push(&l.scene);
            }
        }
        scenes = names
            .iter()
            .map(|n| opts.data.join("scenes").join(format!("{n}.toml")))
            .collect();
    }
    let mut loaded = Vec::new();
    for path in &scenes {
        let scene = coarse(Scene::from_file(path)?)?;
        if !limits.iter().any(|l| l.scene == scene.name) {
            return Err(CompareError::Gate(format!(
                "{}: the limits ({}) have no entry for scene {}",
                path.display(),
                opts.limits.display(),
                scene.name
            )));
        }
        reference(&opts.references, &scene.name)?;
        loaded.push(scene);
    }
    let mut rows = Vec::new();
    let mut checked: Vec<PathBuf> = Vec::new();
    for dir in &opts.results {
        rows.extend(evaluate(dir, &limits, &opts.references)?);
        checked.push(dir.clone());
    }
    for scene in loaded {
        let out = opts.out.join("runs").join(&scene.name);
        rows.extend(check(scene, &limits, &opts.references, &out)?);
        checked.push(out);
    }
    let mut md = report::markdown(&rows);
    for dir in &checked {
        md.push_str(&reference_bands(dir, &limits, &opts.references));
    }
    let markdown = opts.out.join("gate.md");
    let junit = opts.out.join("gate.xml");
    isph::output::write_atomic(&markdown, md.as_bytes())?;
    isph::output::write_atomic(&junit, report::junit(&rows).as_bytes())?;
    Ok(Outcome { rows, markdown, junit })
}
