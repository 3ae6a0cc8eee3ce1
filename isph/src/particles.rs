//! Particles as plain arrays (structure of arrays); `placement` puts them on the initial lattice.
//!
//! Fluid particles come first (`0..n_fluid`), wall particles after them. Wall particles never
//! move; what they carry for the pressure and the viscous term is set by the wall methods of
//! `boundary`.

use crate::geometry::Vec2;

#[derive(Debug, Clone)]
pub struct Particles {
    /// Number of fluid particles; they occupy indices `0..n_fluid`.
    pub n_fluid: usize,
    /// Positions [m].
    pub pos: Vec<Vec2>,
    /// Velocities [m/s]; zero for wall particles.
    pub vel: Vec<Vec2>,
    /// Pressure [Pa].
    pub pressure: Vec<f64>,
    /// Kernel-sum density at the last projection (Eq. 11), scaled so that a full lattice gives
    /// rho_0 [kg/m^3]; rho_0 for wall particles.
    pub kernel_density: Vec<f64>,
    /// Density the operators use (Eqs. 19-23) [kg/m^3]: the kernel-sum density, except on the
    /// free surface, where the kernel sum is truncated by the missing air and rho_0 is used.
    pub density: Vec<f64>,
    /// Free-surface flag of the last projection (fluid particles only; false for walls).
    pub free_surface: Vec<bool>,
    /// Phase of every particle: index into `Scene::materials()` (0 = `fluid`). Walls: 0.
    pub phase: Vec<u8>,
    /// Mass of every particle [kg per m of span]: rest density times dx^2.
    pub mass: Vec<f64>,
    /// Reference density rho_0 of every particle's phase [kg/m^3]. A wall particle takes the
    /// Shepard mean of its fluid neighbours' (`boundary::update_wall_rest_density`, multi-phase
    /// scenes only), so that
    /// a heavy phase on a wall sees a wall of its own density.
    pub rest_density: Vec<f64>,
    /// Number of phases of the scene.
    pub n_phases: usize,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid
    }
    #[inline]
    pub fn is_fluid(&self, i: usize) -> bool {
        i < self.n_fluid
    }

    /// Total fluid mass [kg per m of span].
    pub fn fluid_mass(&self) -> f64 {
        self.phase_masses().iter().sum()
    }

    /// Fluid particles of each phase.
    pub fn phase_counts(&self) -> Vec<usize> {
        let mut count = vec![0usize; self.n_phases];
        for &k in &self.phase[..self.n_fluid] {
            count[k as usize] += 1;
        }
        count
    }

    /// Fluid mass of each phase [kg per m of span]: the phase's particle mass times its count.
    pub fn phase_masses(&self) -> Vec<f64> {
        let mut mass = vec![0.0; self.n_phases];
        for i in 0..self.n_fluid {
            mass[self.phase[i] as usize] = self.mass[i];
        }
        mass.iter()
            .zip(self.phase_counts())
            .map(|(m, c)| m * c as f64)
            .collect()
    }

    /// Smallest rest density of a fluid particle [kg/m^3] (for kinematic-viscosity bounds).
    pub fn min_rest_density(&self) -> f64 {
        self.rest_density[..self.n_fluid]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    pub fn is_multiphase(&self) -> bool {
        self.n_phases > 1
    }
}
