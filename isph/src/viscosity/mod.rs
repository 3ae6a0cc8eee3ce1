//! The viscous stage of a step: per-particle viscosity from the rheology (Eq. 27) and the
//! optional Smagorinsky eddy viscosity (Eq. 5), then the velocity update by the viscous term,
//! explicit (`operators`) or implicit (`implicit`).
//!
//! Shear rate: gamma_dot = sqrt(2 S:S) of Eq. (26) from the difference-form gradient of Eq. (24)
//! (no kernel-gradient correction), evaluated at the step's start. The viscosity of a wall
//! particle is the Shepard mean of its fluid neighbours'.
//!
//! The Morris operator takes one viscosity per pair. For a Newtonian law it is (mu_i + mu_j)/2.
//! For any other law it is the law evaluated at the pair's own shear rate (`pair_gradient`),
//! plus the mean eddy viscosity of the two: measured on Herschel-Bulkley Poiseuille flow with
//! the plug at 0.9 h, the particle mean instead left the plug at 47 % of its velocity after the
//! spin-up time, because mu ~ tau_B / gamma_dot turns any mismatch between the rate that sets mu
//! and the rate of the flux into a multiple of tau_B.

pub mod config;
pub mod implicit;
pub mod operators;

pub use operators::{
    morris, pair_difference, pair_gradient, shear_rate, stress_divergence, transpose_term, velocity_gradients,
};

use crate::boundary::wall_function::{self, FrictionInputs, WallFunction};
use crate::boundary::{WallState, WallVelocity, Walls};
use crate::geometry::Vec2;
use crate::krylov::SolveReport;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use crate::rheology::Law;
use crate::turbulence::Smagorinsky;
use config::{PairRate, ViscousOperator};
use rayon::prelude::*;

/// Everything the viscous stage needs, assembled from the scene's declared physics.
#[derive(Debug, Clone)]
pub struct ViscousModel {
    /// The law of each phase (an inviscid phase of a viscous multi-phase scene: mu = 0).
    pub laws: Vec<Law>,
    pub turbulence: Option<Smagorinsky>,
    pub operator: ViscousOperator,
    /// Backward Euler (true) or forward Euler.
    pub implicit: bool,
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Preconditioner of the implicit solve.
    pub preconditioner: crate::pressure::config::PreconditionerKind,
    /// eta of the Morris operator, as in the Laplacian of Eq. (21) [m].
    pub eta_m: f64,
    /// The shear rate a pair takes its law at.
    pub pair_rate: PairRate,
    /// The velocity no-slip wall particles show.
    pub wall_velocity: WallVelocity,
    /// Smallest fluid distance from a wall the pair mirror divides by [m]: dx/2, where the
    /// first lattice row starts.
    pub min_wall_distance_m: f64,
    /// Also return the viscous force of every wall particle on the fluid (`output.wall_forces`).
    pub wall_forces: bool,
    /// The log-law wall stress and side walls (`boundary::wall_function`), if declared.
    pub wall_function: Option<WallFunction>,
}

/// Viscosity fields at the step's start.
#[derive(Debug, Clone, Default)]
pub struct ViscousFields {
    /// Total viscosity mu_app + mu_t of every particle (walls: Shepard mean) [Pa s].
    pub mu: Vec<f64>,
    /// Apparent (molecular) viscosity of every fluid particle [Pa s].
    pub mu_app: Vec<f64>,
    /// Eddy viscosity of every fluid particle [Pa s], when the scene has turbulence.
    pub mu_t: Option<Vec<f64>>,
    /// Shear rate of every fluid particle, Eq. (26) [1/s]; empty when the step needs none (a
    /// Newtonian fluid without LES under the Morris operator).
    pub shear_rate: Vec<f64>,
    /// Viscosity of every pair of the fluid rows of the neighbour list (the Morris operator's)
    /// [Pa s]; empty for the Eq. (23) operator.
    pub pair_mu: Vec<f64>,
}

