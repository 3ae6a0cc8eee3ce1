//! Benchmarks. `measure`: one time step at growing particle counts, a dam break in a tank (the
//! Koshizuka & Oka geometry) scaled so that it holds about N fluid particles. `measure_scene`:
//! a scene file's own run under a chosen viscous time integration (explicit or implicit), with
//! the wall time of every stage (issue 3: the mud dam break at the paper's resolution).

use crate::scene::{PreconditionerKind, Scene, ViscosityMode};
use crate::simulation::{Simulation, StageTimes};
use std::time::Instant;

/// CPU time of this process so far, user plus system, all threads [s]; NaN where unknown.
pub fn cpu_seconds() -> f64 {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: getrusage writes into the zeroed struct it is given
        let mut u: libc::rusage = unsafe { std::mem::zeroed() };
        if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } == 0 {
            let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
            return t(u.ru_utime) + t(u.ru_stime);
        }
    }
    f64::NAN
}

/// Peak resident memory of this process so far [bytes] (VmHWM of /proc/self/status); NaN where
/// unknown.
pub fn peak_resident_bytes() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb * 1024.0)
}

/// One row of the benchmark table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    pub preconditioner: PreconditionerKind,
    pub fluid_particles: usize,
    pub wall_particles: usize,
    pub threads: usize,
    pub steps: u64,
    pub ms_per_step: f64,
    pub neighbours_ms: f64,
    pub assembly_ms: f64,
    pub solve_ms: f64,
    /// Building the preconditioner (part of `solve_ms`).
    pub preconditioner_ms: f64,
    pub rest_ms: f64,
    pub mean_poisson_iterations: f64,
    pub particle_steps_per_s: f64,
    /// CPU time of all threads per fluid particle and step [s].
    pub cpu_s_per_particle_step: f64,
    /// Peak resident memory of the process after this size, per particle (fluid and wall)
    /// [bytes]; sizes run in increasing order, so it is this size's.
    pub peak_bytes_per_particle: f64,
}

