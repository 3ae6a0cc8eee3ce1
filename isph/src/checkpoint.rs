//! Checkpoints: the whole state of a run, written at a chosen interval of simulated time and when
//! a run stops unstable, so that `isph run --resume <checkpoint>` continues it.
//!
//! A checkpoint is JSON (serde_json with exact float round-trip), holding the scene, every
//! particle array the next step reads, the step counters and the run's histories. Resuming
//! rebuilds the particles from the scene (walls, masses, lattice density), checks that their
//! number matches, and overwrites the state, so a resumed run takes the same steps as an
//! uninterrupted one and ends in the same state, bit for bit (tested in `isph/tests/cli.rs`).

use crate::geometry::Vec2;
use crate::output::{self, OutputError};
use crate::scene::Scene;
use crate::simulation::{SimError, Simulation, StageTimes};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Format number of the checkpoint file; a reader refuses any other.
pub const FORMAT: u32 = 1;

/// The state of a `Simulation` that a step carries to the next.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SimState {
    /// [s]
    pub time_s: f64,
    pub steps: u64,
    /// Largest fluid acceleration of the last step [m/s^2].
    pub last_a_max: f64,
    /// Largest kinematic viscosity of the last step [m^2/s].
    pub last_nu_max: f64,
    pub n_particles: usize,
    pub n_fluid: usize,
    /// [m]
    pub pos: Vec<[f64; 2]>,
    /// [m/s]
    pub vel: Vec<[f64; 2]>,
    /// [Pa]
    pub pressure: Vec<f64>,
    /// [kg/m^3]
    pub kernel_density: Vec<f64>,
    /// [kg/m^3]
    pub density: Vec<f64>,
    pub free_surface: Vec<bool>,
    pub wall_dry: Vec<bool>,
    pub stage_seconds: StageTimes,
    /// Rest density of the wall particles, which follows the phases next to them in a
    /// multi-phase scene [kg/m^3]; empty for one phase.
    #[serde(default)]
    pub wall_rest_density: Vec<f64>,
    /// The AMG hierarchy the Poisson solve keeps from step to step (`pressure::KeptHierarchy`),
    /// so that a resumed run preconditions its next steps as the uninterrupted run does; absent
    /// without one (and in checkpoints written before it was kept: the next step builds one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson_amg: Option<crate::pressure::KeptHierarchyState>,
}

/// The run loop's counters and histories (see `run::run_with`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RunState {
    pub mass_initial_kg_per_m: f64,
    pub front_rows: Vec<Vec<f64>>,
    /// t, then x_min, x_max, y_max and thickness of each phase (multi-phase scenes).
    #[serde(default)]
    pub phase_rows: Vec<Vec<f64>>,
    /// t, then the free-surface elevation at each of `output.gauges_x_m` [m].
    #[serde(default)]
    pub gauge_rows: Vec<Vec<f64>>,
    /// t, then the pressure at each of `output.pressure_probes_m` [Pa].
    #[serde(default)]
    pub probe_rows: Vec<Vec<f64>>,
    /// t, then the pressure and viscous force on each wall segment [N/m] (`output.wall_forces`).
    #[serde(default)]
    pub wall_force_rows: Vec<Vec<f64>>,
    /// The loads after the step before the next history time, taken when the run foresaw that
    /// the next step reaches it; the row there is their mean with its own (`StepLoads::mean_with`).
    #[serde(default)]
    pub pending_loads: Option<crate::loads::StepLoads>,
    /// Where and when the front stopped, once `output.arrest` found it.
    #[serde(default)]
    pub arrest: Option<crate::arrest::Arrest>,
    pub density_error_rows: Vec<Vec<f64>>,
    pub step_rows: Vec<Vec<f64>>,
    /// Written VTU files by time.
    pub pvd: Vec<(f64, String)>,
    pub limiters: BTreeMap<String, u64>,
    pub poisson_iterations_sum: usize,
    pub poisson_iterations_max: usize,
    pub poisson_not_converged: u64,
    pub viscous_iterations_sum: usize,
    pub viscous_iterations_max: usize,
    pub viscous_not_converged: u64,
    /// Largest kinematic viscosity met [m^2/s].
    pub nu_seen: f64,
    /// Smallest and largest step so far [s]; None before the first step.
    pub dt_min_s: Option<f64>,
    pub dt_max_s: f64,
    pub wall_corrections: u64,
    pub max_density_error: f64,
    pub last_density_error: f64,
    /// Index of the next output time.
    pub next_output: usize,
    /// Next history time [s].
    pub next_history_s: f64,
    /// Next checkpoint time [s]; None without checkpoints.
    pub next_checkpoint_s: Option<f64>,
    /// Time of the last checkpoint written [s].
    #[serde(default)]
    pub last_checkpoint_s: Option<f64>,
    /// Wall-clock seconds of the run before this process [s].
    pub wall_time_before_s: f64,
}

