//! Constitutive laws of the fluid as an apparent viscosity mu(gamma_dot) [Pa s], the form in
//! which Eq. (3) uses them (paper Sec. 3c):
//!
//! - Newtonian: mu;
//! - power law: K gamma_dot^(n-1);
//! - Bingham: tau_B / gamma_dot + mu_B;
//! - Herschel-Bulkley, Eq. (27): tau_B / gamma_dot + K gamma_dot^(n-1)
//!   (Table 1's column "K" is the index n = 0.5; mu_B = 0.07 Pa s^n is the consistency K).
//!
//! A yield stress makes mu unbounded as gamma_dot -> 0, so every yield-stress law carries a
//! regularisation:
//!
//! - Papanastasiou (1987): tau_B (1 - exp(-m gamma_dot)) / gamma_dot, finite (tau_B m) at rest,
//!   evaluated as tau_B m (-expm1(-x)) / x with x = m gamma_dot, which has no cancellation for
//!   small x;
//! - bi-viscosity (O'Donovan & Tanner 1984): mu_r = ratio * K below the critical shear rate
//!   where the law reaches mu_r;
//! - a plain cap at max_viscosity_pa_s.
//!
//! A shear-thinning power-law term K gamma_dot^(n-1) (n < 1) also diverges at rest; it is cut at
//! the same bound (bi-viscosity and cap) or, with Papanastasiou, turns Newtonian below the same
//! shear rate 1/m as the yield term: K m^(1-n). This module does not depend on particles: the
//! viscous stage evaluates it per particle from the shear rate of Eq. (26).

use crate::config::{in_range, invalid, non_negative, positive, SceneError};
use serde::{Deserialize, Serialize};

/// How a yield stress (or a shear-thinning index) is kept finite at rest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Regularisation {
    /// Papanastasiou (1987) with exponent m [s].
    Papanastasiou { m_s: f64 },
    /// Bi-viscosity: mu_r = ratio * K * (1 1/s)^(n-1) (ratio * mu_B for Bingham) below the critical
    /// shear rate; typical ratios are 1e3-1e4.
    BiViscosity { ratio: f64 },
    /// mu = min(law, max_viscosity_pa_s).
    Cap { max_viscosity_pa_s: f64 },
}

/// A generalised-Newtonian law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    Newtonian {
        mu_pa_s: f64,
    },
    /// K [Pa s^n], n [-].
    PowerLaw {
        k: f64,
        n: f64,
        reg: Regularisation,
    },
    /// tau_B [Pa], K [Pa s^n], n [-]; Bingham is n = 1 with K = mu_B.
    HerschelBulkley {
        tau_b: f64,
        k: f64,
        n: f64,
        reg: Regularisation,
    },
}

impl Law {
    /// The viscosity at rest [Pa s]: the largest the law reaches (0 for a shear-thickening power law).
    pub fn rest_viscosity(&self) -> f64 {
        self.apparent_viscosity(0.0)
    }

    /// True if the unregularised law is unbounded at rest (a yield stress, or n < 1): the stiff
    /// laws for which the implicit viscous step is the default.
    pub fn is_stiff(&self) -> bool {
        match *self {
            Law::Newtonian { .. } => false,
            Law::PowerLaw { n, .. } => n < 1.0,
            Law::HerschelBulkley { tau_b, n, .. } => tau_b > 0.0 || n < 1.0,
        }
    }

    /// Apparent viscosity [Pa s] at shear rate `gamma_dot` [1/s] (>= 0).
    pub fn apparent_viscosity(&self, gamma_dot: f64) -> f64 {
        let g = gamma_dot.max(0.0);
        match *self {
            Law::Newtonian { mu_pa_s } => mu_pa_s,
            Law::PowerLaw { k, n, reg } => Self::herschel_bulkley(0.0, k, n, reg, g),
            Law::HerschelBulkley { tau_b, k, n, reg } => Self::herschel_bulkley(tau_b, k, n, reg, g),
        }
    }

