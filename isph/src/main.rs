//! The `isph` command: run a scene, or benchmark the time step.

use clap::{Parser, Subcommand};
use isph::checkpoint::Checkpoint;
use isph::run::{apply_overrides, default_out, execute, Control, RunOptions, Start};
use isph::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "isph",
    version,
    about = "2-D incompressible SPH for free-surface mudflow (Ghadampour et al. 2013)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a scene and writes summary.json, front.csv, density_error.csv, surface/ and fields/.
    Run {
        /// Scene file (TOML); not with --resume.
        #[arg(required_unless_present = "resume", conflicts_with = "resume")]
        scene: Option<PathBuf>,
        /// Continue the run saved in this checkpoint (checkpoints/t_<time>.json of a run with
        /// output.checkpoint_interval_s, or checkpoints/last_good.json of a failed one).
        /// Outputs go to the checkpoint's run directory unless --out is given.
        #[arg(long, conflicts_with_all = ["dx", "t_end", "checkpoint_every"])]
        resume: Option<PathBuf>,
        /// Output directory [default: runs/<scene name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Checkpoint interval [s] of simulated time, overriding output.checkpoint_interval_s.
        #[arg(long = "checkpoint-every")]
        checkpoint_every: Option<f64>,
        /// Fault injection for testing: STEP:PARTICLE puts a NaN into that fluid particle's
        /// predicted velocity at that step.
        #[arg(long = "inject-nan", hide = true, value_parser = parse_fault)]
        inject_nan: Option<isph::simulation::Fault>,
        /// Fault injection for testing: STEP:PARTICLE:SPEED sets that fluid particle's
        /// predicted x velocity to SPEED [m/s] at that step.
        #[arg(long = "inject-speed", hide = true, value_parser = parse_speed_fault, conflicts_with = "inject_nan")]
        inject_speed: Option<isph::simulation::Fault>,
        /// Particle spacing [m], overriding numerics.dx_m.
        #[arg(long)]
        dx: Option<f64>,
        /// End time [s], overriding numerics.t_end_s (later output times are dropped).
        #[arg(long = "t-end")]
        t_end: Option<f64>,
        /// Worker threads [default: all cores]. Results are identical for any count.
        #[arg(long)]
        threads: Option<usize>,
        /// No progress display.
        #[arg(long)]
        quiet: bool,
    },
    /// Checks a scene file and prints what it would simulate.
    Check { scene: PathBuf },
    /// Times one step at about 4k, 16k, 64k and 256k fluid particles; or, with --scene, a
    /// scene's own run under explicit and implicit viscosity, stage by stage.
    Bench {
        /// Scene file(s) to time instead of the particle-count table (e.g.
        /// data/scenes/dambreak_mud.toml); repeat or separate with commas for several.
        #[arg(long, value_delimiter = ',')]
        scene: Vec<PathBuf>,
        /// With --scene: viscous time integrations to time, explicit and/or implicit.
        #[arg(long, value_delimiter = ',', default_values_t = vec!["implicit".to_string(), "explicit".to_string()])]
        viscosity: Vec<String>,
        /// With --scene: simulated end time [s] [default: the scene's t_end_s].
        #[arg(long = "t-end")]
        t_end: Option<f64>,
        /// With --scene: wall-time budget per mode [s]; a mode that needs longer stops there and
        /// its time to the end is extrapolated.
        #[arg(long = "max-wall", default_value_t = 120.0)]
        max_wall: f64,
        /// Fluid particle counts.
        #[arg(long, value_delimiter = ',', default_values_t = vec![4_000usize, 16_000, 64_000, 256_000])]
        sizes: Vec<usize>,
        /// Timed steps per size (after 5 untimed ones).
        #[arg(long, default_value_t = 20)]
        steps: u64,
        #[arg(long)]
        threads: Option<usize>,
        /// Poisson preconditioners to time at each size: jacobi, ilu0, amg.
        #[arg(long, value_delimiter = ',', default_values_t = vec!["ilu0".to_string(), "amg".to_string()])]
        preconditioners: Vec<String>,
    },
}

