//! Time stepping of the divergence-free projection ISPH (paper Sec. 3b). A step is an ordered
//! list of stages (`stages`) built once from what the scene declares (`build`); the loop in
//! `Simulation::step` runs them, times each by its name and checks what each produced.
//!
//! A step is computed into new arrays and committed only if every value is finite, so a run that
//! goes unstable stops with the last good state and a diagnostic.

pub mod build;
pub mod stages;

pub use stages::{Fault, Stage};

use crate::boundary::{WallState, Walls};
use crate::diagnostics;
use crate::geometry::Vec2;
use crate::kernel::{lattice_kernel_sum, Kernel};
use crate::krylov::SolveReport;
use crate::neighbours::{self, Neighbours, PeriodicX};
use crate::particles::Particles;
use crate::pressure::ProjectionReport;
use crate::scene::Scene;
use crate::timestep::{self, FlowState, Limiter};
use crate::viscosity::{ViscousFields, ViscousModel};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

/// Why a run could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(
        "scene `{scene}`: fluid.regions make no fluid particle: they lie entirely inside walls or are thinner than dx"
    )]
    NoFluid { scene: String },
    #[error(
        "unstable at step {step}, t = {time_s:.6} s: particle {particle} has non-finite {quantity} after the {stage}"
    )]
    NonFinite {
        step: u64,
        time_s: f64,
        particle: usize,
        quantity: &'static str,
        /// The stage of the step where the first non-finite value appeared.
        stage: &'static str,
    },
    #[error("time step collapsed at step {step}, t = {time_s:.6} s: dt = {dt_s:.3e} s (limited by {limiter}) is below 1e-6 of the largest step; the flow is blowing up")]
    StepCollapsed {
        step: u64,
        time_s: f64,
        dt_s: f64,
        limiter: &'static str,
    },
    #[error("time step too large at step {step}, t = {time_s:.6} s: the fixed dt = {dt_s:.3e} s gives a Courant number |v|max dt / h = {courant:.2} above {max}; use dt <= {limit_s:.3e} s or an adaptive step")]
    StepTooLarge {
        step: u64,
        time_s: f64,
        dt_s: f64,
        courant: f64,
        max: f64,
        /// The largest fixed step that would have been allowed [s].
        limit_s: f64,
    },
    #[error("unstable at step {step}, t = {time_s:.6} s: particle {particle} moves at {speed_m_s:.3e} m/s after the {stage}, above the {bound_m_s:.3} m/s that a flow driven by gravity across this domain can reach (Simulation::speed_bound_m_s)")]
    TooFast {
        step: u64,
        time_s: f64,
        particle: usize,
        speed_m_s: f64,
        bound_m_s: f64,
        stage: &'static str,
    },
    #[error("particle {particle} escaped the walls at step {step}, t = {time_s:.6} s, position ({x:.4}, {y:.4}) m ({count} particles outside)")]
    Escaped {
        step: u64,
        time_s: f64,
        particle: usize,
        x: f64,
        y: f64,
        /// How many fluid particles were outside.
        count: usize,
    },
}

/// Seconds spent in each stage of the step, by the stage's name (`Stage::name`); a name with a
/// dot is a part of the stage before the dot (`projection.poisson_solve`), already counted in it.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(transparent)]
pub struct StageTimes(pub BTreeMap<String, f64>);

impl StageTimes {
    /// Adds `seconds` to `name`.
    pub fn add(&mut self, name: &str, seconds: f64) {
        // called for every stage of every step: allocate the name only the first time
        match self.0.get_mut(name) {
            Some(s) => *s += seconds,
            None => {
                self.0.insert(name.to_string(), seconds);
            }
        }
    }

    /// Seconds of `name` [s]; 0 for a stage the scene does not have.
    pub fn get(&self, name: &str) -> f64 {
        self.0.get(name).copied().unwrap_or(0.0)
    }

    /// Seconds of all stages (their parts not counted twice) [s].
    pub fn total(&self) -> f64 {
        self.0.iter().filter(|(k, _)| !k.contains('.')).map(|(_, v)| v).sum()
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy)]
pub struct StepReport {
    pub dt: f64,
    pub limiter: Limiter,
    pub projection: ProjectionReport,
    /// The implicit viscous solve, if the scene has one.
    pub viscous: Option<SolveReport>,
    pub wall_corrections: usize,
}

