//! Scene files: what a run simulates, read from TOML and validated strictly.
//!
//! Every table rejects unknown keys, every required key must be present, and every value is
//! checked against the range it may take; an error names the field, the value and what is
//! allowed. A scene declares the physics it needs (viscosity, shifting, periodicity, outputs) and
//! the time step is assembled from exactly those parts.

use crate::kernel::KernelKind;
use crate::rheology::{Law, Regularisation};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Errors while reading a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("scene file {path} is not a valid scene:\n{message}")]
    Parse { path: PathBuf, message: String },
    #[error("scene field `{field}` = {value} is not allowed: {allowed}")]
    Invalid {
        field: String,
        value: String,
        allowed: String,
    },
}

fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> SceneError {
    SceneError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// A complete scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short identifier, used in summaries and figure titles.
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Gravitational acceleration [m/s^2]; default (0, -9.81).
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: [f64; 2],
    pub numerics: Numerics,
    pub fluid: Fluid,
    /// Solid walls as polylines.
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// Periodic boundaries in x, if present.
    #[serde(default)]
    pub periodic: Option<Periodic>,
    /// Particle shifting, if present.
    #[serde(default)]
    pub shifting: Option<Shifting>,
    /// Sub-particle-scale turbulence model, if present (none: no eddy viscosity is computed).
    #[serde(default)]
    pub turbulence: Option<Turbulence>,
    pub output: Output,
}

/// Smagorinsky eddy viscosity, Eqs. (5)-(7) with the printed slips corrected:
/// mu_t = rho (C_s l)^2 gamma_dot, l = sqrt(dx dy) = dx, C_s = constant (1 - exp(-(y+/25)^3)).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Turbulence {
    Smagorinsky {
        /// C_s away from walls; default 0.1 (the paper; range 0.094-0.2).
        #[serde(default = "default_smagorinsky")]
        constant: f64,
        /// Van Driest-type damping of Eq. (7) near walls; default true.
        #[serde(default = "yes")]
        wall_damping: bool,
    },
}

fn default_smagorinsky() -> f64 {
    0.1
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Numerics {
    /// Initial particle spacing [m].
    pub dx_m: f64,
    /// Smoothing length over spacing, h / dx; default 1.3 (Shao & Lo 2003 use 1.2-1.33).
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    #[serde(default)]
    pub kernel: KernelKind,
    /// Simulated end time [s].
    pub t_end_s: f64,
    pub time_step: TimeStep,
    #[serde(default)]
    pub pressure: PressureSettings,
    #[serde(default)]
    pub free_surface: FreeSurfaceSettings,
    #[serde(default)]
    pub viscosity: ViscositySettings,
}

/// How the viscous term is integrated in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ViscosityMode {
    /// Implicit for laws unbounded at rest (yield stress, shear thinning), explicit otherwise.
    #[default]
    Auto,
    /// Forward Euler; the step obeys dt <= viscous_number rho h^2 / mu_max.
    Explicit,
    /// Backward Euler on the velocity with the viscosity of the step's start (needs the Morris
    /// operator): unconditionally stable.
    Implicit,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViscositySettings {
    #[serde(default)]
    pub mode: ViscosityMode,
    /// Relative residual tolerance of the implicit solve; default 1e-8.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
}

impl Default for ViscositySettings {
    fn default() -> Self {
        Self {
            mode: ViscosityMode::Auto,
            tolerance: default_tolerance(),
            max_iterations: default_max_iterations(),
        }
    }
}

fn default_h_over_dx() -> f64 {
    1.3
}

/// Fixed or adaptive time step.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeStep {
    /// A constant step [s].
    Fixed { dt_s: f64 },
    /// dt = min(cfl h / |v|max, viscous_number rho h^2 / mu, force_number sqrt(h / |a|max), dt_max_s).
    Adaptive {
        #[serde(default = "default_cfl")]
        cfl: f64,
        #[serde(default = "default_viscous_number")]
        viscous_number: f64,
        #[serde(default = "default_force_number")]
        force_number: f64,
        /// Upper bound [s].
        dt_max_s: f64,
    },
}

