//! Smagorinsky sub-particle-scale eddy viscosity (paper Sec. 2, Eqs. 5-8), with the printed
//! slips corrected (see the paper's header):
//!
//!   nu_t = l_s^2 gamma_dot                       (Eq. 5, gamma_dot = sqrt(2 S:S) of Eq. 26)
//!   l_s  = C_s sqrt(dx dy) = C_s dx              (Eq. 6, dimensionally correct form)
//!   C_s  = C_0 (1 - exp(-(y+/25)^3))             (Eq. 7, wall damping)
//!   y+   = y u_* / nu,  u_* = sqrt(tau_w / rho)
//!   T.P  = mu_t / mu                             (Eq. 8, the turbulence parameter)
//!
//! y is the distance to the nearest wall and nu the molecular (apparent) kinematic viscosity of
//! the particle. The wall shear stress tau_w is taken as the particle's own total shear stress
//! (nu + nu_t0) gamma_dot rho with the undamped nu_t0 = (C_0 dx)^2 gamma_dot: near a wall the
//! shear stress is nearly constant across the layer (the constant-stress-layer assumption of wall
//! functions), so the local stress stands in for the wall value without a wall-particle search.

use crate::config::{in_range, invalid, SceneError};
use crate::material::Material;
use serde::{Deserialize, Serialize};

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
        #[serde(default = "crate::config::yes")]
        wall_damping: bool,
    },
}

fn default_smagorinsky() -> f64 {
    0.1
}

impl Turbulence {
    /// Checks the model against the scene's materials.
    pub fn validate(&self, materials: &[Material]) -> Result<(), SceneError> {
        let Turbulence::Smagorinsky { constant, .. } = self;
        in_range("turbulence.constant", *constant, 0.0, 0.5)?;
        if materials.iter().any(|m| m.rheology.law().is_none()) {
            return Err(invalid(
                "turbulence",
                "smagorinsky",
                "viscous fluids only (fluid.rheology and every phases[k].rheology other than \"inviscid\"): y+ needs a molecular viscosity",
            ));
        }
        Ok(())
    }
}

/// The model's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smagorinsky {
    /// C_0, the constant away from walls [-].
    pub constant: f64,
    /// sqrt(dx dy) = dx, the filter width [m].
    pub filter_width_m: f64,
    /// Apply Eq. (7) near walls.
    pub wall_damping: bool,
}

impl Smagorinsky {
    /// Eddy viscosity mu_t [Pa s] of a particle with density `rho` [kg/m^3], shear rate
    /// `gamma_dot` [1/s], molecular viscosity `mu` [Pa s] and distance `wall_distance_m` [m] to the
    /// nearest wall (None: no wall in the scene).
    pub fn eddy_viscosity(&self, rho: f64, gamma_dot: f64, mu: f64, wall_distance_m: Option<f64>) -> f64 {
        let l0 = self.constant * self.filter_width_m;
        let nu_t0 = l0 * l0 * gamma_dot;
        let damping = match wall_distance_m {
            Some(y) if self.wall_damping => {
                let nu = mu / rho;
                if nu > 0.0 {
                    let u_star = ((nu + nu_t0) * gamma_dot).sqrt();
                    let y_plus = y.max(0.0) * u_star / nu;
                    // Eq. (7): 1 - exp(-(y+/25)^3)
                    -(-(y_plus / 25.0).powi(3)).exp_m1()
                } else {
                    1.0
                }
            }
            _ => 1.0,
        };
        let l = l0 * damping;
        rho * l * l * gamma_dot
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn undamped_eddy_viscosity_is_eq_5() {
        let m = Smagorinsky {
            constant: 0.1,
            filter_width_m: 0.0045,
            wall_damping: true,
        };
        // far from walls: rho (0.1 dx)^2 gamma_dot
        let mu_t = m.eddy_viscosity(1200.0, 50.0, 1e-3, None);
        assert_relative_eq!(mu_t, 1200.0 * (0.1f64 * 0.0045).powi(2) * 50.0, max_relative = 1e-14);
        // y+ >> 25: the damping is gone
        let far = m.eddy_viscosity(1000.0, 50.0, 1e-3, Some(1.0));
        assert_relative_eq!(far, 1000.0 * (0.1f64 * 0.0045).powi(2) * 50.0, max_relative = 1e-12);
    }

    #[test]
    fn wall_damping_follows_eq_7() {
        let m = Smagorinsky {
            constant: 0.1,
            filter_width_m: 0.01,
            wall_damping: true,
        };
        let (rho, g, mu) = (1000.0, 100.0, 1e-3);
        let nu = mu / rho;
        let u_star = ((nu + (0.1f64 * 0.01).powi(2) * g) * g).sqrt();
        // at y+ = 25 the constant is C_0 (1 - 1/e)
        let y = 25.0 * nu / u_star;
        let full = rho * (0.1f64 * 0.01).powi(2) * g;
        let damp = 1.0 - (-1.0f64).exp();
        assert_relative_eq!(
            m.eddy_viscosity(rho, g, mu, Some(y)),
            full * damp * damp,
            max_relative = 1e-12
        );
        // on the wall it vanishes, and grows monotonically with y
        assert_eq!(m.eddy_viscosity(rho, g, mu, Some(0.0)), 0.0);
        let mut last = 0.0;
        for k in 1..100 {
            let v = m.eddy_viscosity(rho, g, mu, Some(k as f64 * y / 20.0));
            assert!(v >= last);
            last = v;
        }
        // without damping the wall distance is ignored
        let off = Smagorinsky {
            wall_damping: false,
            ..m
        };
        assert_relative_eq!(off.eddy_viscosity(rho, g, mu, Some(0.0)), full, max_relative = 1e-14);
    }
}
