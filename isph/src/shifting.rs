//! Particle shifting of Lind, Xu, Stansby & Rogers (2012), J. Comput. Phys. 231:
//!
//!   dr_i = -D_i grad C_i,   D_i = A h |v_i| dt,
//!   grad C_i = sum_j V_j [1 + R (W_ij / W(dx))^n] grad_i W_ij,  R = 0.2, n = 4 (their Eq. 9),
//!
//! with wall particles in the sum (a wall is "full" of particles), and, for particles on the
//! free surface, only the component tangent to the surface (normal = -grad C / |grad C|),
//! so that shifting never pulls the surface inward or pushes it outward. With that normal the
//! tangential part of -grad C is zero: a free-surface particle is not shifted. Each shift is
//! capped. With `surface_band` the particles within a support of a free-surface particle are
//! not shifted either: their grad C holds the surface's missing neighbours, and a shift down it
//! pushes them out along the surface, which lengthens a thin tongue (measured on the mud dam
//! break, docs/convergence.md, "Shifting near the free surface").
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
    /// Leave the particles within a support of a free-surface particle unshifted as well as
    /// the free-surface particles themselves; default false (only the free surface).
    #[serde(default)]
    pub surface_band: bool,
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
pub fn shifts(p: &Particles, nb: &Neighbours, kernel: &Kernel, dx: f64, dt: f64, settings: &Shifting) -> Vec<Vec2> {
    let w_dx = kernel.w(dx);
    let (coefficient, max_shift) = (settings.coefficient, settings.max_shift_over_dx * dx);
    let nf = p.n_fluid;
    (0..nf)
        .into_par_iter()
        .map(|i| {
            if settings.surface_band
                && nb
                    .range(i)
                    .any(|q| (nb.j[q] as usize) < nf && p.free_surface[nb.j[q] as usize])
            {
                return Vec2::zeros();
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;

    /// A perturbed block whose top row is the free surface: the band leaves every particle
    /// within a support of that row unshifted, and shifts the rest exactly as without it.
    #[test]
    fn the_surface_band_leaves_the_particles_next_to_the_free_surface_unshifted() {
        let (nx, ny, dx, rho) = (16usize, 12usize, 1e-3, 1000.0);
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * dx);
        let pos: Vec<Vec2> = (0..nx * ny)
            .map(|k| {
                let (i, j) = (k % nx, k / nx);
                // a deterministic disorder of a tenth of a spacing
                let e = Vec2::new(((k * 37) % 11) as f64 - 5.0, ((k * 17) % 7) as f64 - 3.0) * (0.02 * dx);
                Vec2::new(i as f64 * dx, j as f64 * dx) + e
            })
            .collect();
        let m = pos.len();
        let top = (ny - 1) as f64 * dx - 0.5 * dx;
        let p = Particles {
            n_fluid: m,
            pos: pos.clone(),
            vel: vec![Vec2::new(1.0, 0.0); m],
            pressure: vec![0.0; m],
            kernel_density: vec![rho; m],
            density: vec![rho; m],
            free_surface: pos.iter().map(|r| r.y > top).collect(),
            phase: vec![0; m],
            mass: vec![rho * dx * dx; m],
            rest_density: vec![rho; m],
            n_phases: 1,
        };
        let nb = crate::neighbours::build(&p.pos, m, &kernel, None);
        let mut settings = Shifting {
            coefficient: 2.0,
            max_shift_over_dx: 0.2,
            surface_band: false,
        };
        let plain = shifts(&p, &nb, &kernel, dx, 1e-3, &settings);
        settings.surface_band = true;
        let band = shifts(&p, &nb, &kernel, dx, 1e-3, &settings);
        let near = |i: usize| nb.range(i).any(|q| p.free_surface[nb.j[q] as usize]);
        let (mut n_near, mut n_far) = (0, 0);
        for i in 0..m {
            if p.free_surface[i] {
                // unshifted either way (the tangential projection leaves round-off)
                assert!(plain[i].norm() < 1e-15 * dx, "{:?}", plain[i]);
                assert_eq!(band[i], Vec2::zeros());
            } else if near(i) {
                n_near += 1;
                assert_eq!(band[i], Vec2::zeros(), "particle {i}");
                assert!(plain[i].norm() > 0.0, "particle {i} is shifted without the band");
            } else {
                n_far += 1;
                assert_eq!(band[i], plain[i], "particle {i}");
            }
        }
        assert!(n_near >= 2 * nx && n_far >= nx, "{n_near} near, {n_far} far");
    }
}
