//! Configuration of the viscous stage (`numerics.viscosity` and `fluid.viscous_operator`).

use crate::boundary::WallVelocity;
use crate::config::{invalid, solver_limits, SceneError};
use crate::pressure::config::PreconditionerKind;
use serde::{Deserialize, Serialize};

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
    #[serde(default = "crate::config::default_tolerance")]
    pub tolerance: f64,
    #[serde(default = "crate::config::default_max_iterations")]
    pub max_iterations: usize,
    /// Preconditioner of the implicit solve's conjugate gradients; default `auto`: ILU(0) below
    /// `VISCOUS_AMG_MIN_UNKNOWNS` fluid particles, smoothed-aggregation AMG from there.
    #[serde(default)]
    pub preconditioner: PreconditionerKind,
    /// Shear rate at which a pair of the Morris operator takes its law; default `face`.
    #[serde(default)]
    pub pair_rate: PairRate,
    /// Velocity a no-slip wall particle shows the viscous term; default `shepard`.
    #[serde(default)]
    pub wall_velocity: WallVelocity,
}

impl Default for ViscositySettings {
    fn default() -> Self {
        Self {
            mode: ViscosityMode::Auto,
            tolerance: crate::config::default_tolerance(),
            max_iterations: crate::config::default_max_iterations(),
            preconditioner: PreconditionerKind::Auto,
            pair_rate: PairRate::default(),
            wall_velocity: WallVelocity::default(),
        }
    }
}

/// The shear rate of a pair i-j of the Morris operator, at which a non-Newtonian law gives the
/// pair's viscosity (`viscosity::pair_gradient`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PairRate {
    /// The mean of the two particle gradients (Eq. 24) with its component along the pair
    /// replaced by the pair's own difference (finite-volume face gradient). The default.
    #[default]
    Face,
    /// The mean gradient rescaled so that it predicts the pair's own velocity difference: in a
    /// unidirectional shear flow every pair sees its secant rate, so the kernel-smoothed rate
    /// does not leak across a yield surface (measured on the paper-mud channel, docs/method.md).
    Secant,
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
    /// The pair form of the full viscous stress (Espanol & Revenga 2003, Phys. Rev. E 67,
    /// 026705, their central-force term): the Morris pair coefficient acting on
    /// (d + 2) e_ij (e_ij . v_ij) instead of v_ij. Its continuum limit is
    /// div(mu (grad v + grad v^T + I div v)), which for an incompressible flow is div(2 mu S)
    /// with a variable mu too: it keeps the term grad mu . (grad v)^T that the Morris form
    /// drops. Explicit or implicit (the implicit system couples the two components).
    FullStress,
    /// The Morris form plus the explicit term (1/rho) div(mu ((grad v)^T - I div v)) of the
    /// step's start velocity, which makes the pair the full div(2 mu S) for a variable mu: how
    /// interFoam splits the stress (`divDevRhoReff`: the Laplacian implicit, the transpose
    /// explicit). The added term is the Eq. (23) sum over fluid neighbours only, so its traction
    /// vanishes at walls and at the free surface. Explicit or implicit (the Morris part).
    MorrisTranspose,
}

impl ViscousOperator {
    /// Whether the operator works on pairs with one viscosity each (Morris and the full-stress
    /// pair form), so that pair rates, the pair mirror and the implicit step apply.
    pub fn is_pair_form(self) -> bool {
        matches!(self, Self::Morris | Self::FullStress | Self::MorrisTranspose)
    }

    /// The largest eigenvalue of the operator against the Morris form's for the same viscosity,
    /// which divides the explicit step's viscous limit: 1 for the Morris form and Eq. (23); 2
    /// for the forms of div(2 mu S), which act on an irrotational velocity as 2 mu lap v (grad
    /// div v = lap v there). Measured: the mud dam break under the explicit step with the
    /// transpose term at the Morris form's limit blew up at step 21 (47 m/s at t = 0.44 ms).
    pub fn explicit_stiffness(self) -> f64 {
        match self {
            Self::StressDivergence | Self::Morris => 1.0,
            Self::FullStress | Self::MorrisTranspose => 2.0,
        }
    }

    /// The scene's spelling (`fluid.viscous_operator`).
    pub fn name(self) -> &'static str {
        match self {
            Self::StressDivergence => "stress_divergence",
            Self::Morris => "morris",
            Self::FullStress => "full_stress",
            Self::MorrisTranspose => "morris_transpose",
        }
    }
}

impl ViscositySettings {
    /// Checks the settings; `operator` is `fluid.viscous_operator`, `mode` the viscous step
    /// after resolving `auto` (`Scene::viscosity_mode`).
    pub fn validate(&self, operator: ViscousOperator, mode: ViscosityMode) -> Result<(), SceneError> {
        solver_limits("numerics.viscosity", self.tolerance, self.max_iterations)?;
        if mode == ViscosityMode::Implicit && !operator.is_pair_form() {
            return Err(invalid(
                "fluid.viscous_operator",
                "\"stress_divergence\"",
                "\"morris\" or \"full_stress\" when the viscous step is implicit (numerics.viscosity.mode = \"implicit\", or \"auto\" with a yield stress or n < 1); Eq. (23) is explicit only",
            ));
        }
        if !operator.is_pair_form() {
            if self.pair_rate != PairRate::Face {
                return Err(invalid(
                    "numerics.viscosity.pair_rate",
                    "\"secant\"",
                    "\"face\" unless fluid.viscous_operator = \"morris\" (Eq. 23 has no pair rates)",
                ));
            }
            if self.wall_velocity == WallVelocity::Pair {
                return Err(invalid(
                    "numerics.viscosity.wall_velocity",
                    "\"pair\"",
                    "\"shepard\" unless fluid.viscous_operator = \"morris\" (the pair mirror is the Morris operator's)",
                ));
            }
        }
        Ok(())
    }
}
