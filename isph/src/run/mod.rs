//! A whole run, as `isph run` does it: the time loop with its output times, histories and
//! checkpoints (here), what it writes (`outputs`) and `summary.json` (`summary`).

pub mod outputs;
pub mod summary;

pub use outputs::{gauge_header, phase_header, surface_lines, RunOutputs};
pub use summary::{PhaseSummary, Summary};

use crate::checkpoint::{Checkpoint, CheckpointError, RunState};
use crate::diagnostics;
use crate::output::{self, OutputError};
use crate::progress::{Progress, StepInfo};
use crate::scene::Scene;
use crate::simulation::{Fault, SimError, Simulation, StepReport};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("{source}; the last good state is in {}", last_good.display())]
    Stopped { source: SimError, last_good: PathBuf },
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

/// Options of a run that are not part of the scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Overrides numerics.dx_m [m].
    pub dx_m: Option<f64>,
    /// Overrides numerics.t_end_s [s].
    pub t_end_s: Option<f64>,
    /// No progress display.
    pub quiet: bool,
}

/// Applies the command-line overrides to a scene and validates the result.
pub fn apply_overrides(mut scene: Scene, opts: &RunOptions) -> Result<Scene, crate::scene::SceneError> {
    if let Some(dx) = opts.dx_m {
        scene.numerics.dx_m = dx;
    }
    if let Some(t) = opts.t_end_s {
        scene.numerics.t_end_s = t;
        scene.output.times_s.retain(|&x| x <= t * (1.0 + 1e-12));
        if let Some(h) = scene.output.history_interval_s {
            scene.output.history_interval_s = Some(h.min(t));
        }
        if let Some(c) = scene.output.checkpoint_interval_s {
            scene.output.checkpoint_interval_s = Some(c.min(t));
        }
        if let Some(h) = scene.vof.as_mut().and_then(|v| v.history_interval_s.as_mut()) {
            *h = h.min(t);
        }
    }
    scene.validate()?;
    Ok(scene)
}

/// Runs a scene to its end time, writing every output into `out`.
pub fn run(scene: Scene, out: &Path) -> Result<Summary, RunError> {
    run_with(scene, out, false).map(|(s, _)| s)
}

/// As `run`, optionally without progress display, also returning the final state.
pub fn run_with(scene: Scene, out: &Path, quiet: bool) -> Result<(Summary, Simulation), RunError> {
    let control = Control {
        quiet,
        ..Control::default()
    };
    execute(Start::Scene(Box::new(scene)), out, &control)
}

/// Continues the run saved in the checkpoint at `path`, writing into `out`.
pub fn resume(path: &Path, out: &Path, control: &Control) -> Result<(Summary, Simulation), RunError> {
    let c = Checkpoint::read(path)?;
    execute(
        Start::Checkpoint {
            checkpoint: Box::new(c),
            path: path.to_path_buf(),
        },
        out,
        control,
    )
}

/// Where a run starts.
pub enum Start {
    /// t = 0 of a scene.
    Scene(Box<Scene>),
    /// A saved state.
    Checkpoint { checkpoint: Box<Checkpoint>, path: PathBuf },
}

/// How a run is driven, beyond its scene.
#[derive(Debug, Clone, Default)]
pub struct Control {
    /// No progress display.
    pub quiet: bool,
    /// A fault to inject (tests of the fault handling).
    pub fault: Option<Fault>,
}

