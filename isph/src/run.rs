//! A whole run: time loop, output times, histories and the summary, as `isph run` does it.

use crate::checkpoint::{Checkpoint, CheckpointError, RunState, SimState};
use crate::diagnostics;
use crate::output::{self, ExtraField, OutputError};
use crate::progress::{Progress, StepInfo};
use crate::scene::Scene;
use crate::simulation::{Fault, SimError, Simulation, StageTimes};
use crate::surface;
use serde::Serialize;
use std::collections::BTreeMap;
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

/// One phase in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseSummary {
    pub name: String,
    /// [kg/m^3]
    pub density_kg_m3: f64,
    pub particles: usize,
    pub mass_kg_per_m: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub solver: String,
    pub version: String,
    pub scene: String,
    pub status: String,
    pub fluid_particles: usize,
    pub wall_particles: usize,
    pub dx_m: f64,
    pub h_m: f64,
    pub kernel: String,
    pub threads: usize,
    pub steps: u64,
    pub t_end_s: f64,
    pub t_reached_s: f64,
    pub wall_time_s: f64,
    pub mean_dt_s: f64,
    pub min_dt_s: f64,
    pub max_dt_s: f64,
    /// Steps limited by each criterion.
    pub dt_limiters: BTreeMap<String, u64>,
    pub mean_poisson_iterations: f64,
    pub max_poisson_iterations: usize,
    pub poisson_not_converged: u64,
    pub poisson_tolerance: f64,
    /// "none" (inviscid), "explicit" or "implicit".
    pub viscous_step: String,
    /// Largest fluid viscosity (apparent + eddy) met in any step [Pa s].
    pub max_viscosity_pa_s: f64,
    /// The explicit viscous limit viscous_number rho h^2 / mu at that viscosity [s] (what an
    /// explicit run would have needed; with `viscous_number` of an adaptive scene, else 0.125).
    pub explicit_viscous_dt_limit_s: Option<f64>,
    pub mean_viscous_iterations: f64,
    pub max_viscous_iterations: usize,
    pub viscous_not_converged: u64,
    /// Eq. (28) over fluid particles off the free surface, at the last step.
    pub final_density_error: f64,
    pub max_density_error: f64,
    pub mass_initial_kg_per_m: f64,
    pub mass_final_kg_per_m: f64,
    pub mass_drift: f64,
    /// Each phase of a multi-phase scene at the end of the run (empty for one phase).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<PhaseSummary>,
    /// Fluid particles outside the walls' extent when the run stopped (0 for a completed run).
    pub particles_lost: usize,
    pub wall_corrections: u64,
    pub particle_steps_per_s: f64,
    pub stage_seconds: StageTimes,
    pub output_times_s: Vec<f64>,
    /// The checkpoint with the last good state of a run that stopped unstable.
    pub last_good_checkpoint: Option<String>,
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

/// The free surface of the current state (the colour function's 0.5 isoline).
fn surface_lines(sim: &Simulation) -> Vec<Vec<crate::geometry::Vec2>> {
    surface::isolines(
        &sim.particles,
        &sim.kernel,
        &sim.walls,
        sim.scene.numerics.dx_m,
        sim.periodic.map(|p| (p.x_min, p.x_max)),
    )
}

/// Columns of `phases.csv`: t_s, then x_min, x_max, y_max and thickness of each phase.
pub fn phase_header(scene: &Scene) -> Vec<String> {
    let mut header = vec!["t_s".to_string()];
    for m in scene.materials() {
        for q in ["x_min_m", "x_max_m", "y_max_m", "thickness_m"] {
            header.push(format!("{}_{q}", m.name));
        }
    }
    header
}

/// Columns of `gauges.csv`: t_s, then `y_surface_x<x>_m` for each gauge.
pub fn gauge_header(gauges_x_m: &[f64]) -> Vec<String> {
    std::iter::once("t_s".to_string())
        .chain(gauges_x_m.iter().map(|x| format!("y_surface_x{x}_m")))
        .collect()
}

