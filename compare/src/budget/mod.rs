//! Model-form budget (`compare budget`, issue 18 item 5): how far each modelling choice moves
//! the answer, in each solver where the choice exists, at two or more resolutions. The base run
//! and one run per `--option`, each option alone, at every ISPH spacing (`--dx`) and every VOF
//! cell size (`--cell`); for each run the front's shift from the base run at the output times,
//! the RMS of its free surface's shift, and with `output.arrest` the runout's shift; beside them
//! the ISPH-VOF difference of the base runs, the thing the budget is to explain.
//!
//! An option is `<label>: <edit>; <edit> ...`, each edit `<field path>=<TOML value>` (set, or
//! add an optional field the scene leaves out) or `!<field path>` (remove an optional field or
//! table), the path as `--vary` takes it (`compare sensitivity`):
//!
//! - `cap law: fluid.rheology.regularisation={ kind = "cap", max_viscosity_pa_s = 2500.0 }`
//!   (both solvers: the VOF writes the scene's law as its table);
//! - `free-slip bed: walls[0].slip="free_slip"` (both: OpenFOAM's `slip`);
//! - `no LES: !turbulence`, `no shifting: !shifting`,
//!   `no density relaxation: numerics.pressure.density_relaxation=0.0` (ISPH only);
//! - `air x10: vof.air_density_kg_m3=10.0` (the VOF only: ISPH has no air).
//!
//! An option runs in ISPH if it edits anything but `vof`, and in the VOF if it edits `fluid`,
//! `phases`, `walls`, `gravity_m_s2` or `vof` (what `openfoam_cases` reads); elsewhere it has no
//! counterpart and its cells say so. Every option is parsed, applied and validated as a scene
//! file before anything runs: bad input names the option, the path and what is allowed.
//!
//! VOF runs are live (interFoam, one after another, `--np` processes each), except a base run
//! that `data/reference/<scene>/` holds at that cell size. Without interFoam (`--vof committed`,
//! or `auto` without it on PATH) the VOF column has the committed base runs only.
//!
//! `--plan FILE` writes every run's scene under `<out>/scenes/` and the job list (one
//! `isph run` / `openfoam_cases run` line a run, for GNU parallel or a SLURM array) and runs
//! nothing; `--gather DIR` builds the report from the finished runs under DIR (give the same
//! options, `--dx`, `--cell` and `--vof`), a run that did not finish a failed cell.
//!
//! Layout: `isph/dx<mm>/<label>/`, `vof/cell<mm>/<label>/` (labels made file-safe),
//! `budget.csv`, `budget.md`.

mod report;

use crate::front::read_front;
use crate::sensitivity::analysis::{surface_rms, RunResult};
use crate::sensitivity::vary;
use crate::vof::VofMode;
use crate::CompareError;
use isph::run::{apply_overrides, run_with, RunOptions};
use isph::Scene;
use std::path::{Path, PathBuf};

/// Options of `compare budget`.
#[derive(Debug, Clone)]
pub struct Options {
    pub scene: PathBuf,
    /// `--option` specs (module doc).
    pub options: Vec<String>,
    /// ISPH spacings [m]; empty: the scene's.
    pub dx_m: Vec<f64>,
    /// VOF cell sizes [m]; empty: the scene's vof.cell_m.
    pub cell_m: Vec<f64>,
    /// Overrides numerics.t_end_s of every run [s].
    pub t_end_s: Option<f64>,
    pub vof: VofMode,
    pub np: usize,
    /// Concurrent ISPH runs.
    pub jobs: usize,
    /// Output directory [default: runs/budget/<scene name>; with --gather, its directory].
    pub out: Option<PathBuf>,
    pub data: PathBuf,
    /// Run here, write the job list (`--plan`), or read finished runs (`--gather`).
    pub mode: crate::jobs::Mode,
    pub quiet: bool,
}

/// What `run` did: the report written, or the job list of a plan.
#[derive(Debug, Clone)]
pub enum Outcome {
    Report(report::Written),
    /// The job list's file and its lines.
    Plan(PathBuf, Vec<String>),
}

/// One edit of an option.
#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    Set(String, toml::Value),
    Remove(String),
}

