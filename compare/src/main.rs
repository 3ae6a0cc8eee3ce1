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
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Reproduce {
            out,
            data,
            quick,
            quiet,
        } => {
            let opts = compare::reproduce::Options {
                out,
                data,
                quick,
                quiet,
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
    }
}