fn default_cfl() -> f64 {
    0.2
}
fn default_viscous_number() -> f64 {
    0.125
}
fn default_force_number() -> f64 {
    0.25
}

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
    /// Diagonal scaling.
    Jacobi,
    /// Incomplete LU with zero fill, ILU(0).
    #[default]
    Ilu0,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSettings {
    #[serde(default)]
    pub solver: PressureSolverKind,
    #[serde(default)]
    pub preconditioner: PreconditionerKind,
    /// Relative residual tolerance ||b - A x|| / ||b||.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// eta / h in the Laplacian, Eq. (21); default 0.1 as the paper.
    #[serde(default = "default_eta")]
    pub eta_over_h: f64,
    /// alpha of the density-invariance relaxation of Asai et al. (2012): the source of Eq. (15)
    /// becomes div V*/dt + alpha (rho_0 - rho*) / (rho_0 dt^2). 0 (default) is the paper's pure
    /// divergence-free projection; 0 < alpha <= 1 stops the slow drift of particle spacing.
    #[serde(default)]
    pub density_relaxation: f64,
}

fn default_tolerance() -> f64 {
    1e-8
}
fn default_max_iterations() -> usize {
    2000
}
fn default_eta() -> f64 {
    0.1
}

impl Default for PressureSettings {
    fn default() -> Self {
        Self {
            solver: PressureSolverKind::default(),
            preconditioner: PreconditionerKind::default(),
            tolerance: default_tolerance(),
            max_iterations: default_max_iterations(),
            eta_over_h: default_eta(),
            density_relaxation: 0.0,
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

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Reference density rho_0 [kg/m^3].
    pub density_kg_m3: f64,
    pub rheology: Rheology,
    /// Discretisation of the viscous term; default the Morris form (see `ViscousOperator`).
    #[serde(default)]
    pub viscous_operator: ViscousOperator,
    /// Where the fluid is at t = 0; particles fill the union of the regions.
    pub regions: Vec<Region>,
}

/// Constitutive law of the fluid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Rheology {
    /// No viscous term at all.
    Inviscid,
    /// tau = 2 mu S, Eq. (3) with constant viscosity.
    Newtonian {
        /// Dynamic viscosity mu [Pa s].
        viscosity_pa_s: f64,
    },
    /// mu = K gamma_dot^(n-1).
    PowerLaw {
        /// Consistency K [Pa s^n].
        consistency_pa_sn: f64,
        /// Flow-behaviour index n [-].
        index: f64,
        /// Default: Papanastasiou-consistent plateau with m = 100 s (Newtonian below 0.01 1/s).
        #[serde(default = "default_regularisation")]
        regularisation: Regularisation,
    },
    /// mu = tau_B / gamma_dot + mu_B (Herschel-Bulkley with n = 1).
    Bingham {
        /// Yield stress tau_B [Pa].
        yield_stress_pa: f64,
        /// Plastic viscosity mu_B [Pa s].
        plastic_viscosity_pa_s: f64,
        #[serde(default = "default_regularisation")]
        regularisation: Regularisation,
    },
    /// mu = tau_B / gamma_dot + K gamma_dot^(n-1), Eq. (27).
    HerschelBulkley {
        /// Yield stress tau_B [Pa].
        yield_stress_pa: f64,
        /// Consistency K (the paper's mu_B) [Pa s^n].
        consistency_pa_sn: f64,
        /// Flow-behaviour index n [-] (Table 1's column "K").
        index: f64,
        /// Default Papanastasiou with m = 100 s: the regularised yield stress is within 1 % of
        /// tau_B above gamma_dot = 0.046 1/s; the plateau is tau_B m.
        #[serde(default = "default_regularisation")]
        regularisation: Regularisation,
    },
}

/// Papanastasiou with m = 100 s.
pub fn default_regularisation() -> Regularisation {
    Regularisation::Papanastasiou { m_s: 100.0 }
}

impl Rheology {
    /// The constitutive law, or None for an inviscid fluid.
    pub fn law(&self) -> Option<Law> {
        Some(match *self {
            Rheology::Inviscid => return None,
            Rheology::Newtonian { viscosity_pa_s } => Law::Newtonian {
                mu_pa_s: viscosity_pa_s,
            },
            Rheology::PowerLaw {
                consistency_pa_sn,
                index,
                regularisation,
            } => Law::PowerLaw {
                k: consistency_pa_sn,
                n: index,
                reg: regularisation,
            },
            Rheology::Bingham {
                yield_stress_pa,
                plastic_viscosity_pa_s,
                regularisation,
            } => Law::HerschelBulkley {
                tau_b: yield_stress_pa,
                k: plastic_viscosity_pa_s,
                n: 1.0,
                reg: regularisation,
            },
            Rheology::HerschelBulkley {
                yield_stress_pa,
                consistency_pa_sn,
                index,
                regularisation,
            } => Law::HerschelBulkley {
                tau_b: yield_stress_pa,
                k: consistency_pa_sn,
                n: index,
                reg: regularisation,
            },
        })
    }
}

/// Discretisation of (1/rho) div tau.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ViscousOperator {
    /// Eq. (23) with velocity gradients from Eq. (24) (the paper). Explicit only; it leaves a
    /// two-spacing velocity mode undamped (docs/method.md).
    StressDivergence,
    /// Morris, Fox & Zhu (1997) with the pair viscosity mu_i + mu_j: a compact Laplacian of the
    /// velocity, equal to div(2 mu S) for unidirectional flow and for constant mu; explicit or
    /// implicit. The default.
    #[default]
    Morris,
}

