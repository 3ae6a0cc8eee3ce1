//! Runs a generated case through OpenFOAM's utilities and extracts the isph-format results.
//!
//! Sequence: blockMesh (on a staircase bed then topoSet, subsetMesh and 0.orig copied to 0),
//! checkMesh, then the solver (interFoam, or multiphaseInterFoam for several liquids) serial or
//! as decomposePar, `mpirun -np N <solver> -parallel` and reconstructPar. Every utility writes
//! `log.<utility>` in the case; a utility that fails (non-zero exit or a FOAM FATAL message)
//! stops the run with the failing log lines quoted. The solver's progress is printed to stderr every 10 s.

use crate::case::{write_case, CaseInfo};
use crate::loads;
use crate::sample;
use crate::CaseError;
use isph::output;
use isph::scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// `summary.json` of a VOF run.
#[derive(Debug, Serialize)]
pub struct VofSummary {
    pub scene: String,
    pub solver: String,
    pub openfoam_version: String,
    pub cells: usize,
    pub cell_m: f64,
    pub processes: usize,
    pub time_steps: usize,
    pub end_time_s: f64,
    /// The solver's own ExecutionTime (CPU s of the master process).
    pub execution_time_s: f64,
    /// Wall time of the whole run, meshing and sampling included [s].
    pub wall_time_s: f64,
    /// Each liquid's viscosity model as written (`CaseInfo::viscosity_model`).
    pub viscosity_model: String,
    /// Kinematic viscosity at rest of the non-Newtonian liquids as written [m^2/s]
    /// (`CaseInfo::nu0_m2_s`).
    pub nu0_m2_s: Option<f64>,
    /// Volume of each liquid at the first written time [m^2 per m of span]; on a staircase bed
    /// it differs from the scene's regions by up to half a cell per column along the bed.
    pub initial_volumes_m2: std::collections::BTreeMap<String, f64>,
    pub final_front_m: f64,
    /// With `output.arrest`: runout and arrest time of the sampled front, by the rule ISPH
    /// uses (`isph::arrest::detect`) [m], [s]; None if it did not stop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runout_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arrest_time_s: Option<f64>,
    pub status: String,
}

/// Environment the Debian package needs: its project directory, and mpirun as root.
fn command(program: &str) -> Command {
    let mut c = Command::new(program);
    c.env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none");
    c
}

/// Runs `program args` in `case`, writing `log.<name>`; on failure quotes the log.
pub fn utility(
    case: &Path,
    name: &str,
    program: &str,
    args: &[&str],
    progress: Option<f64>,
) -> Result<String, CaseError> {
    let log_path = case.join(format!("log.{name}"));
    let log = std::fs::File::create(&log_path).map_err(|e| CaseError::io(&log_path, e))?;
    let err = log.try_clone().map_err(|e| CaseError::io(&log_path, e))?;
    let mut child = command(program)
        .args(args)
        .current_dir(case)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(err)
        .spawn()
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                CaseError::Missing(program.to_string())
            } else {
                CaseError::io(Path::new(program), e)
            }
        })?;
    let start = Instant::now();
    let mut next = Duration::from_secs(10);
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| CaseError::io(Path::new(program), e))? {
            break s;
        }
        std::thread::sleep(Duration::from_millis(200));
        if let Some(t_end) = progress {
            if start.elapsed() >= next {
                next += Duration::from_secs(10);
                let text = std::fs::read_to_string(&log_path).unwrap_or_default();
                if let Some(t) = last_time(&text) {
                    eprintln!(
                        "{name}: t = {t:.4} of {t_end} s ({:.0} %), {:.0} s elapsed",
                        100.0 * t / t_end,
                        start.elapsed().as_secs_f64()
                    );
                }
            }
        }
    };
    let text = std::fs::read_to_string(&log_path).map_err(|e| CaseError::io(&log_path, e))?;
    if !status.success() || text.contains("FOAM FATAL") {
        let lines: Vec<&str> = text.lines().collect();
        let from = lines
            .iter()
            .position(|l| l.contains("FOAM FATAL"))
            .unwrap_or(lines.len().saturating_sub(20));
        let quoted: Vec<&str> = lines[from..].iter().take(25).copied().collect();
        return Err(CaseError::Failed {
            utility: name.to_string(),
            log: log_path,
            lines: quoted.join("\n"),
        });
    }
    Ok(text)
}