/// The intermediate arrays of one step, passed from stage to stage.
#[derive(Default)]
pub(crate) struct StepState {
    /// [s]
    pub dt: f64,
    /// Neighbours at r_t (viscous scenes).
    pub nb_start: Option<Neighbours>,
    /// Predicted velocity V* of the fluid particles [m/s].
    pub vstar: Vec<Vec2>,
    /// The implicit viscous solve, if any.
    pub viscous: Option<SolveReport>,
    /// Largest kinematic viscosity of the viscous stage [m^2/s].
    pub nu_max: Option<f64>,
    /// Positions at r_t while the particles sit at r* [m].
    pub pos_t: Vec<Vec2>,
    /// Neighbours at r*.
    pub nb: Neighbours,
    pub projection: ProjectionReport,
    /// The new fluid positions [m] and velocities [m/s] of a committing stage.
    pub r: Vec<Vec2>,
    pub v: Vec<Vec2>,
    /// Particles a wall had to correct.
    pub corrections: usize,
    /// Largest fluid acceleration of the step [m/s^2].
    pub a_max: f64,
}

pub struct Simulation {
    pub scene: Scene,
    pub kernel: Kernel,
    pub walls: Walls,
    /// Normals, depths, slip and dry flags of the wall particles.
    pub wall: WallState,
    pub particles: Particles,
    pub periodic: Option<PeriodicX>,
    /// Kernel sum of a full lattice [1/m^2].
    pub lattice_sum: f64,
    pub gravity: Vec2,
    pub time: f64,
    pub steps: u64,
    pub times: StageTimes,
    /// Largest fluid acceleration of the last step [m/s^2].
    pub last_a_max: f64,
    /// The viscous stage, if the scene is viscous.
    pub viscous: Option<ViscousModel>,
    /// Largest kinematic viscosity of the last step [m^2/s] (the rest viscosity at the start).
    pub last_nu_max: f64,
    /// Viscous force of every wall particle on the fluid in the last step [N per m of span]
    /// (`ViscousModel::wall_pair_forces`); empty unless the scene asks for wall forces.
    pub viscous_wall_force: Vec<Vec2>,
    /// How P = 0 at the free surface enters the Poisson equation.
    surface: crate::pressure::poisson::Surface,
    /// The stages of a step, in order.
    stages: Vec<Stage>,
    /// The Poisson solve's AMG hierarchy kept from an earlier step (part of the state).
    pub poisson_amg: crate::pressure::KeptHierarchy,
    /// Neighbours at the last r* (for front and diagnostics).
    pub nb_star: Neighbours,
    /// The fastest a fluid particle may move before the step is taken for a blow-up [m/s]
    /// (`speed_bound`); None where no such bound holds.
    pub speed_bound_m_s: Option<f64>,
    domain_lo: Vec2,
    domain_hi: Vec2,
}

/// What a step writes in place before it can fail: positions (r* between drift and corrector),
/// velocities and positions committed by a stage whose successor may still fail, pressure,
/// densities and surface flags (the projection), the walls' rest density and mass (multi-phase),
/// dry flags and the kept AMG hierarchy. Phases never change, nor masses of one phase, so a failed step restores only
/// these, not a clone of every particle array.
struct Overwritten {
    pos: Vec<Vec2>,
    vel: Vec<Vec2>,
    pressure: Vec<f64>,
    kernel_density: Vec<f64>,
    density: Vec<f64>,
    free_surface: Vec<bool>,
    /// Rest density and mass (multi-phase scenes, whose walls take their fluid's).
    rest_density_mass: Option<(Vec<f64>, Vec<f64>)>,
    dry: Vec<bool>,
    poisson_amg: crate::pressure::SavedHierarchy,
}

impl Overwritten {
    fn save(sim: &Simulation) -> Self {
        let p = &sim.particles;
        Self {
            pos: p.pos.clone(),
            vel: p.vel.clone(),
            pressure: p.pressure.clone(),
            kernel_density: p.kernel_density.clone(),
            density: p.density.clone(),
            free_surface: p.free_surface.clone(),
            rest_density_mass: p.is_multiphase().then(|| (p.rest_density.clone(), p.mass.clone())),
            dry: sim.wall.dry.clone(),
            poisson_amg: sim.poisson_amg.saved(),
        }
    }

    fn restore(self, sim: &mut Simulation) {
        let p = &mut sim.particles;
        p.pos = self.pos;
        p.vel = self.vel;
        p.pressure = self.pressure;
        p.kernel_density = self.kernel_density;
        p.density = self.density;
        p.free_surface = self.free_surface;
        if let Some((r, m)) = self.rest_density_mass {
            p.rest_density = r;
            p.mass = m;
        }
        sim.wall.dry = self.dry;
        sim.poisson_amg = self.poisson_amg.restore();
    }
}