    fn herschel_bulkley(tau_b: f64, k: f64, n: f64, reg: Regularisation, g: f64) -> f64 {
        // tau_B / gamma_dot, unregularised
        let yield_part = |tau_b: f64, g: f64| {
            if tau_b == 0.0 {
                0.0
            } else if g > 0.0 {
                tau_b / g
            } else {
                f64::INFINITY
            }
        };
        // K gamma_dot^(n-1): infinite at rest for n < 1, zero for n > 1
        let power = |g: f64| {
            if g > 0.0 {
                k * g.powf(n - 1.0)
            } else if n < 1.0 {
                f64::INFINITY
            } else if n == 1.0 {
                k
            } else {
                0.0
            }
        };
        match reg {
            Regularisation::Papanastasiou { m_s } => {
                let x = m_s * g;
                // tau_B (1 - e^-x) / gamma_dot = tau_B m (-expm1(-x)) / x, -> tau_B m as x -> 0
                let regularised = if x > 0.0 {
                    tau_b * m_s * (-(-x).exp_m1()) / x
                } else {
                    tau_b * m_s
                };
                // the power part turns Newtonian below gamma_dot = 1/m, as the yield part does
                let power_part = if n < 1.0 {
                    // from gamma_dot = 2/m on the cap K m^(1-n) is at least 2^(1-n) > 1.0007 times
                    // K gamma_dot^(n-1), so the minimum is the latter, to the bit, without the
                    // cap's pow (half the pow calls of the mud's pair viscosities)
                    let p = power(g);
                    if n < 0.999 && x > 2.0 {
                        p
                    } else {
                        p.min(k * m_s.powf(1.0 - n))
                    }
                } else {
                    power(g)
                };
                regularised + power_part
            }
            // bi-viscosity is the cap mu_r = ratio * K
            Regularisation::BiViscosity { ratio } => (yield_part(tau_b, g) + power(g)).min(ratio * k),
            Regularisation::Cap { max_viscosity_pa_s } => (yield_part(tau_b, g) + power(g)).min(max_viscosity_pa_s),
        }
    }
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

impl Rheology {
    /// Checks the law's parameters; `pre` is the material's field path (`fluid`, `phases[k]`).
    pub fn validate(&self, pre: &str) -> Result<(), SceneError> {
        let index = |n: f64| in_range(&format!("{pre}.rheology.index"), n, 0.05, 2.0);
        match self {
            Rheology::Inviscid => {}
            Rheology::Newtonian { viscosity_pa_s } => {
                positive(&format!("{pre}.rheology.viscosity_pa_s"), *viscosity_pa_s)?;
            }
            Rheology::PowerLaw {
                consistency_pa_sn,
                index: n,
                regularisation,
            } => {
                positive(&format!("{pre}.rheology.consistency_pa_sn"), *consistency_pa_sn)?;
                index(*n)?;
                regularisation.validate(pre)?;
            }
            Rheology::Bingham {
                yield_stress_pa,
                plastic_viscosity_pa_s,
                regularisation,
            } => {
                non_negative(&format!("{pre}.rheology.yield_stress_pa"), *yield_stress_pa)?;
                positive(
                    &format!("{pre}.rheology.plastic_viscosity_pa_s"),
                    *plastic_viscosity_pa_s,
                )?;
                regularisation.validate(pre)?;
            }
            Rheology::HerschelBulkley {
                yield_stress_pa,
                consistency_pa_sn,
                index: n,
                regularisation,
            } => {
                non_negative(&format!("{pre}.rheology.yield_stress_pa"), *yield_stress_pa)?;
                positive(&format!("{pre}.rheology.consistency_pa_sn"), *consistency_pa_sn)?;
                index(*n)?;
                regularisation.validate(pre)?;
            }
        }
        Ok(())
    }
}

impl Regularisation {
    /// Checks the parameters; `pre` is the material's field path.
    pub fn validate(&self, pre: &str) -> Result<(), SceneError> {
        match *self {
            Regularisation::Papanastasiou { m_s } => {
                positive(&format!("{pre}.rheology.regularisation.m_s"), m_s)?;
                if m_s > 1e8 {
                    return Err(invalid(
                        &format!("{pre}.rheology.regularisation.m_s"),
                        m_s,
                        "at most 1e8 s",
                    ));
                }
            }
            Regularisation::BiViscosity { ratio } => {
                if !(ratio.is_finite() && ratio > 1.0) {
                    return Err(invalid(
                        &format!("{pre}.rheology.regularisation.ratio"),
                        ratio,
                        "a finite number > 1",
                    ));
                }
            }
            Regularisation::Cap { max_viscosity_pa_s } => positive(
                &format!("{pre}.rheology.regularisation.max_viscosity_pa_s"),
                max_viscosity_pa_s,
            )?,
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Table 1 mud: tau_B = 25 Pa, K = 0.07 Pa s^0.5, n = 0.5.
    fn mud(reg: Regularisation) -> Law {
        Law::HerschelBulkley {
            tau_b: 25.0,
            k: 0.07,
            n: 0.5,
            reg,
        }
    }

    #[test]
    fn herschel_bulkley_matches_eq_27_away_from_rest() {
        for reg in [
            Regularisation::Papanastasiou { m_s: 1000.0 },
            Regularisation::BiViscosity { ratio: 1e9 },
            Regularisation::Cap {
                max_viscosity_pa_s: 1e9,
            },
        ] {
            for g in [1.0f64, 10.0, 1e3, 1e5] {
                let exact = 25.0 / g + 0.07 * g.powf(-0.5);
                // Papanastasiou differs by tau_B exp(-m g)/g: below 1e-300 here
                assert_relative_eq!(mud(reg).apparent_viscosity(g), exact, max_relative = 1e-12);
            }
        }
        // K gamma_dot^n reaches the yield stress at gamma_dot = (25 / 0.07)^2 = 1.28e5 1/s (issue 3)
        let g = (25.0f64 / 0.07).powi(2);
        assert_relative_eq!(0.07 * g.sqrt(), 25.0, max_relative = 1e-12);
    }

    #[test]
    fn papanastasiou_is_finite_and_free_of_cancellation_at_rest() {
        let law = mud(Regularisation::Papanastasiou { m_s: 100.0 });
        // plateau tau_B m = 2500 Pa s, plus the power-law part at 1/m: K m^(1-n) = 0.7 Pa s
        assert_relative_eq!(law.apparent_viscosity(0.0), 2500.0 + 0.7, max_relative = 1e-12);
        // x = m gamma_dot = 1e-12: the naive (1 - exp(-x)) / x loses all digits; expm1 does not
        let g = 1e-14;
        let yield_part = Law::HerschelBulkley {
            tau_b: 25.0,
            k: 0.0,
            n: 1.0,
            reg: Regularisation::Papanastasiou { m_s: 100.0 },
        }
        .apparent_viscosity(g);
        assert_relative_eq!(yield_part, 2500.0 * (1.0 - 0.5e-12), max_relative = 1e-15);
        // continuous and decreasing in gamma_dot
        let mut last = f64::INFINITY;
        for k in 0..200 {
            let g = 10f64.powf(-6.0 + k as f64 * 0.05);
            let mu = law.apparent_viscosity(g);
            assert!(
                mu.is_finite() && mu <= last * (1.0 + 1e-12),
                "gamma_dot {g}: {mu} after {last}"
            );
            last = mu;
        }
    }

    #[test]
    fn bingham_bi_viscosity_and_cap_bound_the_viscosity() {
        let bingham = |reg| Law::HerschelBulkley {
            tau_b: 10.0,
            k: 0.1,
            n: 1.0,
            reg,
        };
        let bi = bingham(Regularisation::BiViscosity { ratio: 1000.0 });
        assert_eq!(bi.apparent_viscosity(0.0), 100.0);
        // the critical shear rate tau_B / (mu_r - mu_B) joins the two branches continuously
        let gc = 10.0 / (100.0 - 0.1);
        assert_relative_eq!(bi.apparent_viscosity(gc), 100.0, max_relative = 1e-12);
        assert_relative_eq!(
            bi.apparent_viscosity(10.0 * gc),
            10.0 / (10.0 * gc) + 0.1,
            max_relative = 1e-12
        );
        let cap = bingham(Regularisation::Cap {
            max_viscosity_pa_s: 1e6,
        });
        assert_eq!(cap.apparent_viscosity(0.0), 1e6);
        // power laws: thinning capped at rest, thickening vanishing at rest
        let thin = Law::PowerLaw {
            k: 1.0,
            n: 0.2,
            reg: Regularisation::Cap {
                max_viscosity_pa_s: 50.0,
            },
        };
        assert_eq!(thin.apparent_viscosity(0.0), 50.0);
        assert_relative_eq!(thin.apparent_viscosity(2.0), 2f64.powf(-0.8), max_relative = 1e-12);
        let thick = Law::PowerLaw {
            k: 1.0,
            n: 1.5,
            reg: Regularisation::Cap {
                max_viscosity_pa_s: 50.0,
            },
        };
        assert_eq!(thick.apparent_viscosity(0.0), 0.0);
        assert_relative_eq!(thick.apparent_viscosity(4.0), 2.0, max_relative = 1e-12);
    }
}