impl Edit {
    fn path(&self) -> &str {
        match self {
            Edit::Set(p, _) | Edit::Remove(p) => p,
        }
    }
    fn root(&self) -> &str {
        let p = self.path();
        &p[..p.find(['.', '[']).unwrap_or(p.len())]
    }
}

/// A modelling choice: its label, its edits and the solvers it exists in.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOption {
    pub label: String,
    /// The edits as given.
    pub spec: String,
    pub edits: Vec<Edit>,
    pub isph: bool,
    pub vof: bool,
}

fn bad(msg: String) -> CompareError {
    CompareError::BadInput(msg)
}

/// The fields `openfoam_cases` reads from a scene (besides the end and output times).
const VOF_READS: [&str; 5] = ["fluid", "phases", "walls", "gravity_m_s2", "vof"];

/// Parses `<label>: <edit>; <edit>` (module doc).
pub fn parse_option(spec: &str) -> Result<ModelOption, CompareError> {
    let example = "e.g. --option 'free-slip bed: walls[0].slip=\"free_slip\"' or --option 'no LES: !turbulence'";
    let (label, rest) = spec.split_once(':').ok_or_else(|| {
        bad(format!(
            "--option `{spec}`: expected <label>: <edit>; <edit>, {example}"
        ))
    })?;
    let label = label.trim();
    if label.is_empty() || label == "base" {
        return Err(bad(format!(
            "--option `{spec}`: the label must be a name other than `base` (the base run), {example}"
        )));
    }
    let mut edits = Vec::new();
    for item in rest.split(';').map(str::trim).filter(|s| !s.is_empty()) {
        let edit = if let Some(path) = item.strip_prefix('!') {
            Edit::Remove(path.trim().to_string())
        } else {
            let (path, value) = item.split_once('=').ok_or_else(|| {
                bad(format!(
                    "--option {label}: `{item}` is neither <field path>=<TOML value> nor !<field path>, {example}"
                ))
            })?;
            let parsed: toml::Table = toml::from_str(&format!("v = {}", value.trim())).map_err(|e| {
                bad(format!(
                    "--option {label}: `{}` is not a TOML value (a number, \"string\", true/false or {{ table }}): {e}",
                    value.trim()
                ))
            })?;
            Edit::Set(path.trim().to_string(), parsed["v"].clone())
        };
        if edit.path().is_empty() {
            return Err(bad(format!("--option {label}: `{item}` has no field path")));
        }
        edits.push(edit);
    }
    if edits.is_empty() {
        return Err(bad(format!("--option {label}: no edit after `:`, {example}")));
    }
    let isph = edits.iter().any(|e| e.root() != "vof");
    let vof = edits.iter().any(|e| VOF_READS.contains(&e.root()));
    Ok(ModelOption {
        label: label.to_string(),
        spec: rest.trim().to_string(),
        edits,
        isph,
        vof,
    })
}

/// `path` split into its parent's path ("" for the scene itself) and its last key, which must
/// be a plain key (no index).
fn parent_and_key<'p>(path: &'p str, label: &str) -> Result<(&'p str, &'p str), CompareError> {
    let (parent, key) = match path.rfind('.') {
        Some(k) => (&path[..k], &path[k + 1..]),
        None => ("", path),
    };
    if key.is_empty() || key.contains(['[', ']']) {
        return Err(bad(format!(
            "--option {label}: `{path}` must end in a field name to add or remove (an array element is set by its index, not removed)"
        )));
    }
    Ok((parent, key))
}

fn table_at<'a>(
    root: &'a mut toml::Value,
    parent: &str,
    path: &str,
    label: &str,
) -> Result<&'a mut toml::Table, CompareError> {
    let flag = format!("--option {label}:");
    let here = if parent.is_empty() {
        root
    } else {
        vary::at_for(root, parent, &flag)?
    };
    match here {
        toml::Value::Table(t) => Ok(t),
        _ => Err(bad(format!(
            "--option {label}: `{parent}` is not a table, so `{path}` is no field"
        ))),
    }
}