/// A region of the plane, for the initial fluid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    Rectangle {
        x_min_m: f64,
        x_max_m: f64,
        y_min_m: f64,
        y_max_m: f64,
    },
    /// A simple polygon, vertices in order [m].
    Polygon { points_m: Vec<[f64; 2]> },
}

/// Which side of a wall polyline is solid, looking along the polyline from its first point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolidSide {
    Left,
    Right,
    /// A thin plate (a gate): solid within thickness_m / 2 on both sides.
    Both,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Polyline vertices [m].
    pub points_m: Vec<[f64; 2]>,
    pub solid_side: SolidSide,
    /// Thickness of a two-sided wall [m]; required for `solid_side = "both"`.
    #[serde(default)]
    pub thickness_m: Option<f64>,
    /// Tangential condition for the viscous term.
    #[serde(default)]
    pub slip: WallSlip,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallSlip {
    /// Velocity zero at the wall line (Adami et al. 2012 extrapolation).
    #[default]
    NoSlip,
    /// No tangential stress.
    FreeSlip,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Periodic {
    /// The periodic interval in x [m].
    pub x_min_m: f64,
    pub x_max_m: f64,
}

/// Particle shifting of Lind et al. (2012): dr = -A h |v| dt grad C.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shifting {
    /// A in D = A h |v| dt, between 1 and 6 in Lind et al. (2012); default 2.
    #[serde(default = "default_shift_a")]
    pub coefficient: f64,
    /// Largest shift per step as a fraction of dx; default 0.2.
    #[serde(default = "default_shift_max")]
    pub max_shift_over_dx: f64,
}

fn default_shift_a() -> f64 {
    2.0
}
fn default_shift_max() -> f64 {
    0.2
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Times at which fields and free surfaces are written [s].
    pub times_s: Vec<f64>,
    /// Interval of the front and density-error histories [s]; default t_end / 200.
    #[serde(default)]
    pub history_interval_s: Option<f64>,
    /// Write VTU fields at the output times; default true.
    #[serde(default = "yes")]
    pub vtu: bool,
    /// Write the free-surface isoline at the output times; default true.
    #[serde(default = "yes")]
    pub surface: bool,
}

