//! Time-step control: fixed, or adaptive from the limits that apply to the scene's physics.
//!
//!   dt_cfl   = cfl h / |v|_max                       (advection, Shao & Lo 2003)
//!   dt_visc  = viscous_number rho h^2 / mu_max       (explicit viscosity, Morris et al. 1997)
//!   dt_force = force_number sqrt(h / |a|_max)        (body and pressure accelerations, Monaghan 1992)
//!
//! and the step is shortened to land exactly on output times and on t_end.

use crate::config::{in_range, invalid, positive, SceneError};
use serde::{Deserialize, Serialize};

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

/// Largest CFL number of the adaptive step: measured on the Martin & Moyce dam break
/// (data/scenes/stability/adaptive_largest.toml), cfl = 0.6 runs, 0.75 and 1 blow up within
/// 0.08 s; 0.5 keeps a margin.
pub const MAX_CFL: f64 = 0.5;

impl TimeStep {
    /// Checks the step against the scene's end time [s].
    pub fn validate(&self, t_end_s: f64) -> Result<(), SceneError> {
        match *self {
            TimeStep::Fixed { dt_s } => {
                positive("numerics.time_step.dt_s", dt_s)?;
                if dt_s > t_end_s {
                    return Err(invalid("numerics.time_step.dt_s", dt_s, "at most numerics.t_end_s"));
                }
            }
            TimeStep::Adaptive {
                cfl,
                viscous_number,
                force_number,
                dt_max_s,
            } => {
                in_range("numerics.time_step.cfl", cfl, 1e-3, MAX_CFL)?;
                in_range("numerics.time_step.viscous_number", viscous_number, 1e-3, 0.5)?;
                in_range("numerics.time_step.force_number", force_number, 1e-3, 1.0)?;
                positive("numerics.time_step.dt_max_s", dt_max_s)?;
            }
        }
        Ok(())
    }

    /// The scene's step scale [s]: the fixed step, or the adaptive step's upper bound.
    pub fn reference_s(&self) -> f64 {
        match *self {
            TimeStep::Fixed { dt_s } => dt_s,
            TimeStep::Adaptive { dt_max_s, .. } => dt_max_s,
        }
    }
}

/// Which limit set the step (the number in `steps.csv` is the order below, from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Limiter {
    Fixed,
    Cfl,
    Viscous,
    Force,
    DtMax,
    Output,
}

impl Limiter {
    pub fn name(&self) -> &'static str {
        match self {
            Limiter::Fixed => "fixed",
            Limiter::Cfl => "cfl",
            Limiter::Viscous => "viscous",
            Limiter::Force => "force",
            Limiter::DtMax => "dt_max",
            Limiter::Output => "output",
        }
    }
}

/// The viscous number that bounds a fixed step with explicit viscosity (Morris et al. 1997).
pub const DEFAULT_VISCOUS_NUMBER: f64 = 0.125;

/// Largest Courant number |v|max dt / h that a fixed step may reach. Beyond 1 a particle crosses
/// its whole smoothing length in one step, so the neighbour lists and the predictor of Eq. (12)
/// no longer describe the step; a fixed step that gets there is refused (`SimError::StepTooLarge`)
/// rather than left to blow up. The adaptive controller's CFL number is at most 1 (scene check).
pub const MAX_COURANT: f64 = 1.0;

/// The Courant number |v|max dt / h of a step.
pub fn courant(dt: f64, s: &FlowState) -> f64 {
    s.v_max * dt / s.h
}

/// The inputs of the adaptive limits.
#[derive(Debug, Clone, Copy)]
pub struct FlowState {
    /// Smoothing length [m].
    pub h: f64,
    /// Largest fluid speed [m/s].
    pub v_max: f64,
    /// Largest fluid acceleration of the last step (gravity at the first) [m/s^2].
    pub a_max: f64,
    /// Largest kinematic viscosity [m^2/s], if the scene is viscous.
    pub nu_max: Option<f64>,
}

/// The step from `t` that the controller allows, before output clipping.
pub fn choose(ts: &TimeStep, s: &FlowState) -> (f64, Limiter) {
    match *ts {
        // an explicit viscous term is unstable above its limit, so even a fixed step obeys it
        TimeStep::Fixed { dt_s } => match s.nu_max {
            Some(nu) if nu > 0.0 && DEFAULT_VISCOUS_NUMBER * s.h * s.h / nu < dt_s => {
                (DEFAULT_VISCOUS_NUMBER * s.h * s.h / nu, Limiter::Viscous)
            }
            _ => (dt_s, Limiter::Fixed),
        },
        TimeStep::Adaptive {
            cfl,
            viscous_number,
            force_number,
            dt_max_s,
        } => {
            let mut best = (dt_max_s, Limiter::DtMax);
            let mut consider = |dt: f64, l: Limiter| {
                if dt.is_finite() && dt > 0.0 && dt < best.0 {
                    best = (dt, l);
                }
            };
            if s.v_max > 0.0 {
                consider(cfl * s.h / s.v_max, Limiter::Cfl);
            }
            if let Some(nu) = s.nu_max {
                if nu > 0.0 {
                    consider(viscous_number * s.h * s.h / nu, Limiter::Viscous);
                }
            }
            if s.a_max > 0.0 {
                consider(force_number * (s.h / s.a_max).sqrt(), Limiter::Force);
            }
            best
        }
    }
}

/// Shortens dt so that the step ends exactly on the next event time (output or t_end) when it
/// would pass it or stop just short of it.
pub fn clip_to_event(t: f64, dt: f64, limiter: Limiter, next_event: f64) -> (f64, Limiter) {
    let gap = next_event - t;
    if gap <= 0.0 {
        return (dt, limiter);
    }
    if dt >= gap * (1.0 - 1e-9) {
        (gap, Limiter::Output)
    } else if dt > 0.5 * gap && limiter != Limiter::Fixed {
        // two nearly equal steps instead of a long one and a sliver
        (0.5 * gap, Limiter::Output)
    } else {
        (dt, limiter)
    }
}