/// `isph bench --scene`: one row per viscous mode, wall time and where it goes.
fn bench_scene(path: &std::path::Path, modes: &[String], t_end: Option<f64>, max_wall: f64) -> Result<(), String> {
    use isph::scene::ViscosityMode;
    if !(max_wall.is_finite() && max_wall > 0.0) {
        return Err(format!("--max-wall = {max_wall} is not allowed: a time > 0 s"));
    }
    let scene = Scene::from_file(path).map_err(|e| e.to_string())?;
    let t_end = t_end.unwrap_or(scene.numerics.t_end_s);
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(format!("--t-end = {t_end} is not allowed: a time > 0 s"));
    }
    let modes = modes
        .iter()
        .map(|m| match m.as_str() {
            "explicit" => Ok(ViscosityMode::Explicit),
            "implicit" => Ok(ViscosityMode::Implicit),
            _ => Err(format!("--viscosity: `{m}` is not one of explicit, implicit")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    println!(
        "{} to t = {t_end} s, {} threads, at most {max_wall} s wall per mode; stage times in s",
        scene.name,
        rayon::current_num_threads()
    );
    let rows = modes
        .into_iter()
        .map(|mode| isph::bench::measure_scene(&scene, mode, t_end, max_wall))
        .collect::<Result<Vec<_>, _>>()?;
    let columns = isph::bench::SceneBenchRow::columns(&rows);
    println!(
        "| viscous step | fluid particles | steps | simulated s | wall s | wall s to t_end | CPU s | CPU s per simulated s | particle-steps/s per core | smallest dt s | {} | viscous iterations | Poisson iterations |",
        columns.join(" | ")
    );
    println!(
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|{}---:|---:|",
        "---:|".repeat(columns.len())
    );
    for r in &rows {
        let stages: Vec<String> = columns.iter().map(|c| format!("{:.2}", r.stages.get(c))).collect();
        println!(
            "| {:?} | {} | {} | {:.4} | {:.1} | {:.1} | {:.1} | {:.1} | {:.3e} | {:.2e} | {} | {:.1} | {:.1} |",
            r.mode,
            r.fluid_particles,
            r.steps,
            r.simulated_s,
            r.wall_s,
            r.projected_wall_s(),
            r.cpu_s,
            r.cpu_per_simulated_s(),
            r.particle_steps_per_cpu_s(),
            r.min_dt_s,
            stages.join(" | "),
            r.mean_viscous_iterations,
            r.mean_poisson_iterations
        );
    }
    Ok(())
}

fn parse_fault(s: &str) -> Result<isph::simulation::Fault, String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}`: expected STEP:PARTICLE, e.g. 10:0"))?;
    let step = a
        .parse()
        .map_err(|_| format!("`{a}`: the step must be an integer >= 1"))?;
    let particle = b
        .parse()
        .map_err(|_| format!("`{b}`: the particle must be an integer >= 0"))?;
    if step == 0 {
        return Err("the step must be >= 1".into());
    }
    Ok(isph::simulation::Fault {
        step,
        particle,
        value: f64::NAN,
    })
}

fn parse_speed_fault(s: &str) -> Result<isph::simulation::Fault, String> {
    let (fault, speed) = s
        .rsplit_once(':')
        .ok_or_else(|| format!("`{s}`: expected STEP:PARTICLE:SPEED, e.g. 10:0:1000"))?;
    let value: f64 = speed
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("`{speed}`: the speed must be a finite number [m/s]"))?;
    Ok(isph::simulation::Fault {
        value,
        ..parse_fault(fault)?
    })
}

fn set_threads(n: Option<usize>) -> Result<(), String> {
    if let Some(n) = n {
        if n == 0 {
            return Err("--threads = 0 is not allowed: give at least 1".into());
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| format!("cannot start {n} threads: {e}"))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    isph::process::keep_freed_memory();
    isph::process::exit_quietly_on_closed_pipe();
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn real_main() -> Result<(), String> {
    let cli = Cli::parse();
    let threads = match &cli.command {
        Command::Run { threads, .. } | Command::Bench { threads, .. } => *threads,
        Command::Check { .. } => None,
    };
    set_threads(threads)?;
    // The command runs on a worker of the pool, so that its parallel loops start there instead
    // of being handed over from the main thread and waited for, loop by loop (measured on the
    // K-O dam break, 1 thread: the main thread's sched_yield and futex calls were 5 % of the
    // CPU time).
    rayon::scope(|_| dispatch(cli.command))
}

fn dispatch(command: Command) -> Result<(), String> {
    match command {
        Command::Run {
            scene,
            resume,
            out,
            dx,
            t_end,
            threads: _,
            quiet,
            checkpoint_every,
            inject_nan,
            inject_speed,
        } => {
            let control = Control {
                quiet,
                fault: inject_nan.or(inject_speed),
            };
            let (out, start) = match (scene, resume) {
                (_, Some(ckpt)) => {
                    let c = Checkpoint::read(&ckpt).map_err(|e| e.to_string())?;
                    // a checkpoint lives in <run>/checkpoints/
                    let run_dir = ckpt
                        .parent()
                        .and_then(|d| d.parent())
                        .map(PathBuf::from)
                        .unwrap_or_else(|| default_out(&c.scene));
                    let out = out.unwrap_or(run_dir);
                    (
                        out,
                        Start::Checkpoint {
                            checkpoint: Box::new(c),
                            path: ckpt,
                        },
                    )
                }
                (Some(scene), None) => {
                    let opts = RunOptions {
                        dx_m: dx,
                        t_end_s: t_end,
                        quiet,
                    };
                    let mut scene = Scene::from_file(&scene).map_err(|e| e.to_string())?;
                    if let Some(c) = checkpoint_every {
                        scene.output.checkpoint_interval_s = Some(c);
                    }
                    let scene = apply_overrides(scene, &opts).map_err(|e| e.to_string())?;
                    (
                        out.unwrap_or_else(|| default_out(&scene)),
                        Start::Scene(Box::new(scene)),
                    )
                }
                (None, None) => unreachable!("clap requires a scene or --resume"),
            };
            let (s, _) =
                execute(start, &out, &control).map_err(|e| format!("{e} (outputs so far are in {})", out.display()))?;
            println!(
                "{}: {} fluid + {} wall particles, {} steps to t = {:.4} s in {:.2} s wall ({:.3e} particle-steps/s), mean Poisson iterations {:.1}, density error {:.3e}, status {}",
                s.scene,
                s.fluid_particles,
                s.wall_particles,
                s.steps,
                s.t_reached_s,
                s.wall_time_s,
                s.particle_steps_per_s,
                s.mean_poisson_iterations,
                s.final_density_error,
                s.status
            );
            println!("outputs in {}", out.display());
            Ok(())
        }
        Command::Check { scene } => {
            let s = Scene::from_file(&scene).map_err(|e| e.to_string())?;
            let sim = isph::Simulation::new(s).map_err(|e| e.to_string())?;
            println!(
                "{}: {} fluid particles, {} wall particles, dx = {} m, h = {} m ({} dx), t_end = {} s",
                sim.scene.name,
                sim.particles.n_fluid,
                sim.particles.n_wall(),
                sim.scene.numerics.dx_m,
                // six significant digits: h = h_over_dx * dx carries the product's round-off
                format!("{:.6e}", sim.kernel.h).parse::<f64>().unwrap_or(sim.kernel.h),
                sim.scene.numerics.h_over_dx,
                sim.scene.numerics.t_end_s
            );
            println!("stages of a step: {}", sim.describe_stages().join(" -> "));
            for w in sim.warnings() {
                println!("{w}");
            }
            Ok(())
        }
        Command::Bench {
            scene,
            viscosity,
            t_end,
            max_wall,
            ..
        } if !scene.is_empty() => {
            for path in &scene {
                bench_scene(path, &viscosity, t_end, max_wall)?;
            }
            Ok(())
        }
        Command::Bench {
            sizes,
            steps,
            preconditioners,
            ..
        } => {
            let kinds = preconditioners
                .iter()
                .map(|s| {
                    toml::Value::String(s.clone())
                        .try_into::<isph::scene::PreconditionerKind>()
                        .map_err(|_| format!("--preconditioners: `{s}` is not one of jacobi, ilu0, amg"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            println!("| preconditioner | fluid particles | wall particles | threads | ms/step | neighbours ms | Poisson assembly ms | Poisson solve ms | of which preconditioner ms | rest ms | Poisson iterations | particle-steps/s | CPU us per particle-step | peak resident bytes per particle |");
            println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
            for n in sizes {
                for &kind in &kinds {
                    let r = isph::bench::measure(n, kind, 5, steps);
                    println!(
                        "| {:?} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} | {:.3e} | {:.2} | {:.0} |",
                        r.preconditioner,
                        r.fluid_particles,
                        r.wall_particles,
                        r.threads,
                        r.ms_per_step,
                        r.neighbours_ms,
                        r.assembly_ms,
                        r.solve_ms,
                        r.preconditioner_ms,
                        r.rest_ms,
                        r.mean_poisson_iterations,
                        r.particle_steps_per_s,
                        r.cpu_s_per_particle_step * 1e6,
                        r.peak_bytes_per_particle
                    );
                }
            }
            Ok(())
        }
    }
}