fn yes() -> bool {
    true
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text).map_err(|e| match e {
            SceneError::Parse { message, .. } => SceneError::Parse {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })
    }

    /// Parses and validates a scene from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: PathBuf::from("<string>"),
            message: e.to_string(),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// The viscous time integration after resolving `auto`; Explicit for an inviscid fluid.
    pub fn viscosity_mode(&self) -> ViscosityMode {
        match (self.numerics.viscosity.mode, self.fluid.rheology.law()) {
            (_, None) => ViscosityMode::Explicit,
            (ViscosityMode::Auto, Some(law)) if law.is_stiff() => ViscosityMode::Implicit,
            (ViscosityMode::Auto, Some(_)) => ViscosityMode::Explicit,
            (m, _) => m,
        }
    }

    /// Smoothing length h [m].
    pub fn h(&self) -> f64 {
        self.numerics.h_over_dx * self.numerics.dx_m
    }

    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), SceneError> {
        let finite_pos = |field: &str, v: f64| -> Result<(), SceneError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(field, v, "a finite number > 0"))
            }
        };
        let in_range = |field: &str, v: f64, lo: f64, hi: f64| -> Result<(), SceneError> {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(invalid(field, v, &format!("a number in [{lo}, {hi}]")))
            }
        };
        if self.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "a non-empty string"));
        }
        for (k, g) in self.gravity_m_s2.iter().enumerate() {
            if !g.is_finite() || g.abs() > 1e5 {
                return Err(invalid(
                    &format!("gravity_m_s2[{k}]"),
                    g,
                    "finite, |g| <= 1e5 m/s^2 (a body force per unit mass)",
                ));
            }
        }
        let n = &self.numerics;
        finite_pos("numerics.dx_m", n.dx_m)?;
        in_range("numerics.h_over_dx", n.h_over_dx, 1.0, 2.0)?;
        finite_pos("numerics.t_end_s", n.t_end_s)?;
        match n.time_step {
            TimeStep::Fixed { dt_s } => {
                finite_pos("numerics.time_step.dt_s", dt_s)?;
                if dt_s > n.t_end_s {
                    return Err(invalid("numerics.time_step.dt_s", dt_s, "at most numerics.t_end_s"));
                }
            }
            TimeStep::Adaptive {
                cfl,
                viscous_number,
                force_number,
                dt_max_s,
            } => {
                in_range("numerics.time_step.cfl", cfl, 1e-3, 1.0)?;
                in_range("numerics.time_step.viscous_number", viscous_number, 1e-3, 0.5)?;
                in_range("numerics.time_step.force_number", force_number, 1e-3, 1.0)?;
                finite_pos("numerics.time_step.dt_max_s", dt_max_s)?;
            }
        }
        // tolerance and iteration cap of a Krylov solve
        let check_solver = |table: &str, tolerance: f64, max_iterations: usize| -> Result<(), SceneError> {
            in_range(&format!("{table}.tolerance"), tolerance, 1e-14, 1e-2)?;
            if max_iterations == 0 || max_iterations > 1_000_000 {
                return Err(invalid(
                    &format!("{table}.max_iterations"),
                    max_iterations,
                    "an integer in [1, 1000000]",
                ));
            }
            Ok(())
        };
        let p = &n.pressure;
        check_solver("numerics.pressure", p.tolerance, p.max_iterations)?;
        in_range("numerics.pressure.eta_over_h", p.eta_over_h, 1e-3, 1.0)?;
        in_range("numerics.pressure.density_relaxation", p.density_relaxation, 0.0, 1.0)?;
        in_range(
            "numerics.free_surface.density_ratio",
            n.free_surface.density_ratio,
            0.5,
            1.0,
        )?;
        if let Some(d) = n.free_surface.position_divergence_min {
            in_range("numerics.free_surface.position_divergence_min", d, 0.5, 2.0)?;
        }
        finite_pos("fluid.density_kg_m3", self.fluid.density_kg_m3)?;
        if self.fluid.density_kg_m3 > 1e5 {
            return Err(invalid(
                "fluid.density_kg_m3",
                self.fluid.density_kg_m3,
                "at most 1e5 kg/m^3",
            ));
        }
        let nonneg = |field: &str, v: f64| -> Result<(), SceneError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(invalid(field, v, "a finite number >= 0"))
            }
        };
        let check_reg = |r: &Regularisation| -> Result<(), SceneError> {
            match *r {
                Regularisation::Papanastasiou { m_s } => {
                    finite_pos("fluid.rheology.regularisation.m_s", m_s)?;
                    if m_s > 1e8 {
                        return Err(invalid("fluid.rheology.regularisation.m_s", m_s, "at most 1e8 s"));
                    }
                }
                Regularisation::BiViscosity { ratio } => {
                    if !(ratio.is_finite() && ratio > 1.0) {
                        return Err(invalid(
                            "fluid.rheology.regularisation.ratio",
                            ratio,
                            "a finite number > 1",
                        ));
                    }
                }
                Regularisation::Cap { max_viscosity_pa_s } => {
                    finite_pos("fluid.rheology.regularisation.max_viscosity_pa_s", max_viscosity_pa_s)?
                }
            }
            Ok(())
        };
        let check_index = |n: f64| in_range("fluid.rheology.index", n, 0.05, 2.0);
        match &self.fluid.rheology {
            Rheology::Inviscid => {}
            Rheology::Newtonian { viscosity_pa_s } => {
                finite_pos("fluid.rheology.viscosity_pa_s", *viscosity_pa_s)?;
            }
            Rheology::PowerLaw {
                consistency_pa_sn,
                index,
                regularisation,
            } => {
                finite_pos("fluid.rheology.consistency_pa_sn", *consistency_pa_sn)?;
                check_index(*index)?;
                check_reg(regularisation)?;
            }
            Rheology::Bingham {
                yield_stress_pa,
                plastic_viscosity_pa_s,
                regularisation,
            } => {
                nonneg("fluid.rheology.yield_stress_pa", *yield_stress_pa)?;
                finite_pos("fluid.rheology.plastic_viscosity_pa_s", *plastic_viscosity_pa_s)?;
                check_reg(regularisation)?;
            }
            Rheology::HerschelBulkley {
                yield_stress_pa,
                consistency_pa_sn,
                index,
                regularisation,
            } => {
                nonneg("fluid.rheology.yield_stress_pa", *yield_stress_pa)?;
                finite_pos("fluid.rheology.consistency_pa_sn", *consistency_pa_sn)?;
                check_index(*index)?;
                check_reg(regularisation)?;
            }
        }
        check_solver("numerics.viscosity", n.viscosity.tolerance, n.viscosity.max_iterations)?;
        if self.viscosity_mode() == ViscosityMode::Implicit && self.fluid.viscous_operator != ViscousOperator::Morris {
            return Err(invalid(
                "fluid.viscous_operator",
                "\"stress_divergence\"",
                "\"morris\" when the viscous step is implicit (numerics.viscosity.mode = \"implicit\", or \"auto\" with a yield stress or n < 1); Eq. (23) is explicit only",
            ));
        }
        if let Some(Turbulence::Smagorinsky { constant, .. }) = &self.turbulence {
            in_range("turbulence.constant", *constant, 0.0, 0.5)?;
            if self.fluid.rheology.law().is_none() {
                return Err(invalid(
                    "turbulence",
                    "smagorinsky",
                    "a viscous fluid (fluid.rheology other than \"inviscid\"): y+ needs a molecular viscosity",
                ));
            }
        }
        if self.fluid.regions.is_empty() {
            return Err(invalid("fluid.regions", "[]", "at least one region"));
        }
        for (k, r) in self.fluid.regions.iter().enumerate() {
            let f = format!("fluid.regions[{k}]");
            match r {
                Region::Rectangle {
                    x_min_m,
                    x_max_m,
                    y_min_m,
                    y_max_m,
                } => {
                    for (name, v) in [
                        ("x_min_m", x_min_m),
                        ("x_max_m", x_max_m),
                        ("y_min_m", y_min_m),
                        ("y_max_m", y_max_m),
                    ] {
                        if !v.is_finite() {
                            return Err(invalid(&format!("{f}.{name}"), v, "a finite number"));
                        }
                    }
                    if x_max_m - x_min_m < n.dx_m {
                        return Err(invalid(
                            &format!("{f}.x_max_m"),
                            x_max_m,
                            &format!("at least x_min_m + dx_m = {}", x_min_m + n.dx_m),
                        ));
                    }
                    if y_max_m - y_min_m < n.dx_m {
                        return Err(invalid(
                            &format!("{f}.y_max_m"),
                            y_max_m,
                            &format!("at least y_min_m + dx_m = {}", y_min_m + n.dx_m),
                        ));
                    }
                }
                Region::Polygon { points_m } => check_points(&format!("{f}.points_m"), points_m, 3)?,
            }
        }
        for (k, w) in self.walls.iter().enumerate() {
            let f = format!("walls[{k}]");
            check_points(&format!("{f}.points_m"), &w.points_m, 2)?;
            for (s, pair) in w.points_m.windows(2).enumerate() {
                let len = ((pair[1][0] - pair[0][0]).powi(2) + (pair[1][1] - pair[0][1]).powi(2)).sqrt();
                if len < 1e-12 {
                    return Err(invalid(
                        &format!("{f}.points_m[{}]", s + 1),
                        format!("{:?}", pair[1]),
                        "a point distinct from the previous one",
                    ));
                }
            }
            match (w.solid_side, w.thickness_m) {
                (SolidSide::Both, None) => {
                    return Err(invalid(
                        &format!("{f}.thickness_m"),
                        "missing",
                        "a thickness > 0 m when solid_side = \"both\"",
                    ))
                }
                (SolidSide::Both, Some(t)) => {
                    finite_pos(&format!("{f}.thickness_m"), t)?;
                    if t < n.dx_m {
                        return Err(invalid(
                            &format!("{f}.thickness_m"),
                            t,
                            &format!("at least dx_m = {}", n.dx_m),
                        ));
                    }
                }
                (_, Some(t)) => {
                    return Err(invalid(
                        &format!("{f}.thickness_m"),
                        t,
                        "only with solid_side = \"both\" (one-sided walls are as thick as the kernel support)",
                    ))
                }
                _ => {}
            }
        }
        if let Some(p) = &self.periodic {
            if !(p.x_min_m.is_finite() && p.x_max_m.is_finite()) || p.x_max_m - p.x_min_m < 3.0 * 2.0 * self.h() {
                return Err(invalid(
                    "periodic.x_max_m",
                    p.x_max_m,
                    &format!(
                        "finite and at least x_min_m + 3 kernel supports = {}",
                        p.x_min_m + 6.0 * self.h()
                    ),
                ));
            }
        }
        if let Some(s) = &self.shifting {
            in_range("shifting.coefficient", s.coefficient, 0.0, 10.0)?;
            in_range("shifting.max_shift_over_dx", s.max_shift_over_dx, 0.0, 0.5)?;
        }
        let o = &self.output;
        for (k, &t) in o.times_s.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0 && t <= n.t_end_s * (1.0 + 1e-12)) {
                return Err(invalid(
                    &format!("output.times_s[{k}]"),
                    t,
                    &format!("a time in [0, t_end_s = {}]", n.t_end_s),
                ));
            }
            if k > 0 && t <= o.times_s[k - 1] {
                return Err(invalid(&format!("output.times_s[{k}]"), t, "times in increasing order"));
            }
        }
        if let Some(h) = o.history_interval_s {
            if !(h.is_finite() && h > 0.0 && h <= n.t_end_s) {
                return Err(invalid("output.history_interval_s", h, "a time in (0, t_end_s]"));
            }
        }
        Ok(())
    }
}

