//! Parameter sensitivity (`compare sensitivity`, issue 21): a scene run with numeric fields
//! scaled (`vary`: by their path in the scene file, checked as the scene file is), the base run
//! (every factor 1) and one run per factor, each parameter varied alone; the elasticities of the
//! front at each output time, of the runout (with `output.arrest`) and the free-surface shift
//! against the base run (`analysis`), written as `sensitivity.csv`; the tornado figure and
//! `sensitivity.md` with the ISPH-VOF difference put in terms of the parameters (`report`).
//!
//! Every variant is built and validated before any run starts: bad input is an error naming
//! the path, the value and what is allowed (`CompareError::BadInput`, exit code 2), and
//! nothing is run or written.
//!
//! VOF: with `--vof live` (or `auto` with interFoam on PATH) every variant runs interFoam too,
//! one after another (each with OpenFOAM's own MPI, `--np`), after the ISPH runs. With
//! `committed` (the default: a live interFoam run of the mud dam break takes about 5 minutes at
//! 2.5 mm) only the committed base reference exists, so the VOF is compared with the ISPH base
//! run and has no variations.
//!
//! Layout of the output directory: `isph/<label>/` and `vof/<label>/` the runs (`base`,
//! `<path>_x<factor>`), `scenes/<label>.toml` the scenes of a plan, `sensitivity.csv`,
//! `sensitivity.md`, `tornado.png`/`.svg`.

pub mod analysis;
mod report;
pub mod vary;

use crate::jobs::{self, Mode};
use crate::vof::VofMode;
use crate::CompareError;
use analysis::{parameter_rows, Row, RunResult};
use isph::run::{apply_overrides, run_with, RunOptions};
use isph::Scene;
use std::path::{Path, PathBuf};

/// Options of `compare sensitivity`.
#[derive(Debug, Clone)]
pub struct Options {
    /// The scene file.
    pub scene: PathBuf,
    /// `--vary` specs, `path=f1,f2`.
    pub vary: Vec<String>,
    /// Overrides numerics.dx_m of every run [m].
    pub dx_m: Option<f64>,
    /// Overrides numerics.t_end_s of every run [s].
    pub t_end_s: Option<f64>,
    pub vof: VofMode,
    pub np: usize,
    /// Concurrent ISPH runs.
    pub jobs: usize,
    /// Output directory [default: runs/sensitivity/<scene name>; with --gather, its directory].
    pub out: Option<PathBuf>,
    pub data: PathBuf,
    pub mode: Mode,
    pub quiet: bool,
}

/// One run of the study: the base, or one parameter at one factor.
#[derive(Debug, Clone)]
pub struct Variant {
    /// None for the base run.
    pub parameter: Option<String>,
    pub factor: f64,
    /// The parameter's scaled value (NaN for the base).
    pub value: f64,
    pub label: String,
    pub scene: Scene,
}

/// The study, checked: every scene built and validated, nothing run.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub base: Scene,
    /// The parameters with their base values and factors.
    pub parameters: Vec<(vary::Vary, f64)>,
    /// The base run first, then each parameter's factors in order.
    pub variants: Vec<Variant>,
    /// VOF variations run live.
    pub vof_live: bool,
    pub out: PathBuf,
}

/// What the study produced.
#[derive(Debug, Clone)]
pub struct Study {
    pub rows: Vec<Row>,
    pub csv: Option<PathBuf>,
    pub report: Option<PathBuf>,
    pub figures: Vec<PathBuf>,
    /// The job list of a plan (one command a line).
    pub plan: Vec<String>,
}

fn say(quiet: bool, msg: &str) {
    if !quiet {
        eprintln!("[sensitivity] {msg}");
    }
}

fn bad(msg: String) -> CompareError {
    CompareError::BadInput(msg)
}

