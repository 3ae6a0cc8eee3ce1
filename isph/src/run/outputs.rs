//! What a run writes while it runs and when it ends: the histories (`front.csv`, `phases.csv`,
//! `gauges.csv`, `pressure_probes.csv`, `wall_forces.csv`, `density_error.csv`, `steps.csv`), the free surface and the particle fields at
//! the output times, and checkpoints. Every file is written whole or not at all
//! (`output::write_atomic`).

use crate::checkpoint::{Checkpoint, RunState, SimState};
use crate::diagnostics;
use crate::loads;
use crate::output::{self, ExtraField, OutputError};
use crate::scene::Scene;
use crate::simulation::Simulation;
use crate::surface;
use std::path::Path;
use std::time::Instant;

/// The free surface of the current state (the colour function's 0.5 isoline).
pub fn surface_lines(sim: &Simulation) -> Vec<Vec<crate::geometry::Vec2>> {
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

/// The output directory of a run and the wall clock of this process.
pub struct RunOutputs<'a> {
    pub out: &'a Path,
    pub wall_start: Instant,
    /// The wall segment of each wall particle, when the scene writes wall forces (the wall
    /// particles do not move, so this is found once).
    pub wall_segments: Option<loads::WallSegments>,
}

impl<'a> RunOutputs<'a> {
    pub fn new(out: &'a Path, sim: &Simulation) -> Self {
        RunOutputs {
            out,
            wall_start: Instant::now(),
            wall_segments: sim
                .scene
                .output
                .wall_forces
                .then(|| loads::WallSegments::new(&sim.walls, &sim.particles)),
        }
    }

    /// Whether the scene asks for probes or wall forces.
    pub fn wants_loads(&self, sim: &Simulation) -> bool {
        !sim.scene.output.pressure_probes_m.is_empty() || sim.scene.output.wall_forces
    }

    /// The probe pressures and wall forces of the present state, None when the scene asks for
    /// neither.
    pub fn loads_now(&self, sim: &Simulation) -> Option<loads::StepLoads> {
        if !self.wants_loads(sim) {
            return None;
        }
        let out = &sim.scene.output;
        let probes_pa = if out.pressure_probes_m.is_empty() {
            Vec::new()
        } else {
            loads::probe_pressures(
                &sim.particles,
                &sim.kernel,
                sim.periodic,
                &sim.probe_dry(),
                &out.pressure_probes_m,
            )
        };
        let wall_forces_n_m = match &self.wall_segments {
            Some(seg) => {
                let pressure = loads::wall_pressure_forces(&sim.particles, &sim.nb_star);
                loads::wall_force_values(seg, &pressure, &sim.viscous_wall_force)
            }
            None => Vec::new(),
        };
        Some(loads::StepLoads {
            step: sim.steps,
            probes_pa,
            wall_forces_n_m,
        })
    }

    /// Appends the present state to the histories of `st`; returns the seconds the probes and
    /// wall forces took (0 when the scene asks for neither).
    pub fn record(&self, sim: &Simulation, st: &mut RunState) -> f64 {
        let dx = sim.scene.numerics.dx_m;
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
        let loads_start = Instant::now();
        if let Some(now) = self.loads_now(sim) {
            let row = now.mean_with(st.pending_loads.take());
            if !sim.scene.output.pressure_probes_m.is_empty() {
                st.probe_rows
                    .push(std::iter::once(sim.time).chain(row.probes_pa).collect());
            }
            if sim.scene.output.wall_forces {
                st.wall_force_rows
                    .push(std::iter::once(sim.time).chain(row.wall_forces_n_m).collect());
            }
        }
        let loads_s = if self.wants_loads(sim) {
            loads_start.elapsed().as_secs_f64()
        } else {
            0.0
        };
        st.density_error_rows.push(vec![
            sim.time,
            e_in,
            e_all,
            e_max,
            diagnostics::kinetic_energy(&sim.particles),
        ]);
        loads_s
    }

    /// Writes `fields/<label>.vtu` (particles with speed and, for a viscous scene, viscosity,
    /// shear rate and turbulence parameter); returns the file name.
    pub fn write_fields(&self, sim: &Simulation, label: &str) -> Result<String, OutputError> {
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
        output::write_vtu(&self.out.join("fields").join(&file), &sim.particles, &extra)?;
        Ok(file)
    }

    /// The free surface and the fields at output time `t` [s]; the fields join `pvd`.
    pub fn write_outputs(&self, sim: &Simulation, t: f64, pvd: &mut Vec<(f64, String)>) -> Result<(), OutputError> {
        let label = output::time_label(t);
        if sim.scene.output.surface {
            let lines = surface_lines(sim);
            output::write_surface(&self.out.join("surface").join(format!("{label}.csv")), &lines)?;
        }
        if sim.scene.output.vtu {
            let file = self.write_fields(sim, &label)?;
            pvd.push((t, file));
            output::write_pvd(&self.out.join("fields").join("fields.pvd"), pvd)?;
        }
        Ok(())
    }

    /// Writes the whole state of the run to `path`.
    pub fn checkpoint(&self, sim: &Simulation, st: &RunState, path: &Path) -> Result<(), OutputError> {
        let mut run = st.clone();
        run.wall_time_before_s += self.wall_start.elapsed().as_secs_f64();
        Checkpoint {
            format: crate::checkpoint::FORMAT,
            version: env!("CARGO_PKG_VERSION").into(),
            scene: sim.scene.clone(),
            sim: SimState::of(sim),
            run,
        }
        .write(path)
    }

    /// Writes every history of `st`.
    pub fn write_histories(&self, sim: &Simulation, st: &RunState) -> Result<(), OutputError> {
        let out = self.out;
        output::write_csv(&out.join("front.csv"), &["t_s", "x_front_m"], &st.front_rows)?;
        if sim.particles.is_multiphase() {
            let header = phase_header(&sim.scene);
            output::write_csv(&out.join("phases.csv"), &header, &st.phase_rows)?;
        }
        if !sim.scene.output.gauges_x_m.is_empty() {
            let header = gauge_header(&sim.scene.output.gauges_x_m);
            output::write_csv(&out.join("gauges.csv"), &header, &st.gauge_rows)?;
        }
        if !sim.scene.output.pressure_probes_m.is_empty() {
            let header = loads::probe_header(sim.scene.output.pressure_probes_m.len());
            output::write_csv(&out.join("pressure_probes.csv"), &header, &st.probe_rows)?;
        }
        if let Some(seg) = &self.wall_segments {
            let header = seg.header();
            output::write_csv(&out.join("wall_forces.csv"), &header, &st.wall_force_rows)?;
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
        )
    }
}
