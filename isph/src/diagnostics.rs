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
        let r0 = p.rest_density[i];
        let e = (p.kernel_density[i] - r0).abs() / r0;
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
        // a pair at the support's edge (W = 0) is not a neighbour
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

/// Where one phase of a multi-phase scene is: its particles with at least three neighbours of
/// the same phase (stragglers carried off do not count), each taken as a dx x dx square.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseExtent {
    /// Leftmost and rightmost edge [m].
    pub x_min_m: f64,
    pub x_max_m: f64,
    /// Highest edge [m].
    pub y_max_m: f64,
    /// Largest vertical thickness of a column of width dx [m].
    pub thickness_m: f64,
}

/// Fluid neighbours of fluid particle i (within the support) of its own phase.
pub fn same_phase_neighbours(p: &Particles, nb: &Neighbours, i: usize) -> usize {
    nb.range(i)
        .filter(|&q| {
            let j = nb.j[q] as usize;
            j < p.n_fluid && nb.w[q] > 0.0 && p.phase[j] == p.phase[i]
        })
        .count()
}

pub fn phase_extent(p: &Particles, nb: &Neighbours, phase: u8, dx: f64) -> PhaseExtent {
    let mut e = PhaseExtent {
        x_min_m: f64::INFINITY,
        x_max_m: f64::NEG_INFINITY,
        y_max_m: f64::NEG_INFINITY,
        thickness_m: 0.0,
    };
    let mut columns: std::collections::BTreeMap<i64, (f64, f64)> = Default::default();
    for i in 0..p.n_fluid {
        if p.phase[i] != phase {
            continue;
        }
        if same_phase_neighbours(p, nb, i) < 3 {
            continue;
        }
        let q = p.pos[i];
        e.x_min_m = e.x_min_m.min(q.x - 0.5 * dx);
        e.x_max_m = e.x_max_m.max(q.x + 0.5 * dx);
        e.y_max_m = e.y_max_m.max(q.y + 0.5 * dx);
        let c = columns.entry((q.x / dx).floor() as i64).or_insert((q.y, q.y));
        c.0 = c.0.min(q.y);
        c.1 = c.1.max(q.y);
    }
    e.thickness_m = columns.values().map(|(lo, hi)| hi - lo + dx).fold(0.0, f64::max);
    e
}

/// Largest fluid speed [m/s].
pub fn max_speed(p: &Particles) -> f64 {
    p.vel[..p.n_fluid].iter().map(|v| v.norm()).fold(0.0, f64::max)
}

/// Kinetic energy of the fluid [J per m of span].
pub fn kinetic_energy(p: &Particles) -> f64 {
    // phase by phase: 0.5 m_k sum |v|^2 over the particles of phase k
    let mut sum = vec![0.0; p.n_phases];
    let mut mass = vec![0.0; p.n_phases];
    for i in 0..p.n_fluid {
        let k = p.phase[i] as usize;
        sum[k] += p.vel[i].norm_squared();
        mass[k] = p.mass[i];
    }
    sum.iter().zip(&mass).map(|(s, m)| 0.5 * m * s).sum()
}