/// The scene with the option's edits applied, read back and validated as a scene file.
pub fn apply(base: &Scene, option: &ModelOption) -> Result<Scene, CompareError> {
    let label = &option.label;
    let mut value = vary::scene_value(base)?;
    for edit in &option.edits {
        match edit {
            Edit::Set(path, v) => {
                match parent_and_key(path, label) {
                    // a field, set or added to its table
                    Ok((parent, key)) => {
                        table_at(&mut value, parent, path, label)?.insert(key.to_string(), v.clone());
                    }
                    // an array element, set by its index
                    Err(_) => *vary::at_for(&mut value, path, &format!("--option {label}:"))? = v.clone(),
                }
            }
            Edit::Remove(path) => {
                let (parent, key) = parent_and_key(path, label)?;
                let t = table_at(&mut value, parent, path, label)?;
                if t.remove(key).is_none() {
                    return Err(bad(format!(
                        "--option {label}: !{path}: the scene has no `{path}` to remove (it has: {})",
                        t.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
                    )));
                }
            }
        }
    }
    let text = toml::to_string(&value).map_err(|e| bad(format!("--option {label}: {e}")))?;
    Scene::from_toml_str(&text).map_err(|e| {
        bad(format!(
            "--option {label} ({}) makes the scene invalid: {e}",
            option.spec
        ))
    })
}

/// A label as a directory name: letters, digits, `-` and `_`; anything else becomes `_`.
pub fn dir_name(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn level_dir(prefix: &str, size_m: f64) -> String {
    format!("{prefix}{}mm", 1e3 * size_m)
}

/// One run of the study: a solver at a level, the base (None) or an option.
#[derive(Debug, Clone)]
pub struct Run {
    pub option: Option<usize>,
    pub level_m: f64,
    pub scene: Scene,
    pub dir: PathBuf,
    /// A committed VOF base run (not run here).
    pub committed: bool,
}

/// The study, checked: every scene built and validated, nothing run.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub base: Scene,
    pub options: Vec<ModelOption>,
    pub isph: Vec<Run>,
    pub vof: Vec<Run>,
    pub vof_live: bool,
    pub out: PathBuf,
}

fn positive(flag: &str, v: f64) -> Result<(), CompareError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(format!(
            "{flag} = {v} is not allowed: a finite number > 0 [m or s]"
        )))
    }
}

/// Builds and validates every run; runs and writes nothing.
pub fn prepare(opts: &Options) -> Result<Prepared, CompareError> {
    if opts.options.is_empty() {
        return Err(bad(
            "--option: give at least one, e.g. --option 'no shifting: !shifting'".into(),
        ));
    }
    if opts.jobs == 0 || opts.np == 0 {
        return Err(bad("--jobs and --np must be at least 1".into()));
    }
    for &v in opts.dx_m.iter() {
        positive("--dx", v)?;
    }
    for &v in opts.cell_m.iter() {
        positive("--cell", v)?;
    }
    if let Some(t) = opts.t_end_s {
        positive("--t-end", t)?;
    }
    let file = Scene::from_file(&opts.scene).map_err(|e| bad(e.to_string()))?;
    let base = apply_overrides(
        file,
        &RunOptions {
            t_end_s: opts.t_end_s,
            quiet: true,
            ..RunOptions::default()
        },
    )
    .map_err(|e| bad(e.to_string()))?;
    let mut options: Vec<ModelOption> = Vec::new();
    for spec in &opts.options {
        let o = parse_option(spec)?;
        if options.iter().any(|p| dir_name(&p.label) == dir_name(&o.label)) {
            return Err(bad(format!("--option {}: the label is given twice", o.label)));
        }
        options.push(o);
    }
    let out = match (&opts.out, &opts.mode) {
        (Some(o), _) => o.clone(),
        (None, crate::jobs::Mode::Gather(dir)) => dir.clone(),
        (None, _) => PathBuf::from("runs/budget").join(&base.name),
    };
    let at_dx = |scene: &Scene, dx: Option<f64>| -> Result<Scene, CompareError> {
        apply_overrides(
            scene.clone(),
            &RunOptions {
                dx_m: dx,
                quiet: true,
                ..RunOptions::default()
            },
        )
        .map_err(|e| bad(e.to_string()))
    };
    let variants: Vec<Scene> = options.iter().map(|o| apply(&base, o)).collect::<Result<_, _>>()?;
    let dxs = if opts.dx_m.is_empty() {
        vec![base.numerics.dx_m]
    } else {
        opts.dx_m.clone()
    };
    let mut isph = Vec::new();
    for &dx in &dxs {
        let dir = out.join("isph").join(level_dir("dx", dx));
        isph.push(Run {
            option: None,
            level_m: dx,
            scene: at_dx(&base, Some(dx))?,
            dir: dir.join("base"),
            committed: false,
        });
        for (k, o) in options.iter().enumerate().filter(|(_, o)| o.isph) {
            isph.push(Run {
                option: Some(k),
                level_m: dx,
                scene: at_dx(&variants[k], Some(dx))?,
                dir: dir.join(dir_name(&o.label)),
                committed: false,
            });
        }
    }
    let vof_live = match opts.vof {
        VofMode::Live => true,
        VofMode::Committed => false,
        VofMode::Auto => openfoam_cases::locate().is_some(),
    };
    let mut vof = Vec::new();
    if let Some(v) = &base.vof {
        let cells = if opts.cell_m.is_empty() {
            vec![v.cell_m]
        } else {
            opts.cell_m.clone()
        };
        for &cell in &cells {
            let dir = out.join("vof").join(level_dir("cell", cell));
            match crate::vof::committed_at(&base, &opts.data, cell)? {
                Some(r) => vof.push(Run {
                    option: None,
                    level_m: cell,
                    scene: base.clone(),
                    dir: r.dir,
                    committed: true,
                }),
                None if vof_live => vof.push(Run {
                    option: None,
                    level_m: cell,
                    scene: base.clone(),
                    dir: dir.join("base"),
                    committed: false,
                }),
                None => {}
            }
            if vof_live {
                for (k, o) in options.iter().enumerate().filter(|(_, o)| o.vof) {
                    vof.push(Run {
                        option: Some(k),
                        level_m: cell,
                        scene: variants[k].clone(),
                        dir: dir.join(dir_name(&o.label)),
                        committed: false,
                    });
                }
            }
        }
    } else if opts.vof == VofMode::Live {
        return Err(bad(format!("--vof live: scene {} has no [vof] table", base.name)));
    }
    Ok(Prepared {
        base,
        options,
        isph,
        vof,
        vof_live,
        out,
    })
}

