//! Particle shifting of Lind, Xu, Stansby & Rogers (2012), J. Comput. Phys. 231:
//!
//!   dr_i = -D_i grad C_i,   D_i = A h |v_i| dt,
//!   grad C_i = sum_j V_j [1 + R (W_ij / W(dx))^n] grad_i W_ij,  R = 0.2, n = 4 (their Eq. 9),
//!
//! with wall particles in the sum (a wall is "full" of particles), and, for particles on the
//! free surface, only the component tangent to the surface (normal = -grad C / |grad C|),
//! so that shifting never pulls the surface inward or pushes it outward. Each shift is capped.
//! The velocity of a shifted particle is corrected to first order, v += (grad v) dr (Xu, Stansby &
//! Laurence 2009; Lind et al. 2012, Sec. 3.2), with grad v from Eq. (24) and mirrored wall
//! velocities: without it a particle shifted across a sheared layer keeps the velocity of the
//! layer it left (measured in Bingham Poiseuille flow: profile noise of 3.6 % of u_max).

use crate::config::{in_range, SceneError};
use crate::geometry::Vec2;
use crate::kernel::Kernel;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use rayon::prelude::*;

use serde::{Deserialize, Serialize};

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

impl Shifting {
    pub fn validate(&self) -> Result<(), SceneError> {
        in_range("shifting.coefficient", self.coefficient, 0.0, 10.0)?;
        in_range("shifting.max_shift_over_dx", self.max_shift_over_dx, 0.0, 0.5)
    }
}

/// Shift of every fluid particle [m].
pub fn shifts(
    p: &Particles,
    nb: &Neighbours,
    kernel: &Kernel,
    dx: f64,
    dt: f64,
    coefficient: f64,
    max_shift: f64,
) -> Vec<Vec2> {
    let w_dx = kernel.w(dx);
    (0..p.n_fluid)
        .into_par_iter()
        .map(|i| {
            let mut grad_c = Vec2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                let ratio = nb.w[q] / w_dx;
                let corr = 1.0 + 0.2 * ratio.powi(4);
                grad_c += nb.rij[q] * (p.mass[j] / p.density[j] * corr * nb.f[q]);
            }
            let d = coefficient * kernel.h * p.vel[i].norm() * dt;
            let mut s = -grad_c * d;
            if p.free_surface[i] {
                let gn = grad_c.norm();
                if gn > 0.0 {
                    let n = -grad_c / gn;
                    s -= n * s.dot(&n);
                }
            }
            let len = s.norm();
            if len > max_shift {
                s *= max_shift / len;
            }
            s
        })
        .collect()
}