/// A checkpoint file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    /// isph version that wrote it.
    pub version: String,
    pub scene: Scene,
    pub sim: SimState,
    pub run: RunState,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("cannot read checkpoint {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path} is not an isph checkpoint: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("checkpoint {path} has format {found}; this isph reads format {FORMAT}")]
    Format { path: PathBuf, found: u32 },
    #[error("checkpoint {path}: {message}")]
    Inconsistent { path: PathBuf, message: String },
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The file name of the checkpoint at time `t`: `checkpoints/t_0.1000.json` under `out`.
pub fn path_at(out: &Path, t: f64) -> PathBuf {
    out.join("checkpoints").join(format!("{}.json", output::time_label(t)))
}

/// The checkpoint a failed run leaves: its last good state.
pub fn last_good_path(out: &Path) -> PathBuf {
    out.join("checkpoints").join("last_good.json")
}

fn v2(v: &[Vec2]) -> Vec<[f64; 2]> {
    v.iter().map(|q| [q.x, q.y]).collect()
}

fn from_v2(v: &[[f64; 2]]) -> Vec<Vec2> {
    v.iter().map(|q| Vec2::new(q[0], q[1])).collect()
}

impl SimState {
    /// The state of `sim`.
    pub fn of(sim: &Simulation) -> Self {
        let p = &sim.particles;
        Self {
            time_s: sim.time,
            steps: sim.steps,
            last_a_max: sim.last_a_max,
            last_nu_max: sim.last_nu_max,
            n_particles: p.len(),
            n_fluid: p.n_fluid,
            pos: v2(&p.pos),
            vel: v2(&p.vel),
            pressure: p.pressure.clone(),
            kernel_density: p.kernel_density.clone(),
            density: p.density.clone(),
            free_surface: p.free_surface.clone(),
            wall_dry: sim.wall_dry().to_vec(),
            stage_seconds: sim.times.clone(),
            wall_rest_density: if p.is_multiphase() {
                p.rest_density[p.n_fluid..].to_vec()
            } else {
                Vec::new()
            },
            poisson_amg: sim.poisson_amg.state(),
        }
    }
}

impl Checkpoint {
    /// Writes the checkpoint atomically (a temporary file, then a rename).
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let json = serde_json::to_vec(self).expect("a checkpoint serialises");
        output::write_atomic(path, &json)
    }

    pub fn read(path: &Path) -> Result<Self, CheckpointError> {
        let text = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        // the format number first, so that an old file gets the right message
        #[derive(Deserialize)]
        struct Head {
            format: u32,
        }
        let head: Head = serde_json::from_slice(&text).map_err(|e| CheckpointError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        if head.format != FORMAT {
            return Err(CheckpointError::Format {
                path: path.to_path_buf(),
                found: head.format,
            });
        }
        let c: Checkpoint = serde_json::from_slice(&text).map_err(|e| CheckpointError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        c.scene.validate()?;
        Ok(c)
    }

    /// Rebuilds the simulation of this checkpoint: particles from the scene, then the saved state.
    pub fn restore(&self, path: &Path) -> Result<Simulation, CheckpointError> {
        let mut sim = Simulation::new(self.scene.clone())?;
        let s = &self.sim;
        let n = sim.particles.len();
        let bad = |message: String| CheckpointError::Inconsistent {
            path: path.to_path_buf(),
            message,
        };
        if s.n_particles != n || s.n_fluid != sim.particles.n_fluid {
            return Err(bad(format!(
                "it has {} particles ({} fluid) but its scene makes {} ({} fluid)",
                s.n_particles, s.n_fluid, n, sim.particles.n_fluid
            )));
        }
        let lengths = [
            ("pos", s.pos.len(), n),
            ("vel", s.vel.len(), n),
            ("pressure", s.pressure.len(), n),
            ("kernel_density", s.kernel_density.len(), n),
            ("density", s.density.len(), n),
            ("free_surface", s.free_surface.len(), n),
            ("wall_dry", s.wall_dry.len(), sim.particles.n_wall()),
            (
                "wall_rest_density",
                s.wall_rest_density.len(),
                if sim.particles.is_multiphase() {
                    sim.particles.n_wall()
                } else {
                    0
                },
            ),
        ];
        for (name, got, want) in lengths {
            if got != want {
                return Err(bad(format!("sim.{name} has {got} entries, expected {want}")));
            }
        }
        let finite = s.pos.iter().chain(&s.vel).all(|q| q[0].is_finite() && q[1].is_finite())
            && s.pressure
                .iter()
                .chain(&s.kernel_density)
                .chain(&s.density)
                .chain(&s.wall_rest_density)
                .all(|x| x.is_finite())
            && s.time_s.is_finite()
            && s.time_s >= 0.0;
        if !finite {
            return Err(bad("it holds a non-finite value".into()));
        }
        let positive = s
            .kernel_density
            .iter()
            .chain(&s.density)
            .chain(&s.wall_rest_density)
            .all(|&x| x > 0.0);
        if !positive {
            return Err(bad("it holds a density <= 0".into()));
        }
        // walls never move: their particles must be where the scene puts them
        let nf = sim.particles.n_fluid;
        if let Some(k) = (nf..n).find(|&w| from_v2(&s.pos[w..w + 1])[0] != sim.particles.pos[w]) {
            return Err(bad(format!(
                "wall particle {k} is at {:?}, but its scene puts it at ({}, {})",
                s.pos[k], sim.particles.pos[k].x, sim.particles.pos[k].y
            )));
        }
        if let Some(i) = (0..nf).find(|&i| sim.outside_domain(&from_v2(&s.pos[i..i + 1])[0])) {
            return Err(bad(format!(
                "fluid particle {i} at {:?} is outside the walls' extent",
                s.pos[i]
            )));
        }
        let p = &mut sim.particles;
        p.pos = from_v2(&s.pos);
        p.vel = from_v2(&s.vel);
        p.pressure.clone_from(&s.pressure);
        p.kernel_density.clone_from(&s.kernel_density);
        p.density.clone_from(&s.density);
        p.free_surface.clone_from(&s.free_surface);
        let dx = sim.scene.numerics.dx_m;
        for (k, &r) in s.wall_rest_density.iter().enumerate() {
            let w = p.n_fluid + k;
            p.rest_density[w] = r;
            p.mass[w] = r * dx * dx;
        }
        sim.time = s.time_s;
        sim.steps = s.steps;
        sim.last_a_max = s.last_a_max;
        sim.last_nu_max = s.last_nu_max;
        sim.wall.dry.clone_from(&s.wall_dry);
        sim.times.clone_from(&s.stage_seconds);
        if let Some(kept) = &s.poisson_amg {
            let bad_amg = || bad("sim.poisson_amg is not a consistent AMG hierarchy".into());
            let kept = crate::pressure::KeptHierarchy::from_state(kept).ok_or_else(bad_amg)?;
            if kept.particle.iter().any(|&i| i as usize >= sim.particles.n_fluid) {
                return Err(bad("sim.poisson_amg names a particle that is not fluid".into()));
            }
            sim.poisson_amg = kept;
        }
        sim.nb_star = sim.neighbours_now();
        Ok(sim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pressure::config::PreconditionerKind;

    fn bits(sim: &Simulation) -> Vec<u64> {
        let p = &sim.particles;
        p.pos
            .iter()
            .chain(&p.vel)
            .flat_map(|q| [q.x, q.y])
            .chain(p.pressure.iter().copied())
            .map(f64::to_bits)
            .collect()
    }

    /// The kept AMG hierarchy is state: a run resumed from a checkpoint taken while a hierarchy
    /// built several steps earlier was in use (not at a rebuild) must precondition its next steps
    /// as the uninterrupted run does, and end in the same state, bit for bit.
    #[test]
    fn a_resumed_run_reuses_the_kept_amg_hierarchy_as_the_uninterrupted_run() {
        // 2,000 fluid particles: a hierarchy with coarse levels (more than 300 unknowns)
        let mut scene = crate::bench::scene(2_000, PreconditionerKind::Amg);
        scene.numerics.pressure.amg_max_reuse = 7;
        let mut full = Simulation::new(scene.clone()).unwrap();
        // past the first rebuild, to a step whose successor reuses a hierarchy built earlier
        let mut kept = None;
        for _ in 0..40 {
            full.step(1.0).unwrap();
            kept = full
                .poisson_amg
                .state()
                .filter(|k| full.steps > 8 && k.age > 0 && !k.refresh);
            if kept.is_some() {
                break;
            }
        }
        let kept = kept.expect("a hierarchy kept from an earlier step");
        let ckpt = Checkpoint {
            format: FORMAT,
            version: String::new(),
            scene,
            sim: SimState::of(&full),
            run: RunState::default(),
        };
        let json = serde_json::to_vec(&ckpt).unwrap();
        let back: Checkpoint = serde_json::from_slice(&json).unwrap();
        assert_eq!(back.sim.poisson_amg.as_ref(), Some(&kept));
        let mut resumed = back.restore(Path::new("test.json")).unwrap();
        let (mut reused, mut rebuilt) = (0, 0);
        for _ in 0..12 {
            let a = full.step(1.0).unwrap().projection;
            let b = resumed.step(1.0).unwrap().projection;
            assert_eq!(a.amg_reused, b.amg_reused);
            assert_eq!(a.solve.iterations, b.solve.iterations);
            assert!(a.solve.converged);
            if a.amg_reused {
                reused += 1;
            } else {
                rebuilt += 1;
            }
        }
        assert!(reused > 0 && rebuilt > 0, "reused {reused}, rebuilt {rebuilt}");
        assert!(
            bits(&full) == bits(&resumed),
            "the resumed run left the uninterrupted one"
        );
        // without the stored hierarchy (an older checkpoint) the resumed run rebuilds at once
        let mut old = ckpt.clone();
        old.sim.poisson_amg = None;
        let mut from_old = old.restore(Path::new("old.json")).unwrap();
        assert!(!from_old.step(1.0).unwrap().projection.amg_reused);
    }
}
