//! Run diagnostics: the density error of Eq. (28), the surge front, mass and energy.

use crate::neighbours::Neighbours;
use crate::particles::Particles;

/// Density error of the paper's Eq. (28),
///
///   E_d = (1/N') sum_i |rho_i - rho_0| / rho_0,
///
/// where rho_i is the kernel-sum density at r* scaled so that a full lattice gives rho_0 (see
/// `pressure::kernel_density`). Returned as (E_d over the N' fluid particles off the free
/// surface, E_d over all fluid particles, max over fluid particles off the free surface).
/// Free-surface particles are reported apart because their kernel sum is truncated by the
/// missing air, not compressed: including them measures the surface length, not the solver.
pub fn density_error(p: &Particles) -> (f64, f64, f64) {
    let (mut s_in, mut n_in, mut s_all, mut max_in) = (0.0, 0usize, 0.0, 0.0f64);
    for i in 0..p.n_fluid {
        let e = (p.kernel_density[i] - p.rho0).abs() / p.rho0;
        s_all += e;
        if !p.free_surface[i] {
            s_in += e;
            n_in += 1;
            max_in = max_in.max(e);
        }
    }
    let nf = p.n_fluid.max(1) as f64;
    (if n_in > 0 { s_in / n_in as f64 } else { 0.0 }, s_all / nf, max_in)
}

/// Front position [m]: the largest x of a fluid particle with at least three fluid neighbours
/// (isolated droplets do not count), plus dx/2, the half spacing a particle occupies; a column of
/// width L starting at a wall at x = 0 has its front at exactly L.
pub fn front_position(p: &Particles, nb: &Neighbours, dx: f64) -> f64 {
    let mut x = f64::NEG_INFINITY;
    for i in 0..p.n_fluid {
        // pairs of a Verlet list beyond the support (W = 0) are not neighbours
        let fluid_nbrs = nb
            .range(i)
            .filter(|&q| (nb.j[q] as usize) < p.n_fluid && nb.w[q] > 0.0)
            .count();
        if fluid_nbrs >= 3 && p.pos[i].x > x {
            x = p.pos[i].x;
        }
    }
    x + 0.5 * dx
}

/// Largest fluid speed [m/s].
pub fn max_speed(p: &Particles) -> f64 {
    p.vel[..p.n_fluid].iter().map(|v| v.norm()).fold(0.0, f64::max)
}

/// Kinetic energy of the fluid [J per m of span].
pub fn kinetic_energy(p: &Particles) -> f64 {
    0.5 * p.mass * p.vel[..p.n_fluid].iter().map(|v| v.norm_squared()).sum::<f64>()
}