/// A flow driven only by gravity cannot give a particle more speed than its fall across the
/// domain, sqrt(2 |g| H) with H the particles' extent along g, beyond what it started with;
/// impact jets and run-ups reach a little more (measured over the shipped runs, fastest fluid
/// particle over sqrt(2 |g| H): Lobovsky 1.48, K-O 1.54, mud 0.68, gates 0.68-0.83), so
/// `SPEED_BOUND_FACTOR` leaves a margin of 6. A blow-up passes it long before the time step
/// collapses: the Lobovsky tank at 3 mm reached 3e5 m/s at the bed before its step fell below
/// 1e-6 of the largest, and its last good state was no good.
/// None without gravity, or with gravity along the periodic direction (a body-force-driven
/// periodic channel has no such bound).
fn speed_bound(g: Vec2, lo: Vec2, hi: Vec2, periodic_x: bool, p: &Particles) -> Option<f64> {
    let gn = g.norm();
    if gn == 0.0 || (periodic_x && g.x != 0.0) || p.n_fluid == 0 {
        return None;
    }
    let height = ((hi - lo).component_mul(&g).abs().sum() / gn).max(0.0);
    let start = p.vel[..p.n_fluid].iter().map(|v| v.norm()).fold(0.0, f64::max);
    Some(SPEED_BOUND_FACTOR * (2.0 * gn * height).sqrt() + start)
}

/// The speed bound's margin over the free fall across the domain (`speed_bound`).
pub const SPEED_BOUND_FACTOR: f64 = 10.0;

/// The first particle with a non-finite value in `v`, as the error of `stage`.
fn first_non_finite(
    v: &[Vec2],
    step: u64,
    time_s: f64,
    quantity: &'static str,
    stage: &'static str,
) -> Result<(), SimError> {
    match v.iter().position(|q| !(q.x.is_finite() && q.y.is_finite())) {
        None => Ok(()),
        Some(particle) => Err(SimError::NonFinite {
            step,
            time_s,
            particle,
            quantity,
            stage,
        }),
    }
}

impl Simulation {
    pub fn new(scene: Scene) -> Result<Self, SimError> {
        let walls = Walls::new(&scene.walls, scene.numerics.dx_m, scene.h());
        let particles = scene.initial_particles(&walls);
        if particles.n_fluid == 0 {
            return Err(SimError::NoFluid {
                scene: scene.name.clone(),
            });
        }
        let kernel = Kernel::new(scene.numerics.kernel, scene.h());
        let lattice_sum = lattice_kernel_sum(&kernel, scene.numerics.dx_m);
        let periodic = scene.periodic.as_ref().map(|p| PeriodicX {
            x_min: p.x_min_m,
            x_max: p.x_max_m,
        });
        let wall = WallState::new(&walls, &particles);
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        for q in &particles.pos {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let g = Vec2::new(scene.gravity_m_s2[0], scene.gravity_m_s2[1]);
        let viscous = build::viscous_model(&scene, kernel.h);
        let last_nu_max = viscous
            .as_ref()
            .map_or(0.0, |v| v.max_rest_viscosity() / particles.min_rest_density());
        let mut sim = Self {
            last_nu_max,
            viscous_wall_force: Vec::new(),
            surface: build::surface_condition(&scene, &kernel),
            stages: build::stages(&scene),
            poisson_amg: Default::default(),
            viscous,
            kernel,
            walls,
            wall,
            periodic,
            lattice_sum,
            gravity: g,
            time: 0.0,
            steps: 0,
            times: StageTimes::default(),
            last_a_max: g.norm(),
            nb_star: Neighbours::default(),
            speed_bound_m_s: speed_bound(g, lo, hi, periodic.is_some(), &particles),
            domain_lo: lo,
            domain_hi: hi,
            particles,
            scene,
        };
        let nb = sim.neighbours_now();
        if sim.particles.is_multiphase() {
            crate::boundary::update_wall_rest_density(&mut sim.particles, &nb, sim.scene.numerics.dx_m);
        }
        crate::pressure::kernel_density(&mut sim.particles, &nb, sim.kernel.w(0.0), sim.lattice_sum);
        crate::pressure::detect_free_surface(&mut sim.particles, &nb, &sim.scene.numerics.free_surface);
        sim.nb_star = nb;
        Ok(sim)
    }

    /// Advice on the scene's numerics, for `isph check` and the start of `isph run`.
    ///
    /// A free surface (any at t = 0) with neither particle shifting nor density relaxation: a
    /// violent impact may collapse the time step (measured on
    /// data/scenes/stability/water_impact_fallback.toml without its [shifting]: the run stopped at
    /// 0.83 s when the run-up fell back; with either remedy it ran 1.6 s).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let surface = self.particles.free_surface[..self.particles.n_fluid].iter().any(|&f| f);
        if surface && self.scene.shifting.is_none() && self.scene.numerics.pressure.density_relaxation == 0.0 {
            w.push(
                "warning: a free surface with neither [shifting] nor numerics.pressure.density_relaxation > 0: \
                 if the flow hits a wall hard (a dam break's run-up falling back), the time step may collapse; \
                 add [shifting] or numerics.pressure.density_relaxation = 0.1 (both measured to survive, \
                 data/scenes/stability/water_impact_fallback.toml)"
                    .to_string(),
            );
        }
        w
    }

