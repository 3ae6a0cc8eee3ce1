//! `openfoam_cases write|run|sample`: the OpenFOAM case (interFoam, or multiphaseInterFoam for several liquids) of an isph scene.

use clap::{Args, Parser, Subcommand};
use isph::scene::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    version,
    about = "Generates, runs and samples OpenFOAM interFoam and multiphaseInterFoam cases from isph scene files"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// What both commands take.
#[derive(Args)]
struct CaseArgs {
    scene: PathBuf,
    /// Output directory (`write`: the case; `run`: the results, the case in <out>/case).
    #[arg(long)]
    out: PathBuf,
    /// Cell size [m]; default the scene's vof.cell_m.
    #[arg(long)]
    cell: Option<f64>,
    /// MPI processes (decomposePar + mpirun when > 1).
    #[arg(long, default_value_t = 1)]
    np: usize,
    /// Largest solver time step [s]; default the scene's vof.max_dt_s.
    #[arg(long)]
    max_dt: Option<f64>,
    /// Face average of the viscosity in the momentum Laplacian, `linear` or `harmonic`; default
    /// the scene's vof.viscous_face.
    #[arg(long, value_parser = parse_face)]
    viscous_face: Option<isph::scene::VofViscousFace>,
    /// Largest time step of a start phase [s], given with --start-until; default the scene's
    /// vof.start_max_dt_s.
    #[arg(long)]
    start_max_dt: Option<f64>,
    /// End of the start phase [s], rounded up to a write time; default the scene's
    /// vof.start_until_s.
    #[arg(long)]
    start_until: Option<f64>,
    /// The p_rgh solver, `pcg` or `gamg`; default the scene's vof.pressure_solver.
    #[arg(long, value_parser = parse_pressure_solver)]
    p_solver: Option<isph::scene::VofPressureSolver>,
    /// Absolute tolerance of the p_rgh solves; default the scene's vof.pressure_tolerance.
    #[arg(long)]
    p_tolerance: Option<f64>,
    /// Turbulence in interFoam, `laminar` or `scene_les` (the scene's Smagorinsky
    /// [turbulence] as LES); default the scene's vof.turbulence.
    #[arg(long, value_parser = parse_turbulence)]
    turbulence: Option<isph::scene::VofTurbulence>,
}

fn parse_turbulence(s: &str) -> Result<isph::scene::VofTurbulence, String> {
    match s {
        "laminar" => Ok(isph::scene::VofTurbulence::Laminar),
        "scene_les" => Ok(isph::scene::VofTurbulence::SceneLes),
        other => Err(format!("{other}: `laminar` or `scene_les`")),
    }
}

fn parse_pressure_solver(s: &str) -> Result<isph::scene::VofPressureSolver, String> {
    match s {
        "pcg" => Ok(isph::scene::VofPressureSolver::Pcg),
        "gamg" => Ok(isph::scene::VofPressureSolver::Gamg),
        other => Err(format!("{other}: `pcg` or `gamg`")),
    }
}

fn parse_face(s: &str) -> Result<isph::scene::VofViscousFace, String> {
    match s {
        "linear" => Ok(isph::scene::VofViscousFace::Linear),
        "harmonic" => Ok(isph::scene::VofViscousFace::Harmonic),
        other => Err(format!("{other}: `linear` or `harmonic`")),
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Writes a complete OpenFOAM case for the scene.
    Write(CaseArgs),
    /// Writes the case into <out>/case, runs it and writes surface/, front.csv and summary.json
    /// into <out>, as the isph command does.
    Run(CaseArgs),
    /// Samples a case that `write` made and that was run elsewhere (times reconstructed, logs
    /// named log.<solver> and, after a start phase, log.<solver>.start) into <out>, as `run` does.
    Sample {
        #[command(flatten)]
        args: CaseArgs,
        /// The finished case.
        #[arg(long)]
        case: PathBuf,
    },
}

fn main() -> ExitCode {
    isph::process::exit_quietly_on_closed_pipe();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), openfoam_cases::CaseError> {
    let (a, live, finished) = match cli.cmd {
        Cmd::Write(a) => (a, false, None),
        Cmd::Run(a) => (a, true, None),
        Cmd::Sample { args, case } => (args, false, Some(case)),
    };
    let CaseArgs {
        scene: scene_path,
        out,
        cell,
        np,
        max_dt,
        viscous_face,
        start_max_dt,
        start_until,
        p_solver,
        p_tolerance,
        turbulence,
    } = a;
    if np == 0 {
        return Err(openfoam_cases::CaseError::Unsupported {
            field: "--np".into(),
            why: "0 processes; give 1 or more".into(),
        });
    }
    let mut scene = Scene::from_file(&scene_path)?;
    if let Some(v) = scene.vof.as_mut() {
        if let Some(dt) = max_dt {
            v.max_dt_s = dt;
        }
        if let Some(f) = viscous_face {
            v.viscous_face = f;
        }
        if start_max_dt.is_some() {
            v.start_max_dt_s = start_max_dt;
        }
        if start_until.is_some() {
            v.start_until_s = start_until;
        }
        if let Some(p) = p_solver {
            v.pressure_solver = p;
        }
        if let Some(t) = p_tolerance {
            v.pressure_tolerance = t;
        }
        if let Some(t) = turbulence {
            v.turbulence = t;
        }
        scene.validate()?;
    }
    let vof = scene
        .vof
        .as_ref()
        .ok_or_else(|| openfoam_cases::CaseError::NoVof(scene.name.clone()))?;
    let cell = cell.unwrap_or(vof.cell_m);
    if live || finished.is_some() {
        let s = match &finished {
            Some(case) => openfoam_cases::run::sample(&scene, case, &out, cell, np)?,
            None => openfoam_cases::run::run(&scene, &out, cell, np)?,
        };
        eprintln!(
            "{}: {} cells, {} steps to t = {} s, {} {:.1} s, total {:.1} s wall; results in {}",
            s.scene,
            s.cells,
            s.time_steps,
            s.end_time_s,
            s.solver,
            s.execution_time_s,
            s.wall_time_s,
            out.display()
        );
    } else {
        let info = openfoam_cases::case::write_case(&scene, cell, &out, np)?;
        eprintln!(
            "{}: case with {} cells written to {} (write interval {} s)",
            scene.name,
            info.layout.n_cells(),
            out.display(),
            info.write_interval_s
        );
    }
    Ok(())
}