/// The benchmark scene: a 1 x 2 column in a 4 x 4 tank at spacing 1/sqrt(N/2).
pub fn scene(n_target: usize, preconditioner: PreconditionerKind) -> Scene {
    let dx = (2.0 / n_target as f64).sqrt();
    let text = format!(
        r#"
name = "bench_{n_target}"
[numerics]
dx_m = {dx}
t_end_s = 1.0
time_step = {{ mode = "adaptive", dt_max_s = 0.01 }}
[fluid]
density_kg_m3 = 1000.0
rheology = {{ model = "inviscid" }}
regions = [{{ shape = "rectangle", x_min_m = 0.0, x_max_m = 1.0, y_min_m = 0.0, y_max_m = 2.0 }}]
[[walls]]
points_m = [[0.0, 4.0], [0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]
solid_side = "right"
[output]
times_s = []
"#
    );
    let mut scene = Scene::from_toml_str(&text).expect("benchmark scene is valid");
    scene.numerics.pressure.preconditioner = preconditioner;
    scene
}

/// Runs `steps` steps (after `warmup` untimed ones) and reports the mean cost per step.
pub fn measure(n_target: usize, preconditioner: PreconditionerKind, warmup: u64, steps: u64) -> BenchRow {
    let mut sim = Simulation::new(scene(n_target, preconditioner)).expect("benchmark scene has fluid");
    for _ in 0..warmup {
        sim.step(1.0).expect("benchmark step");
    }
    let before = sim.times.clone();
    let mut iters = 0usize;
    let (t0, cpu0) = (Instant::now(), cpu_seconds());
    for _ in 0..steps {
        iters += sim.step(1.0).expect("benchmark step").projection.solve.iterations;
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let d = |a: f64, b: f64| (a - b) * 1e3 / steps as f64;
    let ms = wall * 1e3 / steps as f64;
    let stage = |name: &str| d(sim.times.get(name), before.get(name));
    let neighbours_ms = stage("neighbours_start") + stage("neighbours") + stage("shifting.neighbours");
    let assembly_ms = stage("projection.poisson_assembly");
    let solve_ms = stage("projection.poisson_solve");
    let preconditioner_ms = stage("projection.poisson_preconditioner");
    BenchRow {
        preconditioner,
        fluid_particles: sim.particles.n_fluid,
        wall_particles: sim.particles.n_wall(),
        threads: rayon::current_num_threads(),
        steps,
        ms_per_step: ms,
        neighbours_ms,
        assembly_ms,
        solve_ms,
        preconditioner_ms,
        rest_ms: ms - neighbours_ms - assembly_ms - solve_ms,
        mean_poisson_iterations: iters as f64 / steps as f64,
        particle_steps_per_s: sim.particles.n_fluid as f64 / (ms * 1e-3),
        cpu_s_per_particle_step: cpu / (steps as f64 * sim.particles.n_fluid as f64),
        peak_bytes_per_particle: peak_resident_bytes() / sim.particles.len() as f64,
    }
}

/// A scene run under one viscous time integration (`isph bench --scene`).
#[derive(Debug, Clone)]
pub struct SceneBenchRow {
    pub mode: ViscosityMode,
    pub fluid_particles: usize,
    pub steps: u64,
    /// Simulated time reached [s]: the requested end, or less when the wall budget ran out.
    pub simulated_s: f64,
    /// The requested end [s].
    pub t_end_s: f64,
    pub wall_s: f64,
    /// CPU time of all threads [s].
    pub cpu_s: f64,
    pub min_dt_s: f64,
    /// Seconds in each stage.
    pub stages: StageTimes,
    /// The scene's stages in the order of a step.
    pub stage_order: Vec<&'static str>,
    pub mean_viscous_iterations: f64,
    pub mean_poisson_iterations: f64,
}

impl SceneBenchRow {
    /// The timed names of the rows, in step order, each stage followed by its parts.
    pub fn columns(rows: &[SceneBenchRow]) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in rows {
            for name in &r.stage_order {
                let mut names = vec![name.to_string()];
                names.extend(
                    r.stages
                        .0
                        .keys()
                        .filter(|k| k.starts_with(&format!("{name}.")))
                        .cloned(),
                );
                for n in names {
                    if !out.contains(&n) {
                        out.push(n);
                    }
                }
            }
        }
        out
    }

    /// Wall time to `t_end_s` [s], extrapolated at the rate reached when the budget ran out.
    pub fn projected_wall_s(&self) -> f64 {
        if self.simulated_s > 0.0 {
            self.wall_s * self.t_end_s / self.simulated_s
        } else {
            f64::INFINITY
        }
    }

    /// CPU seconds per simulated second.
    pub fn cpu_per_simulated_s(&self) -> f64 {
        self.cpu_s / self.simulated_s
    }

    /// Fluid particle-steps per CPU second (per core).
    pub fn particle_steps_per_cpu_s(&self) -> f64 {
        self.fluid_particles as f64 * self.steps as f64 / self.cpu_s
    }
}

/// Runs `scene` from its start to `t_end_s` [s] with the viscous step `mode`, or until
/// `max_wall_s` [s] of wall time have passed; no outputs are written.
pub fn measure_scene(
    scene: &Scene,
    mode: ViscosityMode,
    t_end_s: f64,
    max_wall_s: f64,
) -> Result<SceneBenchRow, String> {
    let mut scene = scene.clone();
    scene.numerics.viscosity.mode = mode;
    let opts = crate::run::RunOptions {
        dx_m: None,
        t_end_s: Some(t_end_s),
        quiet: true,
    };
    let scene = crate::run::apply_overrides(scene, &opts).map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(scene).map_err(|e| e.to_string())?;
    let (mut min_dt, mut visc_it, mut poisson_it) = (f64::INFINITY, 0usize, 0usize);
    let (t0, cpu0) = (Instant::now(), cpu_seconds());
    while sim.time < t_end_s * (1.0 - 1e-12) && t0.elapsed().as_secs_f64() < max_wall_s {
        let rep = sim.step(t_end_s).map_err(|e| e.to_string())?;
        min_dt = min_dt.min(rep.dt);
        visc_it += rep.viscous.map_or(0, |v| v.iterations);
        poisson_it += rep.projection.solve.iterations;
    }
    let steps = sim.steps.max(1) as f64;
    Ok(SceneBenchRow {
        mode,
        fluid_particles: sim.particles.n_fluid,
        steps: sim.steps,
        simulated_s: sim.time,
        t_end_s,
        wall_s: t0.elapsed().as_secs_f64(),
        cpu_s: cpu_seconds() - cpu0,
        min_dt_s: min_dt,
        stage_order: sim.stages().iter().map(|s| s.name()).collect(),
        stages: sim.times.clone(),
        mean_viscous_iterations: visc_it as f64 / steps,
        mean_poisson_iterations: poisson_it as f64 / steps,
    })
}
