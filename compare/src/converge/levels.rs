//! The levels of a study: each ISPH spacing and VOF cell as a scene and a run directory, run
//! here (`--jobs` ISPH levels at a time, then the live VOF levels one after another, each with
//! OpenFOAM's MPI), written as a job list (`--plan`), or read from finished directories
//! (`--gather`). A level is always read back from its directory, so a gathered study gives the
//! same tables as one run here.

use super::{isph_time_step, label, say, vof_max_dt, Level, Options};
use crate::jobs::{self, Mode};
use crate::vof::{VofMode, VofResult};
use crate::CompareError;
use isph::run::{apply_overrides, run_with, RunOptions};
use isph::Scene;
use std::path::{Path, PathBuf};

/// An ISPH level to run: its scene (spacing and step set by the rule) and directory.
struct IsphLevel {
    h_m: f64,
    dt_s: f64,
    scene: Scene,
    dir: PathBuf,
}

/// A VOF level: a committed reference, or a live run to make.
enum VofLevel {
    /// The reference, its cell [m] and the step cap the rule gives [s].
    Committed(VofResult, f64, f64),
    Live {
        h_m: f64,
        dt_s: f64,
        scene: Box<Scene>,
        dir: PathBuf,
    },
}

fn isph_plan(opts: &Options, runs: &Path, dx: f64) -> Result<IsphLevel, CompareError> {
    let mut scene = opts.scene.clone();
    scene.numerics.time_step = isph_time_step(&opts.scene, dx, opts.dt_rule);
    let dt_s = scene.numerics.time_step.reference_s();
    let scene = apply_overrides(
        scene,
        &RunOptions {
            dx_m: Some(dx),
            t_end_s: None,
            quiet: true,
        },
    )?;
    Ok(IsphLevel {
        h_m: dx,
        dt_s,
        scene,
        dir: runs.join("isph").join(label(dx)),
    })
}

/// The VOF level at cell size `cell`: a committed reference made at that cell and step cap if
/// there is one (and the mode allows), else a live interFoam run.
fn vof_plan(opts: &Options, runs: &Path, cell: f64) -> Result<VofLevel, CompareError> {
    let mut scene = opts.scene.clone();
    let max_dt = vof_max_dt(&scene, &opts.cells_m, cell, opts.dt_rule, opts.fine_vof_max_dt_s);
    if let (Some(v), Some(dt)) = (scene.vof.as_mut(), max_dt) {
        v.cell_m = cell;
        v.max_dt_s = dt;
    }
    let dt = max_dt.unwrap_or(f64::NAN);
    let committed = crate::vof::committed_at(&scene, &opts.data, cell)?;
    let use_committed = match opts.vof {
        VofMode::Committed => true,
        VofMode::Live => false,
        VofMode::Auto => committed.is_some() || openfoam_cases::locate().is_none(),
    };
    if !use_committed {
        return Ok(VofLevel::Live {
            h_m: cell,
            dt_s: dt,
            dir: runs.join("vof").join(label(cell)),
            scene: Box::new(scene),
        });
    }
    let r = committed.ok_or_else(|| {
        CompareError::Vof(format!(
            "no committed VOF result of {} at {} mm cells and max dt {dt} s (--dt-rule {}) in {} \
             (and interFoam {})",
            scene.name,
            cell * 1e3,
            opts.dt_rule.name(),
            opts.data.join("reference").join(&scene.name).display(),
            if openfoam_cases::locate().is_some() {
                "not asked for: --vof committed"
            } else {
                "not on PATH"
            }
        ))
    })?;
    Ok(VofLevel::Committed(r, cell, dt))
}

/// The ISPH level read from its finished directory.
fn isph_level(l: &IsphLevel) -> Result<Level, CompareError> {
    let s = jobs::finished_summary(&l.dir)?;
    Ok(Level {
        solver: "isph".into(),
        h_m: l.h_m,
        size: s["fluid_particles"].as_u64().unwrap_or(0) as usize,
        dt_s: l.dt_s,
        steps: s["steps"].as_u64().unwrap_or(0),
        wall_s: s["wall_time_s"].as_f64().unwrap_or(f64::NAN),
        source: "live".into(),
        dir: l.dir.clone(),
    })
}

