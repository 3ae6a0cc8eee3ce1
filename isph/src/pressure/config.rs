//! Configuration of the pressure projection (`numerics.pressure`, `numerics.free_surface`).

use crate::config::{in_range, solver_limits, SceneError};
use serde::{Deserialize, Serialize};

/// Krylov solver for the pressure Poisson equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PressureSolverKind {
    /// CG when the assembled matrix is symmetric, BiCGSTAB otherwise.
    #[default]
    Auto,
    /// BiCGSTAB, for any matrix.
    Bicgstab,
}

/// Preconditioner for the Krylov solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PreconditionerKind {
    /// ILU(0) below `AMG_MIN_UNKNOWNS` unknowns, AMG from there on: the crossover measured by
    /// `isph bench` (docs/convergence.md, "Scaling").
    #[default]
    Auto,
    /// Diagonal scaling.
    Jacobi,
    /// Incomplete LU with zero fill, ILU(0).
    Ilu0,
    /// Smoothed-aggregation algebraic multigrid, one V-cycle (`isph::amg`).
    Amg,
}

/// Unknowns from which `PreconditionerKind::Auto` uses AMG. With its hierarchy kept across steps
/// (`pressure::KeptHierarchy`) AMG costs what ILU(0) does at 1,000 unknowns and less above
/// (`isph bench`, 1 thread, 2026-12-17, Poisson solve ms a step: 2.5 against 2.7 at 990, 5.5
/// against 7.1 at 2,016, 12 against 18.6 at 4,005); it was 6,000 while the hierarchy was rebuilt
/// at every step.
pub const AMG_MIN_UNKNOWNS: usize = 1_500;

impl PreconditionerKind {
    /// The preconditioner used for a Poisson system of `unknowns` rows.
    pub fn resolve(self, unknowns: usize) -> Self {
        self.resolve_from(unknowns, AMG_MIN_UNKNOWNS)
    }

    /// `Auto` as ILU(0) below `amg_min_unknowns` rows and AMG from there; any other kind as
    /// it is.
    pub fn resolve_from(self, unknowns: usize, amg_min_unknowns: usize) -> Self {
        match self {
            Self::Auto if unknowns >= amg_min_unknowns => Self::Amg,
            Self::Auto => Self::Ilu0,
            k => k,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSettings {
    #[serde(default)]
    pub solver: PressureSolverKind,
    #[serde(default)]
    pub preconditioner: PreconditionerKind,
    /// Relative residual tolerance ||b - A x|| / ||b||.
    #[serde(default = "crate::config::default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "crate::config::default_max_iterations")]
    pub max_iterations: usize,
    /// eta / h in the Laplacian, Eq. (21); default 0.1 as the paper.
    #[serde(default = "default_eta")]
    pub eta_over_h: f64,
    /// alpha of the density-invariance relaxation of Asai et al. (2012): the source of Eq. (15)
    /// becomes div V*/dt + alpha (rho_0 - rho*) / (rho_0 dt^2). 0 (default) is the paper's pure
    /// divergence-free projection; 0 < alpha <= 1 stops the slow drift of particle spacing.
    #[serde(default)]
    pub density_relaxation: f64,
    /// Steps an AMG hierarchy may serve after the one that built it (`pressure::KeptHierarchy`;
    /// it is rebuilt sooner when the unknowns change or the iterations grow); 0 rebuilds it at
    /// every step.
    #[serde(default = "default_amg_max_reuse")]
    pub amg_max_reuse: u32,
}

fn default_amg_max_reuse() -> u32 {
    DEFAULT_AMG_MAX_REUSE
}

/// Default of `PressureSettings::amg_max_reuse`.
pub const DEFAULT_AMG_MAX_REUSE: u32 = 20;

fn default_eta() -> f64 {
    0.1
}

impl Default for PressureSettings {
    fn default() -> Self {
        Self {
            solver: PressureSolverKind::default(),
            preconditioner: PreconditionerKind::default(),
            tolerance: crate::config::default_tolerance(),
            max_iterations: crate::config::default_max_iterations(),
            eta_over_h: default_eta(),
            density_relaxation: 0.0,
            amg_max_reuse: default_amg_max_reuse(),
        }
    }
}

/// Free-surface detection: a fluid particle is on the free surface when its kernel-sum density
/// at r* falls below `density_ratio` times the density of a full lattice (Shao & Lo 2003), or,
/// when `position_divergence_min` is set, also when div r falls below it (Lee et al. 2008: div r
/// is 2 inside a 2-D fluid and about 1 at its surface).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeSurfaceSettings {
    #[serde(default = "default_density_ratio")]
    pub density_ratio: f64,
    #[serde(default)]
    pub position_divergence_min: Option<f64>,
    #[serde(default)]
    pub pressure_condition: SurfacePressure,
}

/// How P = 0 of the free surface enters the Poisson equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SurfacePressure {
    /// P = 0 on every free-surface particle (the paper; Shao & Lo 2003).
    Dirichlet,
    /// Free-surface particles stay unknowns; the part of their kernel support that air occupies
    /// is filled with ghost particles at P = 0 (the Laplacian of Eq. 21 over a full lattice,
    /// minus what the present neighbours contribute, goes to the diagonal).
    #[default]
    GhostAir,
}

fn default_density_ratio() -> f64 {
    0.99
}

impl Default for FreeSurfaceSettings {
    fn default() -> Self {
        Self {
            density_ratio: default_density_ratio(),
            position_divergence_min: None,
            pressure_condition: SurfacePressure::default(),
        }
    }
}

impl PressureSettings {
    pub fn validate(&self) -> Result<(), SceneError> {
        solver_limits("numerics.pressure", self.tolerance, self.max_iterations)?;
        in_range("numerics.pressure.eta_over_h", self.eta_over_h, 1e-3, 1.0)?;
        in_range(
            "numerics.pressure.density_relaxation",
            self.density_relaxation,
            0.0,
            1.0,
        )
    }
}

impl FreeSurfaceSettings {
    pub fn validate(&self) -> Result<(), SceneError> {
        in_range("numerics.free_surface.density_ratio", self.density_ratio, 0.5, 1.0)?;
        if let Some(d) = self.position_divergence_min {
            in_range("numerics.free_surface.position_divergence_min", d, 0.5, 2.0)?;
        }
        Ok(())
    }
}