    /// The stages of a step, in order.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// The stages with the parts each runs (`build::describe`).
    pub fn describe_stages(&self) -> Vec<String> {
        build::describe(&self.stages, self.viscous.as_ref())
    }

    /// Puts a NaN into one particle's predicted velocity at one step (tests of the fault
    /// handling): a stage inserted after the predictor.
    pub fn inject_fault(&mut self, fault: Fault) {
        let k = self
            .stages
            .iter()
            .position(|s| matches!(s, Stage::Predictor | Stage::ViscousPredictor))
            .map_or(0, |k| k + 1);
        self.stages.insert(k, Stage::InjectFault(fault));
    }

    /// The paper's name of the predictor stage, for diagnostics.
    fn predictor_label(&self) -> &'static str {
        if self.viscous.is_some() {
            "viscous predictor (Eqs. 12-14)"
        } else {
            "predictor (Eqs. 12-14)"
        }
    }

    /// Wall particles held at P = 0 because they are above the free surface.
    pub fn wall_dry(&self) -> &[bool] {
        &self.wall.dry
    }

    /// Wall particles a pressure probe leaves out: held dry, or without a fluid neighbour at the
    /// last projection (their pressure is 0 for want of fluid, not measured).
    pub fn probe_dry(&self) -> Vec<bool> {
        let nf = self.particles.n_fluid;
        let lists = self.nb_star.start.len() == self.particles.len() + 1;
        (0..self.particles.n_wall())
            .map(|k| self.wall.dry[k] || (lists && self.nb_star.range(nf + k).is_empty()))
            .collect()
    }

    /// Neighbours at the present positions.
    pub fn neighbours_now(&self) -> Neighbours {
        neighbours::build(&self.particles.pos, self.particles.n_fluid, &self.kernel, self.periodic)
    }

    /// Viscosity fields at the present state (for output), if the scene is viscous.
    pub fn viscous_fields_now(&self) -> Option<ViscousFields> {
        let model = self.viscous.as_ref()?;
        let nb = self.neighbours_now();
        Some(model.fields_now(&self.particles, &nb, &self.walls, &self.wall))
    }

    /// The step the controller allows now, clipped to land on `next_event`.
    pub fn next_dt(&self, next_event: f64) -> (f64, Limiter) {
        let (dt, lim) = timestep::choose(&self.scene.numerics.time_step, &self.flow_state());
        timestep::clip_to_event(self.time, dt, lim, next_event)
    }

    fn flow_state(&self) -> FlowState {
        FlowState {
            h: self.kernel.h,
            v_max: diagnostics::max_speed(&self.particles),
            a_max: self.last_a_max,
            // the explicit viscous limit, from the largest viscosity of the last step, times
            // the operator's stiffness against the Morris form's (2 for div(2 mu S))
            nu_max: self
                .viscous
                .as_ref()
                .filter(|v| !v.implicit)
                .map(|v| self.last_nu_max * v.operator.explicit_stiffness()),
        }
    }

    /// Advances the state by one step ending no later than `next_event`. On an error the state
    /// is left as it was before the step (the last good state), its neighbour lists rebuilt there.
    pub fn step(&mut self, next_event: f64) -> Result<StepReport, SimError> {
        let saved = Overwritten::save(self);
        // the last step's lists serve only the outputs between steps: freed for the step, whose
        // own lists and solver arrays set the peak memory
        self.nb_star = Neighbours::default();
        let result = self.try_step(next_event);
        if result.is_err() {
            saved.restore(self);
            self.nb_star = self.neighbours_now();
        }
        result
    }

    /// The step the controller allows, refused when it collapsed (a blow-up) or, fixed, exceeds
    /// the largest Courant number.
    fn checked_dt(&self, next_event: f64) -> Result<(f64, Limiter), SimError> {
        let (dt, limiter) = self.next_dt(next_event);
        // an adaptive step that shrinks a million-fold is a blow-up, not a flow (landing on an
        // output time may shorten a step arbitrarily, so that one is exempt)
        if dt < 1e-6 * self.scene.numerics.time_step.reference_s() && limiter != Limiter::Output {
            return Err(SimError::StepCollapsed {
                step: self.steps + 1,
                time_s: self.time,
                dt_s: dt,
                limiter: limiter.name(),
            });
        }
        if limiter == Limiter::Fixed {
            let state = self.flow_state();
            let courant = timestep::courant(dt, &state);
            if courant > timestep::MAX_COURANT {
                return Err(SimError::StepTooLarge {
                    step: self.steps + 1,
                    time_s: self.time,
                    dt_s: dt,
                    courant,
                    max: timestep::MAX_COURANT,
                    limit_s: timestep::MAX_COURANT * state.h / state.v_max,
                });
            }
        }
        Ok((dt, limiter))
    }

    fn try_step(&mut self, next_event: f64) -> Result<StepReport, SimError> {
        let (dt, limiter) = self.checked_dt(next_event)?;
        let mut st = StepState {
            dt,
            ..StepState::default()
        };
        let stages = std::mem::take(&mut self.stages);
        let result = self.run_stages(&stages, &mut st);
        self.stages = stages;
        result?;
        self.nb_star = std::mem::take(&mut st.nb);
        self.last_a_max = st.a_max;
        if let Some(nu) = st.nu_max {
            self.last_nu_max = nu;
        }
        self.time += dt;
        self.steps += 1;
        Ok(StepReport {
            dt,
            limiter,
            projection: st.projection,
            viscous: st.viscous,
            wall_corrections: st.corrections,
        })
    }

    /// Runs every stage in order: times it by its name, checks what it produced and commits a
    /// new fluid state when it made one.
    fn run_stages(&mut self, stages: &[Stage], st: &mut StepState) -> Result<(), SimError> {
        for &stage in stages {
            let t = Instant::now();
            stage.run(self, st);
            stage.check(self, st)?;
            if stage.commits() {
                let nf = self.particles.n_fluid;
                self.particles.pos[..nf].copy_from_slice(&st.r);
                self.particles.vel[..nf].copy_from_slice(&st.v);
            }
            self.times.add(stage.name(), t.elapsed().as_secs_f64());
        }
        Ok(())
    }

    /// Whether `q` lies outside the walls' extent (two kernel supports around the initial
    /// particles, x unbounded when periodic, no top: a splash may fly), where a particle has
    /// escaped. Never true for a scene without walls.
    pub fn outside_domain(&self, q: &Vec2) -> bool {
        if self.walls.shapes.is_empty() {
            return false;
        }
        let pad = 2.0 * self.kernel.support();
        let outside_x = self.periodic.is_none() && (q.x < self.domain_lo.x - pad || q.x > self.domain_hi.x + pad);
        outside_x || q.y < self.domain_lo.y - pad
    }

    /// Rejects a state with a non-finite value, a fluid particle faster than the speed bound or
    /// a particle outside the walls' extent.
    fn check_state(&self, r: &[Vec2], v: &[Vec2], stage: &'static str) -> Result<(), SimError> {
        let step = self.steps + 1;
        first_non_finite(v, step, self.time, "velocity", stage)?;
        first_non_finite(r, step, self.time, "position", stage)?;
        if let Some(bound) = self.speed_bound_m_s {
            let fastest = v.par_iter().enumerate().map(|(i, u)| (u.norm_squared(), i)).reduce(
                || (0.0, 0),
                |a, b| if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a },
            );
            if fastest.0 > bound * bound {
                return Err(SimError::TooFast {
                    step,
                    time_s: self.time,
                    particle: fastest.1,
                    speed_m_s: fastest.0.sqrt(),
                    bound_m_s: bound,
                    stage,
                });
            }
        }
        if !self.walls.shapes.is_empty() {
            let outside = |q: &Vec2| self.outside_domain(q);
            if let Some(i) = r.iter().position(outside) {
                let count = r.iter().filter(|q| outside(q)).count();
                return Err(SimError::Escaped {
                    step,
                    time_s: self.time,
                    particle: i,
                    x: r[i].x,
                    y: r[i].y,
                    count,
                });
            }
        }
        Ok(())
    }
}