/// Meshes a written case: blockMesh; on a staircase bed topoSet and subsetMesh (the cells below
/// the bed go, their faces join `walls`); for wall forces topoSet and createPatch (`walls` split
/// into one patch per wall segment, each checked against the layout's face count); the fields
/// moved from 0.orig to 0; then checkMesh, which must say "Mesh OK.". Returns checkMesh's log.
pub fn mesh(case: &Path, info: &CaseInfo) -> Result<String, CaseError> {
    utility(case, "blockMesh", "blockMesh", &[], None)?;
    if !info.layout.flat_bed() {
        utility(case, "topoSet", "topoSet", &[], None)?;
        utility(
            case,
            "subsetMesh",
            "subsetMesh",
            &["kept", "-patch", "walls", "-overwrite"],
            None,
        )?;
    }
    if let Some(plan) = info.loads.as_ref().filter(|l| l.splits_walls()) {
        // one patch per wall segment, for its forces (loads/mod.rs)
        utility(
            case,
            "topoSet.walls",
            "topoSet",
            &["-dict", "system/topoSetDict.walls"],
            None,
        )?;
        utility(case, "createPatch", "createPatch", &["-overwrite"], None)?;
        let path = case.join("constant/polyMesh/boundary");
        let boundary = std::fs::read_to_string(&path).map_err(|e| CaseError::io(&path, e))?;
        crate::loads::check_boundary(plan, &boundary).map_err(|why| CaseError::Failed {
            utility: "createPatch".into(),
            log: case.join("log.createPatch"),
            lines: why,
        })?;
    }
    if case.join("0.orig").is_dir() {
        copy_dir(&case.join("0.orig"), &case.join("0"))?;
    }
    let check = utility(case, "checkMesh", "checkMesh", &[], None)?;
    if !check.contains("Mesh OK.") {
        return Err(CaseError::Failed {
            utility: "checkMesh".into(),
            log: case.join("log.checkMesh"),
            lines: check
                .lines()
                .filter(|l| l.contains("***"))
                .collect::<Vec<_>>()
                .join("\n"),
        });
    }
    Ok(check)
}

/// Copies the files of directory `from` into `to` (created).
fn copy_dir(from: &Path, to: &Path) -> Result<(), CaseError> {
    std::fs::create_dir_all(to).map_err(|e| CaseError::io(to, e))?;
    for e in std::fs::read_dir(from).map_err(|e| CaseError::io(from, e))? {
        let e = e.map_err(|e| CaseError::io(from, e))?;
        std::fs::copy(e.path(), to.join(e.file_name())).map_err(|err| CaseError::io(&e.path(), err))?;
    }
    Ok(())
}

/// The number after the last `key` in a solver log (NaN if none), e.g. `ExecutionTime = `.
fn last_number(log: &str, key: &str) -> f64 {
    log.lines()
        .rev()
        .find_map(|l| {
            l.split(key)
                .nth(1)
                .and_then(|r| r.split_whitespace().next())
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(f64::NAN)
}

fn last_time(log: &str) -> Option<f64> {
    log.lines()
        .rev()
        .find_map(|l| l.strip_prefix("Time = ").and_then(|t| t.trim().parse().ok()))
}

/// Writes the case into `<out>/case`, runs it and samples it into `out`.
pub fn run(scene: &Scene, out: &Path, cell: f64, np: usize) -> Result<VofSummary, CaseError> {
    let start = Instant::now();
    let case = out.join("case");
    if case.exists() {
        std::fs::remove_dir_all(&case).map_err(|e| CaseError::io(&case, e))?;
    }
    for e in std::fs::read_dir(out).into_iter().flatten().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if name == "surface" || name.starts_with("surface_") {
            // isolines of an earlier run at other times would be taken for this one's
            std::fs::remove_dir_all(e.path()).map_err(|err| CaseError::io(&e.path(), err))?;
        }
    }
    for stale in ["phases.csv", "gauges.csv", "pressure_probes.csv", "wall_forces.csv"] {
        // written only for some scenes: one left by an earlier run would pass for this one's
        let p = out.join(stale);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| CaseError::io(&p, e))?;
        }
    }
    let info = write_case(scene, cell, &case, np)?;
    let t_end = scene.numerics.t_end_s;
    mesh(&case, &info)?;
    let solver = info.solver.as_str();
    let n = np.to_string();
    let solve = |name: &str| {
        if np > 1 {
            utility(&case, name, "mpirun", &["-np", &n, solver, "-parallel"], Some(t_end))
        } else {
            utility(&case, name, solver, &[], Some(t_end))
        }
    };
    if np > 1 {
        utility(&case, "decomposePar", "decomposePar", &[], None)?;
    }
    // a start phase at its own largest step, then the rest of the run restarted from its end
    // (log.<solver>.start, log.<solver>); the summary counts the steps and CPU time of both
    let mut logs = Vec::new();
    if let Some((_, rest)) = &info.start_phase {
        logs.push(solve(&format!("{solver}.start"))?);
        let path = case.join("system/controlDict");
        isph::output::write_atomic(&path, rest.as_bytes())
            .map_err(|e| CaseError::Write(format!("{}: {e}", path.display())))?;
    }
    logs.push(solve(solver)?);
    if np > 1 {
        utility(&case, "reconstructPar", "reconstructPar", &[], None)?;
    }
    let summary = extract(scene, &case, &info, out, &logs, np, Some(start))?;
    Ok(summary)
}