impl ViscousFields {
    /// Largest total viscosity of a fluid particle or pair [Pa s].
    pub fn max_fluid_viscosity(&self) -> f64 {
        let particles = self.mu[..self.mu_app.len()].iter().copied().fold(0.0, f64::max);
        self.pair_mu.iter().copied().fold(particles, f64::max)
    }

    /// The turbulence parameter T.P = mu_t / mu of Eq. (8), per fluid particle.
    pub fn turbulence_parameter(&self) -> Option<Vec<f64>> {
        self.mu_t.as_ref().map(|t| {
            t.iter()
                .zip(&self.mu_app)
                .map(|(t, m)| if *m > 0.0 { t / m } else { 0.0 })
                .collect()
        })
    }
}

/// The viscous stage's result: V* before the projection (fluid particles).
pub struct ViscousStep {
    pub vstar: Vec<Vec2>,
    /// The implicit solve, if any.
    pub solve: Option<SolveReport>,
    /// Seconds spent assembling and solving the implicit system (0 when explicit).
    pub solve_s: f64,
    pub fields: ViscousFields,
    /// The viscous force of every wall particle on the fluid in this step [N per m of span]
    /// (`wall_pair_forces`, with the wall function's share), when the model was asked for wall
    /// forces; else empty.
    pub wall_force: Vec<Vec2>,
    /// Largest wall viscosity of the wall function [Pa s] (0 without one), for the explicit
    /// step's viscous limit.
    pub max_wall_viscosity: f64,
}

impl ViscousModel {
    fn all_newtonian(&self) -> bool {
        self.laws.iter().all(|l| matches!(l, Law::Newtonian { .. }))
    }

    /// Largest viscosity at rest over the phases [Pa s].
    pub fn max_rest_viscosity(&self) -> f64 {
        self.laws.iter().map(|l| l.rest_viscosity()).fold(0.0, f64::max)
    }

    /// Which particles' velocity gradients the step needs: none for a Newtonian fluid without
    /// LES under the Morris operator (its viscosity is a constant), all for Eq. (23), else the fluid.
    fn gradient_rows(&self, p: &Particles) -> usize {
        match self.operator {
            ViscousOperator::StressDivergence => p.len(),
            ViscousOperator::Morris | ViscousOperator::FullStress
                if self.all_newtonian() && self.turbulence.is_none() =>
            {
                0
            }
            ViscousOperator::Morris | ViscousOperator::FullStress | ViscousOperator::MorrisTranspose => p.n_fluid,
        }
    }