/// How a run is driven, beyond its scene.
#[derive(Debug, Clone, Default)]
pub struct Control {
    /// No progress display.
    pub quiet: bool,
    /// A fault to inject (tests of the fault handling).
    pub fault: Option<Fault>,
}

/// Runs from `start` to the scene's end time, writing every output into `out`. Checkpoints are
/// written every `output.checkpoint_interval_s`; a run that goes unstable writes its last good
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
    let t_end = sim.scene.numerics.t_end_s;
    let dx = sim.scene.numerics.dx_m;
    let history_dt = sim.scene.output.history_interval_s.unwrap_or(t_end / 200.0);
    let checkpoint_dt = sim.scene.output.checkpoint_interval_s;
    let out_times = sim.scene.output.times_s.clone();
    let mut progress = Progress::new(&sim.scene.name, t_end, control.quiet);

    let record = |sim: &Simulation, st: &mut RunState| {
        let (e_in, e_all, e_max) = diagnostics::density_error(&sim.particles);
        st.front_rows.push(vec![
            sim.time,
            diagnostics::front_position(&sim.particles, &sim.nb_star, dx),
        ]);
        if sim.particles.is_multiphase() {
            let mut row = vec![sim.time];
            for k in 0..sim.particles.n_phases {
                let e = diagnostics::phase_extent(&sim.particles, &sim.nb_star, k as u8, dx);
                row.extend([e.x_min_m, e.x_max_m, e.y_max_m, e.thickness_m]);
            }
            st.phase_rows.push(row);
        }
        if !sim.scene.output.gauges_x_m.is_empty() {
            let lines = surface_lines(sim);
            let mut row = vec![sim.time];
            row.extend(
                sim.scene
                    .output
                    .gauges_x_m
                    .iter()
                    .map(|&x| surface::elevation_at(&lines, x)),
            );
            st.gauge_rows.push(row);
        }
        st.density_error_rows.push(vec![
            sim.time,
            e_in,
            e_all,
            e_max,
            diagnostics::kinetic_energy(&sim.particles),
        ]);
    };
    let write_fields = |sim: &Simulation, label: &str| -> Result<String, OutputError> {
        let file = format!("{label}.vtu");
        let speed: Vec<f64> = sim.particles.vel.iter().map(|v| v.norm()).collect();
        let mut extra = vec![ExtraField {
            name: "speed",
            values: &speed,
        }];
        // viscous fields on fluid particles, zero on walls
        let visc = sim.viscous_fields_now();
        let pad = |f: &[f64]| {
            let mut v = f.to_vec();
            v.resize(sim.particles.len(), 0.0);
            v
        };
        let (mu, gamma, tp) = match &visc {
            Some(f) => (
                pad(&f.mu[..sim.particles.n_fluid]),
                pad(&f.shear_rate),
                f.turbulence_parameter().map(|t| pad(&t)),
            ),
            None => (Vec::new(), Vec::new(), None),
        };
        if visc.is_some() {
            extra.push(ExtraField {
                name: "viscosity_pa_s",
                values: &mu,
            });
            extra.push(ExtraField {
                name: "shear_rate_1_s",
                values: &gamma,
            });
        }
        if let Some(tp) = &tp {
            extra.push(ExtraField {
                name: "turbulence_parameter",
                values: tp,
            });
        }
        output::write_vtu(&out.join("fields").join(&file), &sim.particles, &extra)?;
        Ok(file)
    };
    let write_outputs = |sim: &Simulation, t: f64, pvd: &mut Vec<(f64, String)>| -> Result<(), OutputError> {
        let label = output::time_label(t);
        if sim.scene.output.surface {
            let lines = surface_lines(sim);
            output::write_surface(&out.join("surface").join(format!("{label}.csv")), &lines)?;
        }
        if sim.scene.output.vtu {
            let file = write_fields(sim, &label)?;
            pvd.push((t, file));
            output::write_pvd(&out.join("fields").join("fields.pvd"), pvd)?;
        }
        Ok(())
    };
    let checkpoint = |sim: &Simulation, st: &RunState, path: &Path| -> Result<(), OutputError> {
        let mut run = st.clone();
        run.wall_time_before_s += wall_start.elapsed().as_secs_f64();
        Checkpoint {
            format: crate::checkpoint::FORMAT,
            version: env!("CARGO_PKG_VERSION").into(),
            scene: sim.scene.clone(),
            sim: SimState::of(sim),
            run,
        }
        .write(path)
    };

    let mut st = match resumed {
        Some(st) => st,
        None => {
            let mut st = RunState {
                mass_initial_kg_per_m: sim.particles.fluid_mass(),
                nu_seen: sim.last_nu_max,
                last_density_error: diagnostics::density_error(&sim.particles).0,
                next_checkpoint_s: checkpoint_dt,
                ..RunState::default()
            };
            record(&sim, &mut st);
            st.next_history_s = history_dt;
            while st.next_output < out_times.len() && out_times[st.next_output] <= 1e-12 {
                write_outputs(&sim, 0.0, &mut st.pvd)?;
                st.next_output += 1;
            }
            st
        }
    };
    let mut status = String::from("completed");
    let mut error: Option<SimError> = None;
    while sim.time < t_end * (1.0 - 1e-12) {
        let mut event = t_end;
        if st.next_output < out_times.len() {
            event = event.min(out_times[st.next_output]);
        }
        let rep = match sim.step(event) {
            Ok(r) => r,
            Err(e) => {
                status = format!("failed: {e}");
                error = Some(e);
                break;
            }
        };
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
        if sim.time >= st.next_history_s - 1e-12 * t_end {
            record(&sim, &mut st);
            while st.next_history_s <= sim.time + 1e-12 * t_end {
                st.next_history_s += history_dt;
            }
        }
        if st.next_output < out_times.len() && (sim.time - out_times[st.next_output]).abs() <= 1e-9 * t_end.max(1.0) {
            write_outputs(&sim, out_times[st.next_output], &mut st.pvd)?;
            st.next_output += 1;
        }
        if let (Some(cdt), Some(next)) = (checkpoint_dt, st.next_checkpoint_s) {
            if sim.time >= next - 1e-9 * cdt {
                let mut next = next;
                while next <= sim.time + 1e-9 * cdt {
                    next += cdt;
                }
                st.next_checkpoint_s = Some(next);
                checkpoint(&sim, &st, &crate::checkpoint::path_at(out, sim.time))?;
            }
        }
        progress.update(&StepInfo {
            t: sim.time,
            dt: rep.dt,
            limiter: rep.limiter.name(),
            poisson_iterations: rep.projection.solve.iterations,
            particle_steps: sim.steps as f64 * sim.particles.n_fluid as f64,
        });
    }
    progress.finish();
    let mut last_good = None;
    if error.is_some() {
        // the step was rolled back: `sim` holds the last good state
        let path = crate::checkpoint::last_good_path(out);
        checkpoint(&sim, &st, &path)?;
        write_fields(&sim, "last_good")?;
        last_good = Some(path);
    }
    if st.front_rows.last().map(|r| r[0]) != Some(sim.time) {
        record(&sim, &mut st);
    }
    output::write_csv(&out.join("front.csv"), &["t_s", "x_front_m"], &st.front_rows)?;
    if sim.particles.is_multiphase() {
        let header = phase_header(&sim.scene);
        output::write_csv(&out.join("phases.csv"), &header, &st.phase_rows)?;
    }
    if !sim.scene.output.gauges_x_m.is_empty() {
        let header = gauge_header(&sim.scene.output.gauges_x_m);
        output::write_csv(&out.join("gauges.csv"), &header, &st.gauge_rows)?;
    }
    output::write_csv(
        &out.join("steps.csv"),
        &[
            "t_s",
            "dt_s",
            "limiter",
            "poisson_iterations",
            "poisson_relative_residual",
            "free_surface_particles",
            "wall_corrections",
            "viscous_iterations",
        ],
        &st.step_rows,
    )?;
    output::write_csv(
        &out.join("density_error.csv"),
        &[
            "t_s",
            "density_error",
            "density_error_all_fluid",
            "density_error_max",
            "kinetic_energy_j_per_m",
        ],
        &st.density_error_rows,
    )?;
    let wall_time = st.wall_time_before_s + wall_start.elapsed().as_secs_f64();
    let steps = sim.steps.max(1);
    let mass0 = st.mass_initial_kg_per_m;
    let nu_seen = st.nu_seen;
    let summary = Summary {
        solver: "isph".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        scene: sim.scene.name.clone(),
        status,
        fluid_particles: sim.particles.n_fluid,
        wall_particles: sim.particles.n_wall(),
        dx_m: dx,
        h_m: sim.kernel.h,
        kernel: format!("{:?}", sim.kernel.kind),
        threads: rayon::current_num_threads(),
        steps: sim.steps,
        t_end_s: t_end,
        t_reached_s: sim.time,
        wall_time_s: wall_time,
        mean_dt_s: sim.time / steps as f64,
        min_dt_s: st.dt_min_s.unwrap_or(0.0),
        max_dt_s: st.dt_max_s,
        dt_limiters: st.limiters.clone(),
        mean_poisson_iterations: st.poisson_iterations_sum as f64 / steps as f64,
        max_poisson_iterations: st.poisson_iterations_max,
        poisson_not_converged: st.poisson_not_converged,
        poisson_tolerance: sim.scene.numerics.pressure.tolerance,
        viscous_step: match &sim.viscous {
            None => "none",
            Some(v) if v.implicit => "implicit",
            Some(_) => "explicit",
        }
        .into(),
        max_viscosity_pa_s: nu_seen * sim.particles.min_rest_density(),
        explicit_viscous_dt_limit_s: sim.viscous.as_ref().map(|_| {
            let number = match sim.scene.numerics.time_step {
                crate::scene::TimeStep::Adaptive { viscous_number, .. } => viscous_number,
                crate::scene::TimeStep::Fixed { .. } => crate::timestep::DEFAULT_VISCOUS_NUMBER,
            };
            number * sim.kernel.h * sim.kernel.h / nu_seen.max(1e-300)
        }),
        mean_viscous_iterations: st.viscous_iterations_sum as f64 / steps as f64,
        max_viscous_iterations: st.viscous_iterations_max,
        viscous_not_converged: st.viscous_not_converged,
        final_density_error: st.last_density_error,
        max_density_error: st.max_density_error,
        mass_initial_kg_per_m: mass0,
        mass_final_kg_per_m: sim.particles.fluid_mass(),
        mass_drift: (sim.particles.fluid_mass() - mass0) / mass0,
        phases: if sim.particles.is_multiphase() {
            let masses = sim.particles.phase_masses();
            let counts = sim.particles.phase_counts();
            sim.scene
                .materials()
                .iter()
                .enumerate()
                .map(|(k, m)| PhaseSummary {
                    name: m.name.to_string(),
                    density_kg_m3: m.density_kg_m3,
                    particles: counts[k],
                    mass_kg_per_m: masses[k],
                })
                .collect()
        } else {
            Vec::new()
        },
        // a run stops at the first escape, so only a failed run can have lost particles
        particles_lost: match &error {
            Some(SimError::Escaped { count, .. }) => *count,
            _ => 0,
        },
        wall_corrections: st.wall_corrections,
        particle_steps_per_s: sim.steps as f64 * sim.particles.n_fluid as f64 / sim.times.total().max(1e-12),
        stage_seconds: sim.times.clone(),
        output_times_s: out_times,
        last_good_checkpoint: last_good.as_ref().map(|p| p.display().to_string()),
    };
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

/// The default output directory of a scene: `runs/<scene name>`.
pub fn default_out(scene: &Scene) -> PathBuf {
    PathBuf::from("runs").join(&scene.name)
}
