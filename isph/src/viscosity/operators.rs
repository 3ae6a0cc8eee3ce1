//! The viscous stress divergence (1/rho) div tau of Eq. (2), discretised as the paper's Eq. (23)
//!
//!   (1/rho) div tau_i = sum_j m_j (tau_i / rho_i^2 + tau_j / rho_j^2) . grad_i W_ij,
//!
//! with tau = 2 mu S (Eq. 3) and S from velocity gradients in the difference form of Eq. (24),
//!
//!   (grad v)_i = sum_j V_j (v_j - v_i) (x) grad_i W_ij,     V_j = m_j / rho_j,
//!
//! which is exact for uniform velocity (no kernel-gradient correction is applied). The
//! viscosity enters as one value per particle, so a rheology (Herschel-Bulkley) or an eddy
//! viscosity (Smagorinsky) only has to fill that array.
//!
//! Wall particles carry the mirrored fluid velocity v_w = -sum_f omega_wf v_f for no-slip and
//! the copy +sum_f omega_wf v_f for free slip (Adami et al. 2012, Eq. 22, walls at rest).

use crate::geometry::Vec2;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use nalgebra::Matrix2;
use rayon::prelude::*;

/// Velocity of every particle as the viscous term sees it: the fluid's own, and at walls the
/// extrapolation above. `free_slip[k]` refers to wall particle `n_fluid + k`.
pub fn viscous_velocities(p: &Particles, nb: &Neighbours, free_slip: &[bool]) -> Vec<Vec2> {
    let nf = p.n_fluid;
    let mut v = p.vel.clone();
    v[nf..].par_iter_mut().enumerate().for_each(|(k, vw)| {
        let w = nf + k;
        let mut s = Vec2::zeros();
        let mut ws = 0.0;
        for q in nb.range(w) {
            s += p.vel[nb.j[q] as usize] * nb.w[q];
            ws += nb.w[q];
        }
        *vw = if ws > 0.0 {
            let mean = s / ws;
            if free_slip[k] {
                mean
            } else {
                -mean
            }
        } else {
            Vec2::zeros()
        };
    });
    v
}

/// Velocity gradient tensor G_ab = d v_a / d x_b, Eq. (24), of particles `0..rows`: `p.n_fluid`
/// for the fluid, `p.len()` to include the walls (which only Eq. 23 needs).
pub fn velocity_gradients(p: &Particles, nb: &Neighbours, v: &[Vec2], rows: usize) -> Vec<Matrix2<f64>> {
    (0..rows)
        .into_par_iter()
        .map(|i| {
            let mut g = Matrix2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                let grad = nb.rij[q] * nb.f[q];
                g += (v[j] - v[i]) * grad.transpose() * (p.mass[j] / p.density[j]);
            }
            g
        })
        .collect()
}

/// Shear rate gamma_dot = sqrt(2 S:S) of Eq. (26) [1/s].
#[inline]
pub fn shear_rate(g: &Matrix2<f64>) -> f64 {
    let s = (g + g.transpose()) * 0.5;
    (2.0 * (s[(0, 0)].powi(2) + s[(1, 1)].powi(2) + 2.0 * s[(0, 1)].powi(2))).sqrt()
}

/// Viscous acceleration (1/rho) div tau of every fluid particle, Eq. (23), for the dynamic
/// viscosity `mu[i]` [Pa s] of every particle (walls included).
pub fn stress_divergence(p: &Particles, nb: &Neighbours, grads: &[Matrix2<f64>], mu: &[f64]) -> Vec<Vec2> {
    let tau: Vec<Matrix2<f64>> = grads
        .par_iter()
        .zip(mu.par_iter())
        .map(|(g, mu)| (g + g.transpose()) * *mu)
        .collect();
    (0..p.n_fluid)
        .into_par_iter()
        .map(|i| {
            let ri = p.density[i];
            let ti = tau[i] / (ri * ri);
            let mut a = Vec2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                let rj = p.density[j];
                let t = ti + tau[j] / (rj * rj);
                a += t * (nb.rij[q] * (nb.f[q] * p.mass[j]));
            }
            a
        })
        .collect()
}

/// Viscous acceleration in the form of Morris, Fox & Zhu (1997, Eq. 29), a Laplacian of the
/// velocity, with one viscosity per pair, `pair_mu[q]` for pair q of the neighbour list (Morris
/// et al. use (mu_i + mu_j) / 2; see `pair_viscosities` for the one used here):
///
///   a_i = sum_j m_j 2 mu_ij / (rho_i rho_j) (r_ij . grad_i W_ij) / (r_ij^2 + eta^2) (v_i - v_j).
///
/// Its stencil is compact, so it damps the two-spacing velocity mode that the double sum of
/// Eqs. (23)-(24) leaves alone (measured: a row-to-row oscillation of 12 % of u_max near the
/// walls of start-up Poiseuille flow after 0.11 s with Eq. 23, none with this form).
pub fn morris(p: &Particles, nb: &Neighbours, v: &[Vec2], pair_mu: &[f64], eta: f64) -> Vec<Vec2> {
    let eta2 = eta * eta;
    (0..p.n_fluid)
        .into_par_iter()
        .map(|i| {
            let mut a = Vec2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                let r2 = nb.rij[q].norm_squared();
                let c = p.mass[j] * 2.0 * pair_mu[q] / (p.density[i] * p.density[j]) * nb.f[q] * r2 / (r2 + eta2);
                a += (v[i] - v[j]) * c;
            }
            a
        })
        .collect()
}

/// The pair velocity gradient of fluid particle i and neighbour j: the mean of the particle
/// gradients (Eq. 24; the fluid particle's own for a wall neighbour) with its component along
/// the pair replaced by the pair's own difference,
///
///   G_ij = Gbar + ((v_j - v_i)/|r_ij| - Gbar e) (x) e,    e = (r_j - r_i)/|r_ij|,
///
/// the face-gradient correction of finite volumes (Jasak 1996, Eq. 3.34 in spirit). A pair
/// viscosity mu(gamma_dot(G_ij)) then sees the same rate as the pair's flux v_i - v_j; for a
/// yield-stress fluid, where mu ~ tau_B / gamma_dot, a mismatch between the two rates would
/// multiply tau_B by their ratio.
#[inline]
pub fn pair_gradient(gi: &Matrix2<f64>, gj: Option<&Matrix2<f64>>, vi: Vec2, vj: Vec2, rij: Vec2) -> Matrix2<f64> {
    let gbar = match gj {
        Some(gj) => (gi + gj) * 0.5,
        None => *gi,
    };
    let r = rij.norm();
    if r == 0.0 {
        return gbar;
    }
    let e = -rij / r; // from i to j
    let along = (vj - vi) / r;
    gbar + (along - gbar * e) * e.transpose()
}