fn say(quiet: bool, msg: &str) {
    if !quiet {
        eprintln!("[budget] {msg}");
    }
}

/// Runs the study (or writes its job list, or reads its finished runs) and writes `budget.csv`
/// and `budget.md`.
pub fn run(opts: &Options) -> Result<Outcome, CompareError> {
    let p = prepare(opts)?;
    match &opts.mode {
        crate::jobs::Mode::Plan(file) => return plan(opts, &p, file),
        // a run that did not finish is a failed cell, with the reason `RunResult::read` gives
        crate::jobs::Mode::Gather(_) => return report::write(opts, &p, &analyse(&p, &[])).map(Outcome::Report),
        crate::jobs::Mode::Run => {}
    }
    let label = |r: &Run| r.option.map_or("base".to_string(), |k| p.options[k].label.clone());
    say(
        opts.quiet,
        &format!("{} ISPH runs, {} at a time", p.isph.len(), opts.jobs),
    );
    let quiet = opts.quiet || opts.jobs > 1;
    let results = crate::jobs::run_all(p.isph.len(), opts.jobs, |k| {
        let r = &p.isph[k];
        say(opts.quiet, &format!("isph {} at dx = {} mm", label(r), 1e3 * r.level_m));
        run_with(r.scene.clone(), &r.dir, quiet).map(|_| ())
    });
    // a run that fails (an option the solver cannot run stably) is a result of the budget, not
    // the end of it: its cells say so
    let mut failed: Vec<(PathBuf, String)> = Vec::new();
    for (r, res) in p.isph.iter().zip(results) {
        if let Err(e) = res {
            say(opts.quiet, &format!("isph {} failed: {e}", label(r)));
            failed.push((r.dir.clone(), e.to_string()));
        }
    }
    for r in p.vof.iter().filter(|r| !r.committed) {
        say(opts.quiet, &format!("interFoam {} at {} mm", label(r), 1e3 * r.level_m));
        if let Err(e) = openfoam_cases::run::run(&r.scene, &r.dir, r.level_m, opts.np) {
            say(opts.quiet, &format!("interFoam {} failed: {e}", label(r)));
            failed.push((r.dir.clone(), e.to_string()));
        }
    }
    let cells = analyse(&p, &failed);
    report::write(opts, &p, &cells).map(Outcome::Report)
}

