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
//! Wall particles show the velocity of the wall method the scene chose (`boundary`): the
//! Adami et al. (2012) mirror per wall particle, or the Morris et al. (1997) mirror per pair
//! (`boundary::morris1997::neighbour_velocity`).

use crate::boundary::morris1997::neighbour_velocity;
use crate::geometry::Vec2;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use crate::viscosity::config::PairRate;
use nalgebra::Matrix2;
use rayon::prelude::*;

/// Velocity gradient tensor G_ab = d v_a / d x_b, Eq. (24), of particles `0..rows`: `p.n_fluid`
/// for the fluid, `p.len()` to include the walls (which only Eq. 23 needs).
/// `ratios` as in `neighbour_velocity` (empty: every neighbour shows `v[j]`).
pub fn velocity_gradients(
    p: &Particles,
    nb: &Neighbours,
    v: &[Vec2],
    rows: usize,
    ratios: &[f64],
) -> Vec<Matrix2<f64>> {
    (0..rows)
        .into_par_iter()
        .map(|i| {
            let mut g = Matrix2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                let grad = nb.rij[q] * nb.f[q];
                let vj = if i < p.n_fluid {
                    neighbour_velocity(v, i, j, q, ratios)
                } else {
                    v[j]
                };
                g += (vj - v[i]) * grad.transpose() * (p.mass[j] / p.density[j]);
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

/// The symmetric SPH divergence of a tensor field, Eq. (23)'s sum, for every fluid particle:
///
///   a_i = sum_j m_j (T_i / rho_i^2 + T_j / rho_j^2) . grad_i W_ij,
///
/// over every neighbour, or with `fluid_only` over fluid neighbours alone (`t` then needs the
/// fluid rows only).
fn tensor_divergence(p: &Particles, nb: &Neighbours, t: &[Matrix2<f64>], fluid_only: bool) -> Vec<Vec2> {
    let nf = p.n_fluid;
    (0..nf)
        .into_par_iter()
        .map(|i| {
            let ri = p.density[i];
            let ti = t[i] / (ri * ri);
            let mut a = Vec2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                if fluid_only && j >= nf {
                    continue;
                }
                let rj = p.density[j];
                let tij = ti + t[j] / (rj * rj);
                a += tij * (nb.rij[q] * (nb.f[q] * p.mass[j]));
            }
            a
        })
        .collect()
}

/// Viscous acceleration (1/rho) div tau of every fluid particle, Eq. (23), for the dynamic
/// viscosity `mu[i]` [Pa s] of every particle (walls included).
pub fn stress_divergence(p: &Particles, nb: &Neighbours, grads: &[Matrix2<f64>], mu: &[f64]) -> Vec<Vec2> {
    let tau: Vec<Matrix2<f64>> = grads
        .par_iter()
        .zip(mu.par_iter())
        .map(|(g, mu)| (g + g.transpose()) * *mu)
        .collect();
    tensor_divergence(p, nb, &tau, false)
}

/// The Morris pair coefficient of pair q of fluid particle i [1/s],
///
///   m_j 2 mu / (rho_i rho_j) (r_ij . grad_i W_ij) / (r_ij^2 + eta^2) <= 0,
///
/// so that the pair's acceleration is c (v_i - v_j); `eta2` = eta^2 [m^2]. The implicit system,
/// the wall loads and the wall function take its negative, c_ij >= 0.
#[inline]
pub fn morris_coefficient(p: &Particles, nb: &Neighbours, i: usize, q: usize, mu: f64, eta2: f64) -> f64 {
    let j = nb.j[q] as usize;
    let r2 = nb.rij[q].norm_squared();
    p.mass[j] * 2.0 * mu / (p.density[i] * p.density[j]) * nb.f[q] * r2 / (r2 + eta2)
}

/// The explicit transpose term of `ViscousOperator::MorrisTranspose`,
///
///   a_i = sum_{j fluid} m_j (T_i / rho_i^2 + T_j / rho_j^2) . grad_i W_ij,
///   T = mu ((grad v)^T - I tr(grad v)),
///
/// the Eq. (23) sum over fluid neighbours only (a missing neighbour counts as T_j = -T_i, so the
/// term carries no traction across a wall or the free surface: at a no-slip wall
/// (grad v)^T . n = grad v_n = 0). For a constant mu its continuum limit vanishes
/// (div (grad v)^T = grad div v); `mu` the particle viscosities [Pa s].
pub fn transpose_term(p: &Particles, nb: &Neighbours, grads: &[Matrix2<f64>], mu: &[f64]) -> Vec<Vec2> {
    let nf = p.n_fluid;
    let t: Vec<Matrix2<f64>> = grads[..nf]
        .par_iter()
        .zip(mu[..nf].par_iter())
        .map(|(g, mu)| (g.transpose() - Matrix2::identity() * g.trace()) * *mu)
        .collect();
    tensor_divergence(p, nb, &t, true)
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
///
/// With `full` the pair term acts on `pair_difference(v_i - v_j, r_ij, true)`, the full-stress
/// pair form (`ViscousOperator::FullStress`).
#[allow(clippy::too_many_arguments)]
pub fn morris(
    p: &Particles,
    nb: &Neighbours,
    v: &[Vec2],
    pair_mu: &[f64],
    eta: f64,
    ratios: &[f64],
    full: bool,
) -> Vec<Vec2> {
    let eta2 = eta * eta;
    (0..p.n_fluid)
        .into_par_iter()
        .map(|i| {
            let mut a = Vec2::zeros();
            for q in nb.range(i) {
                let j = nb.j[q] as usize;
                let c = morris_coefficient(p, nb, i, q, pair_mu[q], eta2);
                a += pair_difference(v[i] - neighbour_velocity(v, i, j, q, ratios), nb.rij[q], full) * c;
            }
            a
        })
        .collect()
}

/// The velocity difference v_ij = v_i - v_j a pair term acts on: v_ij itself (Morris), or with
/// `full` (d + 2) e (e . v_ij), d = 2, e = r_ij / |r_ij|, the central-force term of Espanol &
/// Revenga (2003), whose continuum limit with the pair viscosity is
/// div(mu (grad v + grad v^T + I div v)) (the isotropic fourth moment of the kernel gives the
/// gradient, its transpose and the trace with equal weights; the Morris form is the gradient
/// alone).
#[inline]
pub fn pair_difference(dv: Vec2, rij: Vec2, full: bool) -> Vec2 {
    if !full {
        return dv;
    }
    let r2 = rij.norm_squared();
    if r2 > 0.0 {
        rij * (4.0 * rij.dot(&dv) / r2)
    } else {
        Vec2::zeros()
    }
}

/// The pair velocity gradient of fluid particle i and neighbour j, from the mean of the
/// particle gradients Gbar (Eq. 24; the fluid particle's own for a wall neighbour) and the
/// pair's own difference d = (v_j - v_i)/|r_ij| along e = (r_j - r_i)/|r_ij|:
///
/// - `Face`: G_ij = Gbar + (d - Gbar e) (x) e, the face-gradient correction of finite volumes
///   (Jasak 1996, Eq. 3.34 in spirit): Gbar with its component along the pair replaced by d.
/// - `Secant`: G_ij = +-Gbar |d| / |Gbar e| (the sign of d . Gbar e), Gbar rescaled so that the
///   difference it predicts along the pair has the magnitude of d; in a unidirectional shear
///   flow this is the secant rate (u_j - u_i)/(y_j - y_i) at any angle of the pair, with none of
///   the kernel smoothing of Gbar. The ratio of magnitudes, not the projection
///   d . Gbar e / |Gbar e|^2: noise in Gbar biases the projection low (measured: Bingham channel
///   L2 6.3 %, against 1.1-3.4 % with the ratio). Where Gbar explains less than half of d (|Gbar e| < |d|/2: a
///   rotation or noise, not a mean shear) it falls back to `Face`.
///
/// A pair viscosity mu(gamma_dot(G_ij)) then sees the rate of the pair's own flux v_i - v_j; for
/// a yield-stress fluid, where mu ~ tau_B / gamma_dot, a mismatch between the two rates would
/// multiply tau_B by their ratio.
#[inline]
pub fn pair_gradient(
    gi: &Matrix2<f64>,
    gj: Option<&Matrix2<f64>>,
    vi: Vec2,
    vj: Vec2,
    rij: Vec2,
    rate: PairRate,
) -> Matrix2<f64> {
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
    let ge = gbar * e;
    if rate == PairRate::Secant {
        let n2 = ge.norm_squared();
        if n2 > 0.0 && n2 >= 0.25 * along.norm_squared() {
            return gbar * (along.norm() / n2.sqrt()).copysign(along.dot(&ge));
        }
    }
    gbar + (along - ge) * e.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Kernel, KernelKind};
    use approx::assert_relative_eq;

    /// A rigid rotation v = Omega (-y, x) has no strain, so div(2 mu S) = 0 for any viscosity
    /// field. With mu = mu0 (1 + x / L) the Morris form, div(mu grad v), gives the spurious
    /// (1/rho) dmu/dx dv/dx = (0, Omega mu0 / (rho L)); the transpose term gives its negative,
    /// so Morris + transpose (`ViscousOperator::MorrisTranspose`) is free of it. Interior of
    /// a 40 x 40 lattice (no walls, more than a support from the edges), pair viscosity the
    /// mean of the two particles'.
    #[test]
    fn transpose_term_cancels_the_morris_forms_spurious_force_on_a_rotation() {
        let (n, dx, rho, omega, mu0, l) = (40usize, 1e-3, 1000.0, 2.0, 0.5, 0.02);
        let kernel = Kernel::new(KernelKind::CubicSpline, 1.3 * dx);
        let pos: Vec<Vec2> = (0..n * n)
            .map(|k| Vec2::new((k % n) as f64 * dx - 0.02, (k / n) as f64 * dx - 0.02))
            .collect();
        let m = pos.len();
        let vel: Vec<Vec2> = pos.iter().map(|r| Vec2::new(-r.y, r.x) * omega).collect();
        let p = Particles {
            n_fluid: m,
            pos: pos.clone(),
            vel: vel.clone(),
            pressure: vec![0.0; m],
            kernel_density: vec![rho; m],
            density: vec![rho; m],
            free_surface: vec![false; m],
            phase: vec![0; m],
            mass: vec![rho * dx * dx; m],
            rest_density: vec![rho; m],
            n_phases: 1,
        };
        let nb = crate::neighbours::build(&p.pos, m, &kernel, None);
        let mu: Vec<f64> = pos.iter().map(|r| mu0 * (1.0 + r.x / l)).collect();
        let mut pair_mu = vec![0.0; nb.start[m]];
        nb.for_each_pair(&mut pair_mu, m, |i, q, v| *v = 0.5 * (mu[i] + mu[nb.j[q] as usize]));
        let grads = velocity_gradients(&p, &nb, &vel, m, &[]);
        let a_m = morris(&p, &nb, &vel, &pair_mu, 0.1 * 1.3 * dx, &[], false);
        let a_t = transpose_term(&p, &nb, &grads, &mu);
        let a_f = morris(&p, &nb, &vel, &pair_mu, 0.1 * 1.3 * dx, &[], true);
        let spurious = omega * mu0 / (rho * l);
        let inner = |r: &Vec2| r.x.abs() < 0.012 && r.y.abs() < 0.012;
        for i in (0..m).filter(|&i| inner(&pos[i])) {
            // the lattice's sums are exact for linear fields up to eta^2 / r^2 (1 %) in Morris
            assert_relative_eq!(a_m[i].y, spurious, max_relative = 0.02);
            assert!(a_m[i].x.abs() < 0.02 * spurious, "{}", a_m[i].x);
            // the sum: measured 2.1 % of the spurious force, what the lattice's kernel moments
            // and the Morris form's eta^2 leave (each about 1 %); bound 4 %, against 100 %
            // without the term
            let sum = a_m[i] + a_t[i];
            assert!(sum.norm() < 0.04 * spurious, "particle {i}: {sum:?} against {spurious}");
            // the full-stress pair form's limit, div(mu (grad v + grad v^T + I div v)), is 0
            // here too; the same bound
            assert!(
                a_f[i].norm() < 0.04 * spurious,
                "full stress, particle {i}: {:?}",
                a_f[i]
            );
        }
    }

    /// Simple shear u = s y whose particle gradients are smeared to 1.3 s (as a kernel smooths a
    /// curved profile): the face rate of an inclined pair keeps part of the smeared value, the
    /// secant rate is the pair's own (u_j - u_i)/(y_j - y_i) at any angle.
    #[test]
    fn secant_rate_is_the_pairs_own_in_simple_shear() {
        let s = 100.0;
        let smeared = Matrix2::new(0.0, 1.3 * s, 0.0, 0.0);
        for deg in [30.0f64, 45.0, 60.0, 90.0] {
            let e = Vec2::new(deg.to_radians().cos(), deg.to_radians().sin());
            let r = 2.0e-4;
            let (vi, vj) = (Vec2::zeros(), Vec2::new(s * r * e.y, 0.0));
            let rij = -e * r;
            let secant = pair_gradient(&smeared, Some(&smeared), vi, vj, rij, PairRate::Secant);
            assert_relative_eq!(shear_rate(&secant), s, max_relative = 1e-12);
            let face = pair_gradient(&smeared, Some(&smeared), vi, vj, rij, PairRate::Face);
            if deg < 90.0 {
                assert!(
                    shear_rate(&face) > 1.01 * s,
                    "face rate at {deg} deg: {}",
                    shear_rate(&face)
                );
            } else {
                assert_relative_eq!(shear_rate(&face), s, max_relative = 1e-12);
            }
        }
        // a pair difference the mean gradient does not explain (|Gbar e| < |d|/2) keeps the face
        // rate instead of an unbounded rescaling
        let e = Vec2::new(1.0, 0.0);
        let (vi, vj) = (Vec2::zeros(), Vec2::new(0.0, s * 2.0e-4));
        let a = pair_gradient(&smeared, None, vi, vj, -e * 2.0e-4, PairRate::Secant);
        let b = pair_gradient(&smeared, None, vi, vj, -e * 2.0e-4, PairRate::Face);
        assert_eq!(a, b);
    }
}
