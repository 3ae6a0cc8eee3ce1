//! `summary.json`: what ran and how it went, built from the final state and the run's counters.

use crate::checkpoint::RunState;
use crate::simulation::{SimError, Simulation, StageTimes};
use serde::Serialize;
use std::collections::BTreeMap;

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
    /// With `output.arrest`: the furthest front position of the window in which the front
    /// stopped [m] (`arrest::detect`); None if it did not stop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runout_m: Option<f64>,
    /// With `output.arrest`: when the front stopped [s]; None if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arrest_time_s: Option<f64>,
}

impl Summary {
    /// The summary of `sim` after a run with counters `st`, ending with `status` (and `error`,
    /// if it stopped), `wall_time_s` [s] of wall time in all, its output times and the
    /// checkpoint of its last good state.
    pub fn of(
        sim: &Simulation,
        st: &RunState,
        status: String,
        error: Option<&SimError>,
        wall_time_s: f64,
        output_times_s: Vec<f64>,
        last_good_checkpoint: Option<String>,
    ) -> Self {
        let steps = sim.steps.max(1);
        let mass0 = st.mass_initial_kg_per_m;
        let nu_seen = st.nu_seen;
        Summary {
            solver: "isph".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            scene: sim.scene.name.clone(),
            status,
            fluid_particles: sim.particles.n_fluid,
            wall_particles: sim.particles.n_wall(),
            dx_m: sim.scene.numerics.dx_m,
            h_m: sim.kernel.h,
            kernel: format!("{:?}", sim.kernel.kind),
            threads: rayon::current_num_threads(),
            steps: sim.steps,
            t_end_s: sim.scene.numerics.t_end_s,
            t_reached_s: sim.time,
            wall_time_s,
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
                    crate::timestep::TimeStep::Adaptive { viscous_number, .. } => viscous_number,
                    crate::timestep::TimeStep::Fixed { .. } => crate::timestep::DEFAULT_VISCOUS_NUMBER,
                };
                let stiffness = sim.viscous.as_ref().map_or(1.0, |v| v.operator.explicit_stiffness());
                number * sim.kernel.h * sim.kernel.h / (nu_seen * stiffness).max(1e-300)
            }),
            mean_viscous_iterations: st.viscous_iterations_sum as f64 / steps as f64,
            max_viscous_iterations: st.viscous_iterations_max,
            viscous_not_converged: st.viscous_not_converged,
            final_density_error: st.last_density_error,
            max_density_error: st.max_density_error,
            mass_initial_kg_per_m: mass0,
            mass_final_kg_per_m: sim.particles.fluid_mass(),
            mass_drift: (sim.particles.fluid_mass() - mass0) / mass0,
            phases: phases(sim),
            // a run stops at the first escape, so only a failed run can have lost particles
            particles_lost: match error {
                Some(SimError::Escaped { count, .. }) => *count,
                _ => 0,
            },
            wall_corrections: st.wall_corrections,
            particle_steps_per_s: sim.steps as f64 * sim.particles.n_fluid as f64 / sim.times.total().max(1e-12),
            stage_seconds: sim.times.clone(),
            output_times_s,
            last_good_checkpoint,
            runout_m: st.arrest.map(|a| a.runout_m),
            arrest_time_s: st.arrest.map(|a| a.arrest_time_s),
        }
    }
}

/// Each phase of a multi-phase scene at the present state (empty for one phase).
fn phases(sim: &Simulation) -> Vec<PhaseSummary> {
    if !sim.particles.is_multiphase() {
        return Vec::new();
    }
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
}
