//! The `compare` command: `compare reproduce` runs the paper's validation and writes a report;
//! `compare gate` is the CI gate (exit 0 pass, 1 a limit breached, 2 bad input).

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "compare",
    version,
    about = "Compare isph with experiments and references, draw the paper's figures"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Where the VOF references come from, for every command that uses them.
#[derive(clap::Args)]
struct VofArgs {
    /// VOF references: live OpenFOAM runs (interFoam, multiphaseInterFoam for several liquids),
    /// the committed ones in data/reference, or live when interFoam is on PATH.
    #[arg(long, value_enum, default_value_t = compare::vof::VofMode::Auto)]
    vof: compare::vof::VofMode,
    /// MPI processes of a live OpenFOAM run (at least 1).
    #[arg(long, default_value_t = 2)]
    np: usize,
}

/// How a study runs its independent runs.
#[derive(clap::Args)]
struct JobArgs {
    /// Concurrent runs, each with max(1, cores / N) threads; results identical to --jobs 1.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Write the study's runs as a job list to FILE (one shell command a line, for GNU parallel
    /// or a SLURM array) and the scene files they need under the output directory; run nothing.
    #[arg(long, value_name = "FILE", conflicts_with = "gather")]
    plan: Option<PathBuf>,
    /// Build the report from the finished run directories under DIR (a plan's output
    /// directory); run nothing.
    #[arg(long, value_name = "DIR")]
    gather: Option<PathBuf>,
}