    /// Viscosity fields for the velocities `v` (walls mirrored) and the gradients `grads` of the
    /// fluid particles (and walls, for Eq. 23); without gradients the law is taken at rest,
    /// which `gradient_rows` allows only for a Newtonian fluid.
    pub fn fields(
        &self,
        p: &Particles,
        nb: &Neighbours,
        v: &[Vec2],
        grads: &[nalgebra::Matrix2<f64>],
        walls: &Walls,
        ratios: &[f64],
    ) -> ViscousFields {
        let nf = p.n_fluid;
        let shear: Vec<f64> = if grads.is_empty() {
            Vec::new()
        } else {
            grads[..nf].par_iter().map(shear_rate).collect()
        };
        let law = |i: usize| &self.laws[p.phase[i] as usize];
        let mu_app: Vec<f64> = if shear.is_empty() {
            (0..nf).map(|i| law(i).rest_viscosity()).collect()
        } else {
            shear
                .par_iter()
                .enumerate()
                .map(|(i, g)| law(i).apparent_viscosity(*g))
                .collect()
        };
        let mu_t = self.turbulence.map(|model| {
            let has_walls = !walls.shapes.is_empty();
            (0..nf)
                .into_par_iter()
                .map(|i| {
                    let y = has_walls.then(|| walls.min_signed_distance(p.pos[i]));
                    model.eddy_viscosity(p.density[i], shear[i], mu_app[i], y)
                })
                .collect::<Vec<f64>>()
        });
        let mut mu = vec![0.0; p.len()];
        match &mu_t {
            Some(t) => mu[..nf]
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, m)| *m = mu_app[i] + t[i]),
            None => mu[..nf].copy_from_slice(&mu_app),
        }
        let (fluid, wall) = mu.split_at_mut(nf);
        wall.par_iter_mut().enumerate().for_each(|(k, mw)| {
            let (mut s, mut ws) = (0.0, 0.0);
            for q in nb.range(nf + k) {
                s += fluid[nb.j[q] as usize] * nb.w[q];
                ws += nb.w[q];
            }
            *mw = if ws > 0.0 { s / ws } else { 0.0 };
        });
        let pair_mu = match self.operator {
            ViscousOperator::StressDivergence => Vec::new(),
            ViscousOperator::Morris | ViscousOperator::FullStress | ViscousOperator::MorrisTranspose => {
                self.pair_viscosities(p, nb, v, grads, &mu, mu_t.as_deref(), ratios)
            }
        };
        ViscousFields {
            mu,
            mu_app,
            mu_t,
            shear_rate: shear,
            pair_mu,
        }
    }

    /// One viscosity per pair of the fluid rows (see the module comment); `ratios` as in
    /// `boundary::morris1997::neighbour_velocity`.
    #[allow(clippy::too_many_arguments)]
    fn pair_viscosities(
        &self,
        p: &Particles,
        nb: &Neighbours,
        v: &[Vec2],
        grads: &[nalgebra::Matrix2<f64>],
        mu: &[f64],
        mu_t: Option<&[f64]>,
        ratios: &[f64],
    ) -> Vec<f64> {
        let nf = p.n_fluid;
        let mut out = vec![0.0; nb.start[nf]];
        if self.all_newtonian() {
            nb.for_each_pair(&mut out, nf, |i, q, m| *m = 0.5 * (mu[i] + mu[nb.j[q] as usize]));
            return out;
        }
        let pair = |i: usize, q: usize| -> f64 {
            let j = nb.j[q] as usize;
            let gj = (j < nf).then(|| &grads[j]);
            let vj = crate::boundary::morris1997::neighbour_velocity(v, i, j, q, ratios);
            let g = pair_gradient(&grads[i], gj, v[i], vj, nb.rij[q], self.pair_rate);
            let eddy = mu_t.map_or(0.0, |t| 0.5 * (t[i] + if j < nf { t[j] } else { t[i] }));
            let rate = shear_rate(&g);
            let (a, b) = (
                p.phase[i] as usize,
                if j < nf {
                    p.phase[j] as usize
                } else {
                    p.phase[i] as usize
                },
            );
            let mu = if a == b {
                self.laws[a].apparent_viscosity(rate)
            } else {
                // across an interface: the harmonic mean of the two laws at the pair's rate, so
                // the weaker fluid sets the shear stress there
                let (ma, mb) = (
                    self.laws[a].apparent_viscosity(rate),
                    self.laws[b].apparent_viscosity(rate),
                );
                if ma + mb > 0.0 {
                    2.0 * ma * mb / (ma + mb)
                } else {
                    0.0
                }
            };
            mu + eddy
        };
        // A fluid pair's viscosity is the same to the bit from either end (pair_gradient gives
        // G_ji = G_ij: every term changes sign twice or not at all, and sums commute), so each
        // is evaluated once, in the row of its lower index, and the other row copies it: half
        // the law evaluations (pow and expm1 for Herschel-Bulkley).
        nb.for_each_pair(&mut out, nf, |i, q, m| {
            let j = nb.j[q] as usize;
            if j >= nf || j > i {
                *m = pair(i, q);
            }
        });
        let once = out.clone();
        nb.for_each_pair(&mut out, nf, |i, q, m| {
            let j = nb.j[q] as usize;
            if j < i {
                *m = match nb.range(j).find(|&qj| nb.j[qj] as usize == i) {
                    Some(qj) => once[qj],
                    None => pair(i, q),
                };
            }
        });
        out
    }

    /// The velocities the viscous term sees and the pair-mirror ratios, by the scene's wall
    /// method (`boundary::viscous_wall_velocities`); `body_dv` the predictor's g dt [m/s].
    fn wall_velocities(&self, p: &Particles, nb: &Neighbours, ws: &WallState, body_dv: Vec2) -> (Vec<Vec2>, Vec<f64>) {
        crate::boundary::viscous_wall_velocities(self.wall_velocity, p, nb, ws, self.min_wall_distance_m, body_dv)
    }

    /// Fields at the present state for output (neighbours at the present positions).
    pub fn fields_now(&self, p: &Particles, nb: &Neighbours, walls: &Walls, ws: &WallState) -> ViscousFields {
        let (v, ratios) = self.wall_velocities(p, nb, ws, Vec2::zeros());
        let grads = velocity_gradients(p, nb, &v, self.gradient_rows(p).max(p.n_fluid), &ratios);
        self.fields(p, nb, &v, &grads, walls, &ratios)
    }

    /// V* = V_t + (g + (1/rho) div tau) dt, Eqs. (13)-(14), with the viscous term explicit or
    /// implicit. `nb` lists neighbours at r_t.
    pub fn step(&self, p: &Particles, nb: &Neighbours, walls: &Walls, ws: &WallState, g: Vec2, dt: f64) -> ViscousStep {
        let nf = p.n_fluid;
        // rates and viscosities from v_t, walls as they are now
        let (v, ratios) = self.wall_velocities(p, nb, ws, Vec2::zeros());
        let grads = velocity_gradients(p, nb, &v, self.gradient_rows(p), &ratios);
        let fields = self.fields(p, nb, &v, &grads, walls, &ratios);
        let mut start: Vec<Vec2> = p.vel[..nf].par_iter().map(|v| v + g * dt).collect();
        // the wall function (explicit; the scene check allows it with the explicit step only):
        // added to the start, so the explicit step's V* = start + a dt carries it
        let friction = self.wall_function.as_ref().map(|model| {
            let inputs = FrictionInputs {
                v: &v,
                ratios: &ratios,
                pair_mu: &fields.pair_mu,
                mu: &fields.mu_app,
                eta_m: self.eta_m,
                min_wall_distance_m: self.min_wall_distance_m,
                wall_forces: self.wall_forces,
            };
            wall_function::friction(model, p, nb, ws, &inputs)
        });
        if let Some(f) = &friction {
            start
                .par_iter_mut()
                .zip(f.accel.par_iter())
                .for_each(|(s, a)| *s += a * dt);
        }
        if self.operator == ViscousOperator::MorrisTranspose {
            let a = transpose_term(p, nb, &grads, &fields.mu);
            start.par_iter_mut().zip(a.par_iter()).for_each(|(s, a)| *s += a * dt);
        }
        let max_wall_viscosity = friction.as_ref().map_or(0.0, |f| f.max_wall_viscosity);
        let add_friction = |mut force: Vec<Vec2>| {
            if let Some(f) = friction.as_ref().filter(|f| !f.wall_force.is_empty()) {
                force.iter_mut().zip(&f.wall_force).for_each(|(a, b)| *a += b);
            }
            force
        };
        if self.implicit {
            // the solve starts from v_t + g dt: under ShepardTangential the walls' normal part
            // takes the g dt too, or the solve would hold it back at a bed. Not in the rates
            // above: there a g dt across each wall pair would read as a shear rate of about
            // g dt / dx and lower the wall pairs' viscosity (measured: the arrested mud crept
            // at 6-7 mm/s on a mean bed stress of 5.6 Pa against a yield stress of 25 Pa).
            let v = if self.wall_velocity == WallVelocity::ShepardTangential {
                self.wall_velocities(p, nb, ws, g * dt).0
            } else {
                v
            };
            let t = std::time::Instant::now();
            let (vstar, rep) = if self.operator == ViscousOperator::FullStress {
                let (m, b) =
                    implicit::assemble_full_stress(p, nb, &v, &fields.pair_mu, self.eta_m, dt, &start, &ratios);
                implicit::solve_full_stress(&m, &b, &start, self.preconditioner, self.tolerance, self.max_iterations)
            } else {
                let sys = implicit::assemble(p, nb, &v, &fields.pair_mu, self.eta_m, dt, &start, &ratios);
                implicit::solve(&sys, &start, self.preconditioner, self.tolerance, self.max_iterations)
            };
            let wall_force = add_friction(self.wall_pair_forces(p, nb, &v, &vstar, &fields, &ratios));
            return ViscousStep {
                vstar,
                solve: Some(rep),
                solve_s: t.elapsed().as_secs_f64(),
                fields,
                wall_force,
                max_wall_viscosity,
            };
        }
        let a = match self.operator {
            ViscousOperator::StressDivergence => stress_divergence(p, nb, &grads, &fields.mu),
            ViscousOperator::Morris | ViscousOperator::MorrisTranspose => {
                morris(p, nb, &v, &fields.pair_mu, self.eta_m, &ratios, false)
            }
            ViscousOperator::FullStress => morris(p, nb, &v, &fields.pair_mu, self.eta_m, &ratios, true),
        };
        let vstar = start.par_iter().zip(a.par_iter()).map(|(s, a)| s + a * dt).collect();
        let wall_force = add_friction(self.wall_pair_forces(p, nb, &v, &v[..nf], &fields, &ratios));
        ViscousStep {
            vstar,
            solve: None,
            solve_s: 0.0,
            fields,
            wall_force,
            max_wall_viscosity,
        }
    }

    /// The viscous force of every wall particle on the fluid [N per m of span], entry k for
    /// wall particle n_fluid + k: the wall pairs' terms of the Morris operator, exactly as the
    /// step applied them, m_i c_iw (v_w - u_i) with c_iw >= 0 of `implicit::assemble`, u the
    /// fluid velocities the operator acted on (the step's start for the explicit step, the
    /// solution v** for the implicit one) and v_w the wall's (the step-start mirror in `v`, or
    /// -r u_i for the pair mirror). Under the Eq. (23) operator, which has no pair viscosity,
    /// a pair takes the mean of its two viscosities: an approximation of that operator's wall
    /// term. Empty unless the model was asked for wall forces.
    fn wall_pair_forces(
        &self,
        p: &Particles,
        nb: &Neighbours,
        v: &[Vec2],
        u: &[Vec2],
        fields: &ViscousFields,
        ratios: &[f64],
    ) -> Vec<Vec2> {
        if !self.wall_forces {
            return Vec::new();
        }
        let nf = p.n_fluid;
        let eta2 = self.eta_m * self.eta_m;
        let mut on_fluid = vec![Vec2::zeros(); p.n_wall()];
        for (i, &ui) in u.iter().enumerate().take(nf) {
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                if j < nf || nb.f[q] == 0.0 {
                    continue;
                }
                let mu = match fields.pair_mu.get(q) {
                    Some(&m) => m,
                    None => 0.5 * (fields.mu[i] + fields.mu[j]),
                };
                let c = -operators::morris_coefficient(p, nb, i, q, mu, eta2);
                let vw = match ratios.get(q) {
                    Some(r) if !r.is_nan() => -ui * *r,
                    _ => v[j],
                };
                let full = self.operator == ViscousOperator::FullStress;
                on_fluid[j - nf] += pair_difference(vw - ui, nb.rij[q], full) * (c * p.mass[i]);
            }
        }
        on_fluid
    }
}