/// Runs from `start` to the scene's end time, writing every output into `out`, and the final
/// state at the end time whatever the output times. Checkpoints are written every
/// `output.checkpoint_interval_s` (and at the end); a run that goes unstable writes its last good
/// state to `checkpoints/last_good.json` and `fields/last_good.vtu`, its histories and its summary,
/// and returns the error.
pub fn execute(start: Start, out: &Path, control: &Control) -> Result<(Summary, Simulation), RunError> {
    let wall_start = Instant::now();
    std::fs::create_dir_all(out).map_err(|source| OutputError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let (mut sim, resumed) = match start {
        Start::Scene(scene) => (Simulation::new(*scene)?, None),
        Start::Checkpoint { checkpoint, path } => {
            let sim = checkpoint.restore(&path)?;
            (sim, Some(checkpoint.run))
        }
    };
    if let Some(f) = control.fault {
        sim.inject_fault(f);
    }
    let io = RunOutputs {
        wall_start,
        ..RunOutputs::new(out, &sim)
    };
    if !control.quiet && resumed.is_none() {
        for w in sim.warnings() {
            eprintln!("{w}");
        }
    }
    let t_end = sim.scene.numerics.t_end_s;
    let history_dt = sim.scene.output.history_interval_s.unwrap_or(t_end / 200.0);
    let checkpoint_dt = sim.scene.output.checkpoint_interval_s;
    let out_times = sim.scene.output.times_s.clone();
    let mut progress = Progress::new(&sim.scene.name, t_end, control.quiet);
    let fresh = resumed.is_none();
    let mut st = match resumed {
        Some(st) => st,
        None => start_state(&sim, &io, history_dt)?,
    };
    let mut status = String::from("completed");
    let mut error: Option<SimError> = None;
    let next_event = |st: &RunState| match out_times.get(st.next_output) {
        Some(&t) => t.min(t_end),
        None => t_end,
    };
    if fresh {
        // (a resumed run has the pending loads of its checkpoint)
        let event = next_event(&st);
        take_pending_loads(&mut sim, &io, &mut st, event, t_end);
    }
    while sim.time < t_end * (1.0 - 1e-12) {
        let rep = match sim.step(next_event(&st)) {
            Ok(r) => r,
            Err(e) => {
                status = format!("failed: {e}");
                error = Some(e);
                break;
            }
        };
        account(&mut st, &sim, &rep);
        if sim.time >= st.next_history_s - 1e-12 * t_end {
            let loads_s = io.record(&sim, &mut st);
            if loads_s > 0.0 {
                // what issue 22 bounds: probes and forces under 2 % of a run
                sim.times.add("outputs.probes_and_wall_forces", loads_s);
            }
            while st.next_history_s <= sim.time + 1e-12 * t_end {
                st.next_history_s += history_dt;
            }
            if let (Some(a), None) = (sim.scene.output.arrest, st.arrest) {
                let front: Vec<(f64, f64)> = st.front_rows.iter().map(|r| (r[0], r[1])).collect();
                st.arrest = crate::arrest::detect(&front, &a);
            }
        }
        if st.next_output < out_times.len() && (sim.time - out_times[st.next_output]).abs() <= 1e-9 * t_end.max(1.0) {
            io.write_outputs(&sim, out_times[st.next_output], &mut st.pvd)?;
            st.next_output += 1;
        }
        let event = next_event(&st);
        take_pending_loads(&mut sim, &io, &mut st, event, t_end);
        if let (Some(cdt), Some(next)) = (checkpoint_dt, st.next_checkpoint_s) {
            if sim.time >= next - 1e-9 * cdt {
                let mut next = next;
                while next <= sim.time + 1e-9 * cdt {
                    next += cdt;
                }
                st.next_checkpoint_s = Some(next);
                st.last_checkpoint_s = Some(sim.time);
                io.checkpoint(&sim, &st, &crate::checkpoint::path_at(out, sim.time))?;
            }
        }
        progress.update(&StepInfo {
            t: sim.time,
            dt: rep.dt,
            limiter: rep.limiter.name(),
            poisson_iterations: rep.projection.solve.iterations,
            particle_steps: sim.steps as f64 * sim.particles.n_fluid as f64,
        });
        if st.arrest.is_some() && sim.scene.output.arrest.is_some_and(|a| a.stop) {
            // the run ends where the front stopped (t_reached_s < t_end_s in summary.json)
            break;
        }
    }
    progress.finish();
    let mut out_times = out_times;
    if error.is_none() {
        write_final_state(&sim, &io, &mut st, &mut out_times)?;
    }
    let mut last_good = None;
    if error.is_some() {
        // the step was rolled back: `sim` holds the last good state
        let path = crate::checkpoint::last_good_path(out);
        io.checkpoint(&sim, &st, &path)?;
        io.write_fields(&sim, "last_good")?;
        last_good = Some(path);
    }
    if st.front_rows.last().map(|r| r[0]) != Some(sim.time) {
        io.record(&sim, &mut st);
    }
    io.write_histories(&sim, &st)?;
    let wall_time = st.wall_time_before_s + io.wall_start.elapsed().as_secs_f64();
    let summary = Summary::of(
        &sim,
        &st,
        status,
        error.as_ref(),
        wall_time,
        out_times,
        last_good.as_ref().map(|p| p.display().to_string()),
    );
    let json = serde_json::to_vec_pretty(&summary).expect("summary serialises");
    output::write_atomic(&out.join("summary.json"), &json)?;
    if let Some(e) = error {
        return Err(RunError::Stopped {
            source: e,
            last_good: last_good.expect("written above"),
        });
    }
    Ok((summary, sim))
}

/// The final state of a completed run, whatever the scene's output times: the free surface and
/// fields at t_end unless an output time was there already (the time joins `out_times`), and a
/// checkpoint at t_end when the scene asks for checkpoints.
fn write_final_state(
    sim: &Simulation,
    io: &RunOutputs,
    st: &mut RunState,
    out_times: &mut Vec<f64>,
) -> Result<(), OutputError> {
    let t_end = sim.scene.numerics.t_end_s;
    let at_end = |t: f64| (sim.time - t).abs() <= 1e-9 * t_end.max(1.0);
    if !out_times.last().is_some_and(|&t| at_end(t)) {
        // a run resumed from its final checkpoint has written the final state already
        if !st.pvd.last().is_some_and(|p| at_end(p.0)) {
            io.write_outputs(sim, sim.time, &mut st.pvd)?;
        }
        out_times.push(sim.time);
    }
    if sim.scene.output.checkpoint_interval_s.is_some() && !st.last_checkpoint_s.is_some_and(at_end) {
        st.last_checkpoint_s = Some(sim.time);
        io.checkpoint(sim, st, &crate::checkpoint::path_at(io.out, sim.time))?;
    }
    Ok(())
}

/// Takes the loads of the present state into `st.pending_loads` when the next step, which ends
/// no later than `event` [s], will reach the next history time: its row is then the mean of
/// both steps' loads (`loads::StepLoads::mean_with`). Called before a checkpoint is written,
/// which carries them, so a resumed run writes the rows an uninterrupted one does.
fn take_pending_loads(sim: &mut Simulation, io: &RunOutputs, st: &mut RunState, event: f64, t_end: f64) {
    if !io.wants_loads(sim) || sim.time >= t_end * (1.0 - 1e-12) {
        return;
    }
    let started = Instant::now();
    // the step `Simulation::step` will take, and the test the loop makes after it
    let t_next = sim.time + sim.next_dt(event).0;
    if t_next >= st.next_history_s - 1e-12 * t_end {
        st.pending_loads = io.loads_now(sim);
    }
    sim.times
        .add("outputs.probes_and_wall_forces", started.elapsed().as_secs_f64());
}

/// The counters of a run starting at t = 0: the first history rows, and the outputs due at 0.
fn start_state(sim: &Simulation, io: &RunOutputs, history_dt: f64) -> Result<RunState, OutputError> {
    let out_times = &sim.scene.output.times_s;
    let mut st = RunState {
        mass_initial_kg_per_m: sim.particles.fluid_mass(),
        nu_seen: sim.last_nu_max,
        last_density_error: diagnostics::density_error(&sim.particles).0,
        next_checkpoint_s: sim.scene.output.checkpoint_interval_s,
        ..RunState::default()
    };
    io.record(sim, &mut st);
    st.next_history_s = history_dt;
    while st.next_output < out_times.len() && out_times[st.next_output] <= 1e-12 {
        io.write_outputs(sim, 0.0, &mut st.pvd)?;
        st.next_output += 1;
    }
    Ok(st)
}

/// Adds what step `rep` did to the run's counters and `steps.csv`.
fn account(st: &mut RunState, sim: &Simulation, rep: &StepReport) {
    *st.limiters.entry(rep.limiter.name().to_string()).or_default() += 1;
    st.step_rows.push(vec![
        sim.time,
        rep.dt,
        rep.limiter as u8 as f64,
        rep.projection.solve.iterations as f64,
        rep.projection.solve.relative_residual,
        rep.projection.free_surface as f64,
        rep.wall_corrections as f64,
        rep.viscous.map_or(0.0, |v| v.iterations as f64),
    ]);
    if let Some(v) = rep.viscous {
        st.viscous_iterations_sum += v.iterations;
        st.viscous_iterations_max = st.viscous_iterations_max.max(v.iterations);
        st.viscous_not_converged += (!v.converged) as u64;
    }
    st.nu_seen = st.nu_seen.max(sim.last_nu_max);
    st.poisson_iterations_sum += rep.projection.solve.iterations;
    st.poisson_iterations_max = st.poisson_iterations_max.max(rep.projection.solve.iterations);
    st.poisson_not_converged += (!rep.projection.solve.converged) as u64;
    st.dt_min_s = Some(st.dt_min_s.map_or(rep.dt, |d| d.min(rep.dt)));
    st.dt_max_s = st.dt_max_s.max(rep.dt);
    st.wall_corrections += rep.wall_corrections as u64;
    let (e_in, _, _) = diagnostics::density_error(&sim.particles);
    st.last_density_error = e_in;
    st.max_density_error = st.max_density_error.max(e_in);
}

/// The default output directory of a scene: `runs/<scene name>`.
pub fn default_out(scene: &Scene) -> PathBuf {
    PathBuf::from("runs").join(&scene.name)
}