/// Samples a finished case into `out`, as `run` does after its solver: a case `write` made for
/// the same scene, cell and process count and run elsewhere (by hand, under SLURM), with its
/// times reconstructed and its logs as `run` names them (`log.<solver>`, and
/// `log.<solver>.start` with a start phase). The wall time is the solver's ClockTime.
pub fn sample(scene: &Scene, case: &Path, out: &Path, cell: f64, np: usize) -> Result<VofSummary, CaseError> {
    // the case `write` would make, for its layout and names only: a directory of its own per call
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let plan = std::env::temp_dir().join(format!("openfoam_cases_plan_{}_{call}", std::process::id()));
    let info = write_case(scene, cell, &plan, np);
    std::fs::remove_dir_all(&plan).ok();
    let info = info?;
    let start = info.start_phase.is_some().then(|| format!("log.{}.start", info.solver));
    let logs = start
        .into_iter()
        .chain([format!("log.{}", info.solver)])
        .map(|name| {
            let path = case.join(name);
            std::fs::read_to_string(&path).map_err(|e| CaseError::io(&path, e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    std::fs::create_dir_all(out).map_err(|e| CaseError::io(out, e))?;
    extract(scene, case, &info, out, &logs, np, None)
}

/// Writes `pressure_probes.csv` and `wall_forces.csv` (those the scene asks for) into `out` from
/// the function objects' files of `case`.
fn write_loads(scene: &Scene, plan: &loads::LoadPlan, case: &Path, out: &Path) -> Result<(), CaseError> {
    let table = |name: &str, header: Vec<String>, rows: &[Vec<f64>]| -> Result<(), CaseError> {
        output::write_csv(&out.join(name), &header, rows).map_err(|e| CaseError::Write(e.to_string()))
    };
    if !plan.probes.is_empty() {
        let header = loads::read::pressure_header(plan.probes.len());
        table("pressure_probes.csv", header, &loads::read::pressure_rows(plan, case)?)?;
    }
    if plan.splits_walls() {
        let header = loads::read::force_header(scene);
        table("wall_forces.csv", header, &loads::read::force_rows(plan, case)?)?;
    }
    Ok(())
}

/// Samples every written time of a finished case into the isph output files.
fn extract(
    scene: &Scene,
    case: &Path,
    info: &CaseInfo,
    out: &Path,
    logs: &[String],
    np: usize,
    start: Option<Instant>,
) -> Result<VofSummary, CaseError> {
    let n = info.layout.n_cells();
    let (mut front_rows, mut phase_rows, mut gauge_rows) = (Vec::new(), Vec::new(), Vec::new());
    let mut end_time = 0.0;
    let mut final_front = f64::NAN;
    let grid = sample::Grid::new(&info.layout);
    let multi = info.phases.len() > 1;
    let gauges = &scene.output.gauges_x_m;
    let mut initial_volumes = std::collections::BTreeMap::new();
    for (t, dir) in sample::time_dirs(case, &format!("alpha.{}", info.phases[0]))? {
        // every liquid on the grid, and the liquid as a whole (the free surface is its 0.5 isoline)
        let mut alphas = Vec::new();
        for name in &info.phases {
            let alpha = sample::read_scalar_field(&dir.join(format!("alpha.{name}")), n)?;
            if alpha.iter().any(|a| !a.is_finite()) {
                return Err(CaseError::Sample(format!(
                    "{}: alpha.{name} is not finite",
                    dir.display()
                )));
            }
            alphas.push(grid.field(&alpha));
        }
        if initial_volumes.is_empty() {
            for (name, a) in info.phases.iter().zip(&alphas) {
                initial_volumes.insert(name.clone(), grid.volume(a));
            }
        }
        let liquid: Vec<f64> = if multi {
            (0..alphas[0].len())
                .map(|c| alphas.iter().map(|a| a[c]).sum())
                .collect()
        } else {
            alphas[0].clone()
        };
        // no mud on the bed (NaN) leaves the row out: front.csv holds numbers only
        final_front = grid.front(&liquid);
        if final_front.is_finite() {
            front_rows.push(vec![t, final_front]);
        }
        if multi {
            let mut row = vec![t];
            for a in &alphas {
                let e = grid.extent(a);
                row.extend([e.x_min_m, e.x_max_m, e.y_max_m, e.thickness_m]);
            }
            phase_rows.push(row);
        }
        end_time = t;
        let output_time = scene.output.times_s.iter().any(|&o| (o - t).abs() < 1e-9);
        if !gauges.is_empty() || (scene.output.surface && output_time) {
            let lines = grid.isolines(&liquid);
            if !gauges.is_empty() {
                let mut row = vec![t];
                row.extend(gauges.iter().map(|&x| isph::surface::elevation_at(&lines, x)));
                gauge_rows.push(row);
            }
            if scene.output.surface && output_time {
                let file = format!("{}.csv", output::time_label(t));
                let path = out.join("surface").join(&file);
                output::write_surface(&path, &lines).map_err(|e| CaseError::Write(e.to_string()))?;
                if multi {
                    // each liquid's own 0.5 isoline: its interfaces with the others and with air
                    for (name, a) in info.phases.iter().zip(&alphas) {
                        let path = out.join(format!("surface_{name}")).join(&file);
                        output::write_surface(&path, &grid.isolines(a)).map_err(|e| CaseError::Write(e.to_string()))?;
                    }
                }
            }
        }
    }
    let table = |name: &str, header: Vec<String>, rows: &[Vec<f64>]| -> Result<(), CaseError> {
        output::write_csv(&out.join(name), &header, rows).map_err(|e| CaseError::Write(e.to_string()))
    };
    if multi {
        table("phases.csv", isph::run::phase_header(scene), &phase_rows)?;
    }
    if !gauges.is_empty() {
        table("gauges.csv", isph::run::gauge_header(gauges), &gauge_rows)?;
    }
    if let Some(plan) = &info.loads {
        write_loads(scene, plan, case, out)?;
    }
    let finished = (end_time - scene.numerics.t_end_s).abs() < 1e-9;
    output::write_csv(&out.join("front.csv"), &["t_s", "x_front_m"], &front_rows)
        .map_err(|e| CaseError::Write(e.to_string()))?;
    let version = logs
        .iter()
        .flat_map(|l| l.lines())
        .find_map(|l| {
            l.trim()
                .strip_prefix("Build")
                .map(|b| b.trim_start_matches([' ', ':']).trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    // each process reports its own CPU time, counted from its start
    let execution: f64 = logs.iter().map(|log| last_number(log, "ExecutionTime = ")).sum();
    let arrest = arrest_of(scene, &front_rows);
    let summary = VofSummary {
        scene: scene.name.clone(),
        solver: info.solver.clone(),
        openfoam_version: version,
        cells: n,
        cell_m: info.cell_m,
        processes: np,
        time_steps: logs
            .iter()
            .map(|log| log.lines().filter(|l| l.starts_with("Time = ")).count())
            .sum(),
        end_time_s: end_time,
        execution_time_s: execution,
        wall_time_s: match start {
            Some(t) => t.elapsed().as_secs_f64(),
            None => logs.iter().map(|log| last_number(log, "ClockTime = ")).sum(),
        },
        viscosity_model: info.viscosity_model.clone(),
        nu0_m2_s: info.nu0_m2_s,
        initial_volumes_m2: initial_volumes,
        final_front_m: final_front,
        runout_m: arrest.map(|a| a.runout_m),
        arrest_time_s: arrest.map(|a| a.arrest_time_s),
        status: if finished {
            "completed".into()
        } else {
            format!("stopped at t = {end_time} s")
        },
    };
    // the scene the results belong to, so that a committed reference can be checked against
    // the scene file it is compared for
    crate::case::write_scene(scene, &out.join("scene.toml"))?;
    let json = serde_json::to_string_pretty(&summary).expect("plain data");
    output::write_atomic(&out.join("summary.json"), json.as_bytes()).map_err(|e| CaseError::Write(e.to_string()))?;
    if !finished {
        return Err(CaseError::Sample(format!(
            "{} stopped at t = {end_time} s before t_end = {} s; see {}",
            info.solver,
            scene.numerics.t_end_s,
            case.join(format!("log.{}", info.solver)).display()
        )));
    }
    Ok(summary)
}

/// The arrest of the sampled front by the rule ISPH uses, when the scene asks for it.
fn arrest_of(scene: &Scene, front_rows: &[Vec<f64>]) -> Option<isph::arrest::Arrest> {
    let a = scene.output.arrest?;
    let front: Vec<(f64, f64)> = front_rows.iter().map(|r| (r[0], r[1])).collect();
    isph::arrest::detect(&front, &a)
}