/// Builds and validates every variant; runs and writes nothing.
pub fn prepare(opts: &Options) -> Result<Prepared, CompareError> {
    if opts.vary.is_empty() {
        return Err(bad(
            "--vary: give at least one, e.g. --vary fluid.rheology.yield_stress_pa=0.8,1.25".into(),
        ));
    }
    if opts.jobs == 0 {
        return Err(bad("--jobs = 0 is not allowed: give at least 1".into()));
    }
    let file = Scene::from_file(&opts.scene).map_err(|e| bad(e.to_string()))?;
    let overrides = RunOptions {
        dx_m: opts.dx_m,
        t_end_s: opts.t_end_s,
        quiet: true,
    };
    for (flag, v) in [("--dx", opts.dx_m), ("--t-end", opts.t_end_s)] {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(bad(format!("{flag} = {v} is not allowed: a finite number > 0")));
        }
    }
    let base = apply_overrides(file, &overrides).map_err(|e| bad(e.to_string()))?;
    let value = vary::scene_value(&base)?;
    let mut parameters = Vec::new();
    let mut variants = vec![Variant {
        parameter: None,
        factor: 1.0,
        value: f64::NAN,
        label: "base".into(),
        scene: base.clone(),
    }];
    for spec in &opts.vary {
        let v = vary::parse(spec)?;
        if parameters.iter().any(|(p, _): &(vary::Vary, f64)| p.path == v.path) {
            return Err(bad(format!(
                "--vary {}: the path is given twice; give its factors once",
                v.path
            )));
        }
        let base_value = vary::value_at(&value, &v.path)?;
        for &f in &v.factors {
            let (scene, scaled) = vary::scaled(&value, &v.path, f)?;
            variants.push(Variant {
                parameter: Some(v.path.clone()),
                factor: f,
                value: scaled,
                label: format!("{}_x{f}", v.path),
                scene,
            });
        }
        parameters.push((v, base_value));
    }
    let vof_live = match opts.vof {
        VofMode::Live => true,
        VofMode::Committed => false,
        VofMode::Auto => openfoam_cases::locate().is_some(),
    };
    if vof_live && base.vof.is_none() {
        return Err(bad(format!("--vof live: scene {} has no [vof] table", base.name)));
    }
    let out = match (&opts.out, &opts.mode) {
        (Some(o), _) => o.clone(),
        (None, Mode::Gather(dir)) => dir.clone(),
        (None, _) => PathBuf::from("runs/sensitivity").join(&base.name),
    };
    Ok(Prepared {
        base,
        parameters,
        variants,
        vof_live,
        out,
    })
}

/// Runs (or plans, or gathers) the study; writes `sensitivity.csv`, `sensitivity.md` and the
/// tornado figure unless it only plans.
pub fn run(opts: &Options) -> Result<Study, CompareError> {
    let p = prepare(opts)?;
    let runs = match &opts.mode {
        Mode::Plan(file) => return plan(opts, &p, file),
        Mode::Gather(dir) => dir.clone(),
        Mode::Run => {
            run_isph(opts, &p)?;
            if p.vof_live {
                run_vof(opts, &p)?;
            }
            p.out.clone()
        }
    };
    analyse(opts, &p, &runs)
}

/// The ISPH runs, `opts.jobs` at a time.
fn run_isph(opts: &Options, p: &Prepared) -> Result<(), CompareError> {
    let quiet = opts.quiet || opts.jobs > 1;
    say(
        opts.quiet,
        &format!("{} ISPH runs, {} at a time", p.variants.len(), opts.jobs),
    );
    let results = jobs::run_all(p.variants.len(), opts.jobs, |k| {
        let v = &p.variants[k];
        say(opts.quiet, &format!("isph {}", v.label));
        run_with(v.scene.clone(), &p.out.join("isph").join(&v.label), quiet).map(|_| ())
    });
    for (v, r) in p.variants.iter().zip(results) {
        r.map_err(|e| CompareError::Read {
            path: p.out.join("isph").join(&v.label).display().to_string(),
            message: format!("the isph run {} failed: {e}", v.label),
        })?;
    }
    Ok(())
}

/// The VOF runs, one after another.
fn run_vof(opts: &Options, p: &Prepared) -> Result<(), CompareError> {
    for v in &p.variants {
        let cell = v.scene.vof.as_ref().map_or(f64::NAN, |x| x.cell_m);
        say(opts.quiet, &format!("interFoam {} at {} mm", v.label, cell * 1e3));
        openfoam_cases::run::run(&v.scene, &p.out.join("vof").join(&v.label), cell, opts.np)
            .map_err(|e| CompareError::Vof(format!("{}: {e}", v.label)))?;
    }
    Ok(())
}