impl JobArgs {
    fn mode(&self) -> compare::jobs::Mode {
        match (&self.plan, &self.gather) {
            (Some(f), _) => compare::jobs::Mode::Plan(f.clone()),
            (None, Some(d)) => compare::jobs::Mode::Gather(d.clone()),
            (None, None) => compare::jobs::Mode::Run,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// The CI gate: runs the gate scenes at 1.5 times their spacing (default: every scene the
    /// limits name; or the SCENE files given) or reads results already run (--results), checks
    /// each against its reference and the limits, prints the table and writes <out>/gate.md and
    /// <out>/gate.xml (JUnit). Exits 1 if any limit is breached, 2 on bad input.
    Gate {
        /// Scene files to run (at 1.5 times their dx, the spacing the shipped limits were
        /// measured at).
        scenes: Vec<PathBuf>,
        /// isph output directories already run, each checked against the scene its
        /// summary.json names.
        #[arg(long, num_args = 1..)]
        results: Vec<PathBuf>,
        /// The limits file [default: <data>/gate_limits.toml].
        #[arg(long)]
        limits: Option<PathBuf>,
        /// The directory of the references, one <scene name>/ each [default: <data>/reference].
        #[arg(long)]
        references: Option<PathBuf>,
        #[arg(long, default_value = "runs/gate")]
        out: PathBuf,
        /// The data directory [default: the repository's data/].
        #[arg(long)]
        data: Option<PathBuf>,
    },
    /// RMS difference of the free-surface elevation of two result directories (isph or
    /// openfoam_cases output) at every surface time both have.
    Profiles {
        a: PathBuf,
        b: PathBuf,
        /// Grid step of the comparison [m].
        #[arg(long, default_value_t = compare::gate::PROFILE_STEP_M)]
        step: f64,
    },
    /// Runs every validation scene at its default resolution and writes <out>/report.md.
    Reproduce {
        #[arg(long, default_value = "runs/reproduce")]
        out: PathBuf,
        /// The data directory [default: the repository's data/].
        #[arg(long)]
        data: Option<PathBuf>,
        /// Coarse spacing and short runs (a check of the harness, not a validation).
        #[arg(long)]
        quick: bool,
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        vof: VofArgs,
        /// Concurrent ISPH runs, each with max(1, cores / N) threads; tables identical to
        /// --jobs 1.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
    },
    /// Convergence study of a scene: ISPH at each --dx, interFoam at each --cell (committed
    /// results where data/reference has them at that cell), errors against the finest VOF and
    /// the finest level of each solver, observed order, GCI; writes <out>/converge.md, CSV
    /// tables and figures.
    Converge {
        scene: PathBuf,
        /// Particle spacings [m], e.g. 0.009,0.006,0.0045,0.003.
        #[arg(long, value_delimiter = ',', required = true)]
        dx: Vec<f64>,
        /// VOF cell sizes [m], e.g. 0.005,0.0025,0.00125 (none: no VOF levels).
        #[arg(long, value_delimiter = ',')]
        cell: Vec<f64>,
        /// End time [s], overriding the scene's (later output times are dropped).
        #[arg(long = "t-end")]
        t_end: Option<f64>,
        /// Output directory [default: runs/converge/<scene name>].
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        data: Option<PathBuf>,
        #[command(flatten)]
        vof: VofArgs,
        /// interFoam's largest step for cells finer than the scene's [s].
        #[arg(long = "fine-max-dt", default_value_t = 1e-4)]
        fine_max_dt: f64,
        /// Time step across the levels: `scaled`, proportional to h (ISPH: the scene's dt times
        /// dx / dx_scene; interFoam: maxDeltaT through the finest level's), or `fixed`, the
        /// scene's at every level.
        #[arg(long = "dt-rule", value_enum, default_value_t = compare::converge::DtRule::Scaled)]
        dt_rule: compare::converge::DtRule,
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        jobs: JobArgs,
    },
    /// Sensitivity of a scene to its parameters: the base run and one run per --vary factor
    /// (each parameter alone), the elasticities d ln q / d ln p of the front at each output
    /// time, of the runout (with output.arrest) and of the free surface; writes
    /// <out>/sensitivity.csv, sensitivity.md and tornado.png. Exits 2 on bad input, having run
    /// nothing.
    Sensitivity {
        scene: PathBuf,
        /// <field path>=<factor>,<factor>: scale the scene's numeric field at that TOML path by
        /// each factor, e.g. fluid.rheology.yield_stress_pa=0.8,1.25 (repeat for several).
        #[arg(long = "vary", required = true)]
        vary: Vec<String>,
        /// Particle spacing of every run [m], overriding numerics.dx_m.
        #[arg(long)]
        dx: Option<f64>,
        /// End time of every run [s], overriding the scene's (later output times are dropped).
        #[arg(long = "t-end")]
        t_end: Option<f64>,
        /// VOF: `live` runs interFoam for every variant (one after another), `committed` (the
        /// default) compares with the committed base reference only, `auto` is live when
        /// interFoam is on PATH.
        #[arg(long, value_enum, default_value_t = compare::vof::VofMode::Committed)]
        vof: compare::vof::VofMode,
        /// MPI processes of a live OpenFOAM run (at least 1).
        #[arg(long, default_value_t = 2)]
        np: usize,
        #[command(flatten)]
        jobs: JobArgs,
        /// Output directory [default: runs/sensitivity/<scene name>; with --gather, its DIR].
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        data: Option<PathBuf>,
        #[arg(long)]
        quiet: bool,
    },
    /// Model-form budget of a scene (issue 18): the base run and one run per --option (each
    /// alone), in ISPH at each --dx and in interFoam at each --cell where the option exists;
    /// the shift of the front at each output time, of the free surface (RMS) and of the runout
    /// (with output.arrest) from the base run; writes <out>/budget.csv and budget.md. Exits 2 on
    /// bad input, having run nothing.
    Budget {
        scene: PathBuf,
        /// <label>: <edit>; <edit> with each edit <field path>=<TOML value> or !<field path>
        /// (remove), e.g. 'free-slip bed: walls[0].slip="free_slip"', 'no LES: !turbulence'
        /// (repeat for several).
        #[arg(long = "option", required = true)]
        options: Vec<String>,
        /// ISPH spacings [m], comma-separated [default: the scene's].
        #[arg(long, value_delimiter = ',')]
        dx: Vec<f64>,
        /// VOF cell sizes [m], comma-separated [default: the scene's vof.cell_m].
        #[arg(long, value_delimiter = ',')]
        cell: Vec<f64>,
        /// End time of every run [s], overriding the scene's.
        #[arg(long = "t-end")]
        t_end: Option<f64>,
        /// VOF: `live` runs interFoam for the options (a base the scene's data/reference holds
        /// at that cell is read, not run), `committed` reads the committed base runs only,
        /// `auto` is live when interFoam is on PATH.
        #[arg(long, value_enum, default_value_t = compare::vof::VofMode::Auto)]
        vof: compare::vof::VofMode,
        /// MPI processes of each interFoam run.
        #[arg(long, default_value_t = 2)]
        np: usize,
        #[command(flatten)]
        jobs: JobArgs,
        /// Output directory [default: runs/budget/<scene name>; with --gather, its DIR].
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        data: Option<PathBuf>,
        #[arg(long)]
        quiet: bool,
    },
    /// Runout at arrest over spacing, from finished runs of a scene with `output.arrest`
    /// (`isph run <scene> --dx ...`, `openfoam_cases run <scene> --cell ...`): each solver's
    /// runout per level with its order and GCI, the two against each other, the arrested
    /// surfaces against the Coussot et al. (1996) shape, the lower bound. Writes <out>/arrest.md,
    /// runout.csv and two figures; exits 2 on bad input.
    Arrest {
        scene: PathBuf,
        /// isph run directories, one per spacing.
        #[arg(long, num_args = 1..)]
        isph: Vec<PathBuf>,
        /// openfoam_cases run directories, one per cell size.
        #[arg(long, num_args = 1..)]
        vof: Vec<PathBuf>,
        #[arg(long, default_value = "runs/arrest")]
        out: PathBuf,
    },
    /// Runs the multi-phase scenes (data/scenes/multiphase/: lock exchange, landslide) and writes
    /// <out>/multiphase.md with figures (about 10 minutes on 2 cores).
    Multiphase {
        #[arg(long, default_value = "runs/multiphase")]
        out: PathBuf,
        /// The data directory [default: the repository's data/].
        #[arg(long)]
        data: Option<PathBuf>,
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        vof: VofArgs,
    },
    /// Runs the stability suite (data/scenes/stability/) and writes <out>/stability.md and .csv;
    /// exits non-zero if any criterion fails.
    Stability {
        #[arg(long, default_value = "runs/stability")]
        out: PathBuf,
        /// The data directory [default: the repository's data/].
        #[arg(long)]
        data: Option<PathBuf>,
        /// Spacing x 1.5 and the LES case to 0.8 s (a check of the suite).
        #[arg(long)]
        quick: bool,
        #[arg(long)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    isph::process::exit_quietly_on_closed_pipe();
    let cli = Cli::parse();
    match cli.command {
        Command::Gate {
            scenes,
            results,
            limits,
            references,
            out,
            data,
        } => {
            let data = compare::cases::data_dir(data.as_deref());
            let opts = compare::ci_gate::Options {
                scenes,
                results,
                limits: limits.unwrap_or_else(|| data.join("gate_limits.toml")),
                references: references.unwrap_or_else(|| data.join("reference")),
                data,
                out,
            };
            gate(&opts)
        }
        Command::Profiles { a, b, step } => match compare::profile::compare_dirs(&a, &b, step) {
            Ok(rows) if rows.is_empty() => {
                eprintln!(
                    "error: {} and {} have no surface time in common",
                    a.display(),
                    b.display()
                );
                ExitCode::FAILURE
            }
            Ok(rows) => {
                println!("t_s,rms_m,points");
                for (t, rms, n) in rows {
                    println!("{t},{rms:.6e},{n}");
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        cmd @ Command::Reproduce { .. } => reproduce(cmd),
        Command::Converge {
            scene,
            dx,
            cell,
            t_end,
            out,
            data,
            vof,
            fine_max_dt,
            dt_rule,
            quiet,
            jobs,
        } => converge(ConvergeArgs {
            scene,
            dx,
            cell,
            t_end,
            out,
            data,
            vof,
            fine_max_dt,
            dt_rule,
            quiet,
            jobs,
        }),
        cmd @ Command::Sensitivity { .. } => sensitivity(sensitivity_options(cmd)),
        cmd @ Command::Budget { .. } => budget(cmd),
        Command::Arrest { scene, isph, vof, out } => arrest(&scene, &isph, &vof, &out),
        Command::Multiphase { out, data, quiet, vof } => {
            let opts = compare::multiphase::Options {
                out,
                data: compare::cases::data_dir(data.as_deref()),
                quiet,
                vof: vof.vof,
                np: vof.np.max(1),
            };
            match compare::multiphase::run(&opts) {
                Ok(r) => {
                    print!("{}", std::fs::read_to_string(&r.markdown).unwrap_or_default());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Stability {
            out,
            data,
            quick,
            quiet,
        } => {
            let opts = compare::stability::Options {
                out,
                data: compare::cases::data_dir(data.as_deref()),
                quick,
                quiet,
            };
            match compare::stability::run(&opts) {
                Ok(r) => {
                    print!("{}", std::fs::read_to_string(&r.table).unwrap_or_default());
                    let failed = r.rows.iter().filter(|x| !x.pass).count();
                    println!(
                        "stability suite: {} of {} criteria met",
                        r.rows.len() - failed,
                        r.rows.len()
                    );
                    if failed == 0 {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::FAILURE
                    }
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}

/// `compare gate`: prints the table; exit 0 if every row passed, 1 if not, 2 on bad input.
fn gate(opts: &compare::ci_gate::Options) -> ExitCode {
    match compare::ci_gate::run(opts) {
        Ok(r) => {
            print!("{}", std::fs::read_to_string(&r.markdown).unwrap_or_default());
            println!("written: {} and {}", r.markdown.display(), r.junit.display());
            if r.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// The arguments of `compare converge`.
struct ConvergeArgs {
    scene: PathBuf,
    dx: Vec<f64>,
    cell: Vec<f64>,
    t_end: Option<f64>,
    out: Option<PathBuf>,
    data: Option<PathBuf>,
    vof: VofArgs,
    fine_max_dt: f64,
    dt_rule: compare::converge::DtRule,
    quiet: bool,
    jobs: JobArgs,
}

/// `compare converge`: checks the sizes, runs the study and prints its report.
fn converge(args: ConvergeArgs) -> ExitCode {
    let ConvergeArgs {
        scene,
        dx,
        cell,
        t_end,
        out,
        data,
        vof,
        fine_max_dt,
        dt_rule,
        quiet,
        jobs,
    } = args;
    if jobs.jobs == 0 {
        eprintln!("error: --jobs = 0 is not allowed: give at least 1");
        return ExitCode::from(2);
    }
    let mode = jobs.mode();
    let run = || -> Result<compare::converge::Study, String> {
        let scene = isph::Scene::from_file(&scene).map_err(|e| e.to_string())?;
        for (name, list) in [("--dx", &dx), ("--cell", &cell)] {
            if let Some(v) = list.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(format!("{name}: {v} is not a length > 0 [m]"));
            }
        }
        let scene = isph::run::apply_overrides(
            scene,
            &isph::run::RunOptions {
                dx_m: None,
                t_end_s: t_end,
                quiet: true,
            },
        )
        .map_err(|e| e.to_string())?;
        let gathered = match &mode {
            compare::jobs::Mode::Gather(dir) => Some(dir.clone()),
            _ => None,
        };
        let out = out
            .or(gathered)
            .unwrap_or_else(|| PathBuf::from("runs/converge").join(&scene.name));
        let opts = compare::converge::Options {
            scene,
            dx_m: dx,
            cells_m: cell,
            out,
            data: compare::cases::data_dir(data.as_deref()),
            vof: vof.vof,
            np: vof.np.max(1),
            fine_vof_max_dt_s: fine_max_dt,
            dt_rule,
            quiet,
            jobs: jobs.jobs,
            mode: mode.clone(),
        };
        compare::converge::run(&opts).map_err(|e| e.to_string())
    };
    match run() {
        Ok(s) if !s.plan.is_empty() => {
            println!("plan: {} runs", s.plan.len());
            ExitCode::SUCCESS
        }
        Ok(s) => {
            print!("{}", std::fs::read_to_string(&s.report).unwrap_or_default());
            println!("report: {}", s.report.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The exit code of a study's error: 2 for bad input (nothing ran), 1 otherwise.
fn failure(e: &compare::CompareError) -> ExitCode {
    eprintln!("error: {e}");
    match e {
        compare::CompareError::BadInput(_) => ExitCode::from(2),
        _ => ExitCode::FAILURE,
    }
}

/// `compare budget`: runs the model-form budget and prints its report.
fn budget(cmd: Command) -> ExitCode {
    let Command::Budget {
        scene,
        options,
        dx,
        cell,
        t_end,
        vof,
        np,
        jobs,
        out,
        data,
        quiet,
    } = cmd
    else {
        unreachable!("called with Command::Budget")
    };
    let opts = compare::budget::Options {
        out,
        scene,
        options,
        dx_m: dx,
        cell_m: cell,
        t_end_s: t_end,
        vof,
        np,
        jobs: jobs.jobs,
        data: compare::cases::data_dir(data.as_deref()),
        mode: jobs.mode(),
        quiet,
    };
    match compare::budget::run(&opts) {
        Ok(compare::budget::Outcome::Report(w)) => {
            print!("{}", std::fs::read_to_string(&w.markdown).unwrap_or_default());
            println!("report: {}", w.markdown.display());
            ExitCode::SUCCESS
        }
        Ok(compare::budget::Outcome::Plan(file, lines)) => {
            println!("plan: {} runs in {}", lines.len(), file.display());
            ExitCode::SUCCESS
        }
        Err(e) => failure(&e),
    }
}

/// `compare sensitivity`: runs, plans or gathers the study and prints its report.
fn sensitivity(opts: compare::sensitivity::Options) -> ExitCode {
    match compare::sensitivity::run(&opts) {
        Ok(s) if s.report.is_none() => {
            if let compare::jobs::Mode::Plan(file) = &opts.mode {
                println!("plan: {} runs in {}", s.plan.len(), file.display());
            }
            ExitCode::SUCCESS
        }
        Ok(s) => {
            let report = s.report.unwrap_or_default();
            print!("{}", std::fs::read_to_string(&report).unwrap_or_default());
            println!("report: {}", report.display());
            ExitCode::SUCCESS
        }
        Err(e) => failure(&e),
    }
}

/// `compare reproduce`: runs the report and prints its bounds' summary.
fn reproduce(cmd: Command) -> ExitCode {
    let Command::Reproduce {
        out,
        data,
        quick,
        quiet,
        vof,
        jobs,
    } = cmd
    else {
        unreachable!("called with Command::Reproduce")
    };
    if jobs == 0 {
        eprintln!("error: --jobs = 0 is not allowed: give at least 1");
        return ExitCode::from(2);
    }
    let opts = compare::reproduce::Options {
        out,
        data,
        quick,
        quiet,
        vof: vof.vof,
        np: vof.np.max(1),
        jobs,
    };
    match compare::reproduce::reproduce(&opts) {
        Ok(r) => {
            println!("report: {}", r.report.display());
            // a benchmark report, not a gate: a bound that no longer holds is said, not failed
            println!("{}", compare::reproduce::bounds::summary(&r.bounds));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The options of `compare sensitivity`.
fn sensitivity_options(cmd: Command) -> compare::sensitivity::Options {
    let Command::Sensitivity {
        scene,
        vary,
        dx,
        t_end,
        vof,
        np,
        jobs,
        out,
        data,
        quiet,
    } = cmd
    else {
        unreachable!("called with Command::Sensitivity")
    };
    compare::sensitivity::Options {
        scene,
        vary,
        dx_m: dx,
        t_end_s: t_end,
        vof,
        np: np.max(1),
        jobs: jobs.jobs,
        out,
        data: compare::cases::data_dir(data.as_deref()),
        mode: jobs.mode(),
        quiet,
    }
}

/// `compare arrest`: the runout study's report from finished run directories.
fn arrest(scene: &std::path::Path, isph: &[PathBuf], vof: &[PathBuf], out: &std::path::Path) -> ExitCode {
    let scene = match isph::Scene::from_file(scene) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match compare::arrest::report(&scene, isph, vof, out) {
        Ok(rep) => {
            print!("{}", compare::arrest::markdown(&rep));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