fn check_points(field: &str, pts: &[[f64; 2]], min: usize) -> Result<(), SceneError> {
    if pts.len() < min {
        return Err(invalid(
            field,
            format!("{} points", pts.len()),
            &format!("at least {min} points"),
        ));
    }
    for (k, p) in pts.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(invalid(
                &format!("{field}[{k}]"),
                format!("{p:?}"),
                "finite coordinates",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
name = "box"
[numerics]
dx_m = 0.01
t_end_s = 0.1
time_step = { mode = "fixed", dt_s = 0.001 }
[fluid]
density_kg_m3 = 1000.0
rheology = { model = "inviscid" }
regions = [{ shape = "rectangle", x_min_m = 0.0, x_max_m = 0.1, y_min_m = 0.0, y_max_m = 0.1 }]
[[walls]]
points_m = [[0.0, 0.2], [0.0, 0.0], [0.1, 0.0], [0.1, 0.2]]
solid_side = "right"
[output]
times_s = [0.05]
"#;

    #[test]
    fn minimal_scene_parses_with_documented_defaults() {
        let s = Scene::from_toml_str(MINIMAL).unwrap();
        assert_eq!(s.numerics.h_over_dx, 1.3);
        assert_eq!(s.numerics.free_surface.density_ratio, 0.99);
        assert_eq!(s.numerics.pressure.eta_over_h, 0.1);
        assert_eq!(s.gravity_m_s2, [0.0, -9.81]);
    }

    fn err(text: &str) -> String {
        Scene::from_toml_str(text).unwrap_err().to_string()
    }

    #[test]
    fn unknown_missing_and_out_of_range_fields_are_named() {
        let e = err(&MINIMAL.replace("name = \"box\"", "name = \"box\"\ncolour = 3"));
        assert!(e.contains("unknown field `colour`"), "{e}");
        let e = err(&MINIMAL.replace("t_end_s = 0.1\n", ""));
        assert!(e.contains("missing field `t_end_s`"), "{e}");
        let e = err(&MINIMAL.replace("dx_m = 0.01", "dx_m = -0.01"));
        assert!(
            e.contains("numerics.dx_m") && e.contains("-0.01") && e.contains("> 0"),
            "{e}"
        );
        let e = err(&MINIMAL.replace("times_s = [0.05]", "times_s = [0.5]"));
        assert!(e.contains("output.times_s[0]") && e.contains("t_end_s"), "{e}");
        let e = err(&MINIMAL.replace("\"inviscid\"", "\"plasma\""));
        assert!(e.contains("plasma"), "{e}");
    }
}