fn vof_level(r: VofResult, h_m: f64, dt_s: f64) -> Level {
    Level {
        solver: "vof".into(),
        h_m,
        size: r.cells,
        dt_s,
        steps: r.time_steps,
        wall_s: r.execution_time_s,
        source: r.source.into(),
        dir: r.dir,
    }
}

/// The study's levels, ISPH at `dx` then VOF at `cells` (coarse to fine): run, or read with
/// `--gather` from the run directories under its directory. With `--plan`, the job list is
/// written (and the scene files under `<out>/scenes/`) and returned, with no levels.
pub fn levels(opts: &Options, dx: &[f64], cells: &[f64]) -> Result<(Vec<Level>, Vec<String>), CompareError> {
    let runs = match &opts.mode {
        Mode::Gather(dir) => dir.as_path(),
        _ => opts.out.as_path(),
    };
    let isph: Vec<IsphLevel> = dx.iter().map(|&h| isph_plan(opts, runs, h)).collect::<Result<_, _>>()?;
    let vof: Vec<VofLevel> = cells
        .iter()
        .map(|&c| vof_plan(opts, runs, c))
        .collect::<Result<_, _>>()?;
    match &opts.mode {
        Mode::Plan(file) => {
            let lines = plan(opts, &isph, &vof)?;
            jobs::write_plan(file, &lines)?;
            return Ok((Vec::new(), lines));
        }
        Mode::Gather(_) => {}
        Mode::Run => run(opts, &isph, &vof)?,
    }
    let mut levels: Vec<Level> = isph.iter().map(isph_level).collect::<Result<_, _>>()?;
    for v in vof {
        levels.push(match v {
            VofLevel::Committed(r, h_m, dt_s) => vof_level(r, h_m, dt_s),
            VofLevel::Live { h_m, dt_s, dir, .. } => vof_level(crate::vof::read_result(dir, "live")?, h_m, dt_s),
        });
    }
    Ok((levels, Vec::new()))
}

/// Runs the ISPH levels, `opts.jobs` at a time, then the live VOF levels in turn.
fn run(opts: &Options, isph: &[IsphLevel], vof: &[VofLevel]) -> Result<(), CompareError> {
    let quiet = opts.quiet || opts.jobs > 1;
    let results = jobs::run_all(isph.len(), opts.jobs, |k| {
        let l = &isph[k];
        say(opts, &format!("isph dx = {} mm, dt = {} ms", l.h_m * 1e3, l.dt_s * 1e3));
        run_with(l.scene.clone(), &l.dir, quiet).map(|_| ())
    });
    for r in results {
        r?;
    }
    for v in vof {
        if let VofLevel::Live { h_m, dt_s, scene, dir } = v {
            say(
                opts,
                &format!("interFoam cell = {} mm, max dt = {} ms", h_m * 1e3, dt_s * 1e3),
            );
            openfoam_cases::run::run(scene, dir, *h_m, opts.np).map_err(|e| CompareError::Vof(e.to_string()))?;
        }
    }
    Ok(())
}

/// The job list: one `isph run` per ISPH level, one `openfoam_cases run` per live VOF level,
/// each on a scene file written under `<out>/scenes/`.
fn plan(opts: &Options, isph: &[IsphLevel], vof: &[VofLevel]) -> Result<Vec<String>, CompareError> {
    let mut lines = Vec::new();
    for l in isph {
        let scene = opts.out.join("scenes").join(format!("isph_{}.toml", label(l.h_m)));
        jobs::write_scene(&l.scene, &scene)?;
        lines.push(format!(
            "{} run {} --out {} --quiet",
            jobs::isph_command(),
            jobs::shell_path(&scene),
            jobs::shell_path(&l.dir)
        ));
    }
    for v in vof {
        if let VofLevel::Live { h_m, scene, dir, .. } = v {
            let file = opts.out.join("scenes").join(format!("vof_{}.toml", label(*h_m)));
            jobs::write_scene(scene, &file)?;
            lines.push(format!(
                "{} run {} --out {} --cell {h_m} --np {}",
                jobs::openfoam_cases_command(),
                jobs::shell_path(&file),
                jobs::shell_path(dir),
                opts.np
            ));
        }
    }
    Ok(lines)
}