/// Writes every run's scene file under `<out>/scenes/` and the job list, one command a line
/// (the VOF runs' scenes carry their level as vof.cell_m); runs nothing.
fn plan(opts: &Options, p: &Prepared, file: &Path) -> Result<Outcome, CompareError> {
    let mut lines = Vec::new();
    for (solver, runs) in [("isph", &p.isph), ("vof", &p.vof)] {
        for r in runs.iter().filter(|r| !r.committed) {
            let label = r.option.map_or("base".to_string(), |k| dir_name(&p.options[k].label));
            let prefix = if solver == "isph" { "dx" } else { "cell" };
            let path = p
                .out
                .join("scenes")
                .join(format!("{solver}_{}_{label}.toml", level_dir(prefix, r.level_m)));
            let mut scene = r.scene.clone();
            if let (Some(v), "vof") = (scene.vof.as_mut(), solver) {
                v.cell_m = r.level_m;
            }
            crate::jobs::write_scene(&scene, &path)?;
            lines.push(if solver == "isph" {
                format!(
                    "{} run {} --out {} --quiet",
                    crate::jobs::isph_command(),
                    crate::jobs::shell_path(&path),
                    crate::jobs::shell_path(&r.dir)
                )
            } else {
                format!(
                    "{} run {} --out {} --np {}",
                    crate::jobs::openfoam_cases_command(),
                    crate::jobs::shell_path(&path),
                    crate::jobs::shell_path(&r.dir),
                    opts.np
                )
            });
        }
    }
    crate::jobs::write_plan(file, &lines)?;
    Ok(Outcome::Plan(file.to_path_buf(), lines))
}

/// What one (solver, level, option) cell of the budget holds: the shifts from the base run at
/// the same solver and level.
#[derive(Debug, Clone)]
pub struct Cell {
    pub solver: &'static str,
    pub level_m: f64,
    /// None: the base run.
    pub option: Option<usize>,
    /// Front [m] at each study time.
    pub front_m: Vec<Option<f64>>,
    /// Front minus the base run's [m] at each study time (None for the base).
    pub front_shift_m: Vec<Option<f64>>,
    /// RMS of the free surface minus the base run's [m] at each study time.
    pub surface_shift_m: Vec<Option<f64>>,
    pub runout_m: Option<f64>,
    pub runout_shift_m: Option<f64>,
    /// Why the run (or its base run) has no result.
    pub failed: Option<String>,
}

impl Cell {
    fn failed(solver: &'static str, r: &Run, why: String) -> Cell {
        Cell {
            solver,
            level_m: r.level_m,
            option: r.option,
            front_m: Vec::new(),
            front_shift_m: Vec::new(),
            surface_shift_m: Vec::new(),
            runout_m: None,
            runout_shift_m: None,
            failed: Some(why),
        }
    }
}

