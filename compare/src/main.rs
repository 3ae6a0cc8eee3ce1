//! The `compare` command: `compare reproduce` runs the paper's validation and writes a report.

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

#[derive(Subcommand)]
enum Command {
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
        /// VOF references: live interFoam runs, the committed ones in data/reference, or live
        /// when interFoam is on PATH.
        #[arg(long, value_enum, default_value_t = compare::vof::VofMode::Auto)]
        vof: compare::vof::VofMode,
        /// MPI processes of a live interFoam run.
        #[arg(long, default_value_t = 2)]
        np: usize,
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
    let cli = Cli::parse();
    match cli.command {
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
        Command::Reproduce {
            out,
            data,
            quick,
            quiet,
            vof,
            np,
        } => {
            let opts = compare::reproduce::Options {
                out,
                data,
                quick,
                quiet,
                vof,
                np: np.max(1),
            };
            match compare::reproduce::reproduce(&opts) {
                Ok(r) => {
                    println!("report: {}", r.report.display());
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