/// Writes the scene files and the job list; runs nothing.
fn plan(opts: &Options, p: &Prepared, file: &Path) -> Result<Study, CompareError> {
    let mut lines = Vec::new();
    for v in &p.variants {
        let scene = p.out.join("scenes").join(format!("{}.toml", v.label));
        jobs::write_scene(&v.scene, &scene)?;
        lines.push(format!(
            "{} run {} --out {} --quiet",
            jobs::isph_command(),
            jobs::shell_path(&scene),
            jobs::shell_path(&p.out.join("isph").join(&v.label))
        ));
    }
    if p.vof_live {
        for v in &p.variants {
            lines.push(format!(
                "{} run {} --out {} --np {}",
                jobs::openfoam_cases_command(),
                jobs::shell_path(&p.out.join("scenes").join(format!("{}.toml", v.label))),
                jobs::shell_path(&p.out.join("vof").join(&v.label)),
                opts.np
            ));
        }
    }
    jobs::write_plan(file, &lines)?;
    Ok(Study {
        rows: Vec::new(),
        csv: None,
        report: None,
        figures: Vec::new(),
        plan: lines,
    })
}

/// The output times of the study: the scene's after 0 (where a VOF reference has its
/// surfaces too), or its end time if it has none (a run shortened by --t-end).
pub fn times(scene: &Scene) -> Vec<f64> {
    let t: Vec<f64> = scene.output.times_s.iter().copied().filter(|&t| t > 0.0).collect();
    if t.is_empty() {
        vec![scene.numerics.t_end_s]
    } else {
        t
    }
}

/// Reads the runs under `runs` and writes the table, the figure and the report into the study's
/// output directory.
fn analyse(opts: &Options, p: &Prepared, runs: &Path) -> Result<Study, CompareError> {
    let read = |solver: &str| -> Result<Vec<RunResult>, CompareError> {
        p.variants
            .iter()
            .map(|v| {
                RunResult::read(
                    &runs.join(solver).join(&v.label),
                    (solver == "isph").then_some(&v.scene),
                )
            })
            .collect()
    };
    let isph = read("isph")?;
    let vof = if p.vof_live { Some(read("vof")?) } else { None };
    let times = times(&p.base);
    let runout = p.base.output.arrest.is_some();
    let mut rows = Vec::new();
    for (v, _) in &p.parameters {
        let pick = |all: &[RunResult]| -> Vec<usize> {
            (0..all.len())
                .filter(|&k| p.variants[k].parameter.as_deref() == Some(v.path.as_str()))
                .collect()
        };
        let ks = pick(&isph);
        let of_isph: Vec<&RunResult> = ks.iter().map(|&k| &isph[k]).collect();
        rows.extend(parameter_rows(
            &v.path, &v.factors, &isph[0], &of_isph, &times, false, runout,
        ));
        if let Some(vof) = &vof {
            let of_vof: Vec<&RunResult> = ks.iter().map(|&k| &vof[k]).collect();
            rows.extend(parameter_rows(
                &v.path, &v.factors, &vof[0], &of_vof, &times, true, false,
            ));
        }
    }
    std::fs::create_dir_all(&p.out).map_err(|e| CompareError::Read {
        path: p.out.display().to_string(),
        message: e.to_string(),
    })?;
    let csv = p.out.join("sensitivity.csv");
    report::write_csv(&rows, &csv)?;
    let reference = report::vof_reference(opts, p, runs, &isph[0], &times);
    let figures = report::tornado(p, &rows, &times)?;
    let shear = report::shear_rates(&isph[0].dir, &times);
    let md = report::markdown(opts, p, &rows, &times, &reference, &shear, &figures);
    let path = p.out.join("sensitivity.md");
    isph::output::write_atomic(&path, md.as_bytes())?;
    Ok(Study {
        rows,
        csv: Some(csv),
        report: Some(path),
        figures,
        plan: Vec::new(),
    })
}