fn analyse(p: &Prepared, failed: &[(PathBuf, String)]) -> Vec<Cell> {
    let times = crate::sensitivity::times(&p.base);
    let mut cells = Vec::new();
    for (solver, runs) in [("isph", &p.isph), ("vof", &p.vof)] {
        let read: Vec<Result<RunResult, String>> = runs
            .iter()
            .map(|r| {
                if let Some((_, why)) = failed.iter().find(|(d, _)| d == &r.dir) {
                    return Err(why.clone());
                }
                let res = if solver == "isph" {
                    RunResult::read(&r.dir, Some(&r.scene))
                } else {
                    // a VOF run has no arrest detection of its own: its front is its front.csv
                    read_front(&r.dir).map(|front| RunResult {
                        dir: r.dir.clone(),
                        front,
                        runout_m: None,
                        arrest_time_s: None,
                    })
                };
                res.map_err(|e| e.to_string())
            })
            .collect();
        for (k, r) in runs.iter().enumerate() {
            let Some(b) = runs.iter().position(|x| x.option.is_none() && x.level_m == r.level_m) else {
                continue;
            };
            let (this, base) = match (&read[k], &read[b]) {
                (Ok(t), Ok(b)) => (t, b),
                (Err(e), _) => {
                    cells.push(Cell::failed(solver, r, e.clone()));
                    continue;
                }
                (_, Err(e)) => {
                    cells.push(Cell::failed(solver, r, format!("the base run failed: {e}")));
                    continue;
                }
            };
            let front_m: Vec<Option<f64>> = times.iter().map(|&t| this.front_at(t)).collect();
            let is_base = r.option.is_none();
            let front_shift_m = times
                .iter()
                .zip(&front_m)
                .map(|(&t, f)| match (f, base.front_at(t)) {
                    (Some(f), Some(b)) if !is_base => Some(f - b),
                    _ => None,
                })
                .collect();
            let surface_shift_m = times
                .iter()
                .map(|&t| {
                    if is_base {
                        None
                    } else {
                        surface_rms(&this.dir, &base.dir, t)
                    }
                })
                .collect();
            let runout_shift_m = match (this.runout_m, base.runout_m) {
                (Some(a), Some(b)) if !is_base => Some(a - b),
                _ => None,
            };
            cells.push(Cell {
                solver,
                level_m: r.level_m,
                option: r.option,
                front_m,
                front_shift_m,
                surface_shift_m,
                runout_m: this.runout_m,
                runout_shift_m,
                failed: None,
            });
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mud() -> Scene {
        crate::testdata::scene("dambreak_mud")
    }

    #[test]
    fn options_parse_into_edits_and_know_their_solvers() {
        let o = parse_option("free-slip bed: walls[0].slip=\"free_slip\"").unwrap();
        assert_eq!(o.label, "free-slip bed");
        assert_eq!(
            o.edits,
            [Edit::Set(
                "walls[0].slip".into(),
                toml::Value::String("free_slip".into())
            )]
        );
        assert!(o.isph && o.vof);
        let o = parse_option("no LES: !turbulence").unwrap();
        assert_eq!(o.edits, [Edit::Remove("turbulence".into())]);
        assert!(o.isph && !o.vof);
        let o = parse_option("air x10: vof.air_density_kg_m3=10.0").unwrap();
        assert!(!o.isph && o.vof);
        let o = parse_option(
            "cap: fluid.rheology.regularisation={ kind = \"cap\", max_viscosity_pa_s = 2500.0 }; !shifting",
        )
        .unwrap();
        assert_eq!(o.edits.len(), 2);
        for (spec, says) in [
            ("no label here", "expected <label>: <edit>"),
            (": !shifting", "a name other than `base`"),
            ("base: !shifting", "a name other than `base`"),
            ("x:", "no edit after"),
            ("x: shifting", "neither <field path>=<TOML value>"),
            ("x: fluid.density_kg_m3=abc", "not a TOML value"),
            ("x: !", "no field path"),
        ] {
            let e = parse_option(spec).unwrap_err().to_string();
            assert!(e.contains(says), "{spec}: {e}");
        }
    }

    #[test]
    fn edits_apply_as_a_scene_file_and_bad_ones_are_named() {
        let base = mud();
        let s = apply(&base, &parse_option("a: !shifting; !turbulence").unwrap()).unwrap();
        assert!(s.shifting.is_none() && s.turbulence.is_none() && base.shifting.is_some());
        let s = apply(&base, &parse_option("b: walls[0].slip=\"free_slip\"").unwrap()).unwrap();
        assert_eq!(s.walls[0].slip, isph::boundary::WallSlip::FreeSlip);
        let s = apply(
            &base,
            &parse_option("c: numerics.pressure.density_relaxation=0.0").unwrap(),
        )
        .unwrap();
        assert_eq!(s.numerics.pressure.density_relaxation, 0.0);
        let s = apply(&base, &parse_option("d: vof.air_density_kg_m3=10.0").unwrap()).unwrap();
        assert_eq!(s.vof.unwrap().air_density_kg_m3, 10.0);
        for (spec, says) in [
            ("e: !shiftin", "no `shiftin` to remove"),
            ("f: walls[0].slip=\"sticky\"", "makes the scene invalid"),
            ("g: fluid.rheology.yeld=1.0", "makes the scene invalid"),
            ("h: flud.density_kg_m3=1.0", "flud"),
            ("i: !walls[0]", "must end in a field name"),
        ] {
            let e = apply(&base, &parse_option(spec).unwrap()).unwrap_err().to_string();
            assert!(e.contains(says) && e.contains(&spec[..1]), "{spec}: {e}");
        }
    }
}
