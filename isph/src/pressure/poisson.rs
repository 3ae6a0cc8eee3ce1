//! Assembly of the pressure Poisson equation (paper Eq. 15) in `sprs` CSR form.
//!
//! Unknowns are the fluid particles off the free surface; free-surface particles carry the
//! Dirichlet value P = 0. The Laplacian is Eq. (21) (Cummins & Rudman 1999),
//!
//!   L_i = sum_j m_j 8/(rho_i + rho_j)^2 (P_i - P_j) r_ij . grad_i W_ij / (r_ij^2 + eta^2),
//!
//! and the source is Eq. (19), div V* / dt. Wall particles are not unknowns: their pressure is
//! the affine extrapolation P_w = sum_f omega_wf P_f + kappa_w of `boundary::adami2012`, substituted into the
//! rows of the fluid particles that see them. That substitution is what makes the matrix
//! non-symmetric next to walls; away from walls the matrix is symmetric and an M-matrix.
//! Rows are multiplied by -1, so the diagonal is positive.

use crate::boundary::adami2012::WallPressure;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use crate::sparse::{self, RowChunk};
use rayon::prelude::*;

const CHUNK: usize = 256;

/// One chunk's rows, right-hand sides, symmetric so far.
type ChunkRows = (RowChunk, Vec<f64>, bool);

/// The missing part of a free-surface particle's support is filled with ghost air at P = 0 with
/// twice the lattice coefficient: in the 1-D limit that puts P = 0 half a spacing beyond the
/// outermost particles, where the surface of the fluid they represent lies (a column of N
/// particles of spacing dx is N dx deep), so a tank at rest gets P = rho g (H - y).
const AIR_FACTOR: f64 = 2.0;

/// The assembled system A P = b over the unknown particles.
pub struct PoissonSystem {
    pub matrix: sparse::Csr,
    pub rhs: Vec<f64>,
    /// Particle index of each row.
    pub particle: Vec<u32>,
    /// True when no wall term entered the matrix, which is then symmetric.
    pub symmetric: bool,
}

/// Row index of each fluid particle, or u32::MAX for Dirichlet particles (P = 0): the
/// free-surface ones when `surface_dirichlet`, and `pinned`.
pub fn number_unknowns(p: &Particles, surface_dirichlet: bool, pinned: Option<usize>) -> (Vec<u32>, Vec<u32>) {
    let mut row_of = vec![u32::MAX; p.n_fluid];
    let mut particle = Vec::new();
    for (i, row) in row_of.iter_mut().enumerate() {
        if !(surface_dirichlet && p.free_surface[i]) && Some(i) != pinned {
            *row = particle.len() as u32;
            particle.push(i as u32);
        }
    }
    (row_of, particle)
}

/// How the free surface enters the system.
#[derive(Debug, Clone, Copy)]
pub enum Surface {
    /// P = 0 on free-surface particles.
    Dirichlet,
    /// Free-surface particles add `full - sum_j c_ij` (ghost air at P = 0) to their diagonal,
    /// `full[k]` being sum_j c_ij over a full lattice of phase k.
    GhostAir { full: [f64; crate::material::MAX_PHASES] },
}

/// sum_j c_ij of Eq. (21) over a full square lattice at rho_0: what a particle deep in the fluid
/// has on its diagonal.
pub fn full_lattice_coefficient(kernel: &crate::kernel::Kernel, dx: f64, mass: f64, rho0: f64, eta: f64) -> f64 {
    let n = (kernel.support() / dx).ceil() as i64 + 1;
    let mut s = 0.0;
    for j in -n..=n {
        for i in -n..=n {
            let r2 = ((i * i + j * j) as f64) * dx * dx;
            if r2 > 0.0 {
                s += -mass * 8.0 / (4.0 * rho0 * rho0) * kernel.dw_over_r(r2.sqrt()) * r2 / (r2 + eta * eta);
            }
        }
    }
    s
}

/// Assembles Eq. (15) with the Laplacian (21) and the source `source[i]` = div V*_i / dt.
/// `pinned` is a particle held at P = 0 when the fluid has no free surface.
pub fn assemble(
    p: &Particles,
    nb: &Neighbours,
    wall: &WallPressure,
    source: &[f64],
    eta: f64,
    surface: Surface,
    pinned: Option<usize>,
) -> PoissonSystem {
    let (row_of, particle) = number_unknowns(p, matches!(surface, Surface::Dirichlet), pinned);
    let n = particle.len();
    let nf = p.n_fluid;
    let eta2 = eta * eta;
    let chunks: Vec<ChunkRows> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let rows = c * CHUNK..((c + 1) * CHUNK).min(n);
            let mut out = RowChunk::with_capacity(rows.len(), 30);
            let mut rhs = Vec::with_capacity(rows.len());
            let mut sym = true;
            let mut entries: Vec<(usize, f64)> = Vec::with_capacity(96);
            for r in rows {
                let i = particle[r] as usize;
                let rho_i = p.density[i];
                let mut diag = 0.0;
                let mut b = -source[i];
                entries.clear();
                for q in nb.range(i) {
                    if nb.f[q] == 0.0 {
                        continue; // a pair at the support's edge (dW/dr = 0) adds no entry
                    }
                    let j = nb.j[q] as usize;
                    let r2 = nb.rij[q].norm_squared();
                    let rs = rho_i + p.density[j];
                    // c_ij > 0: minus the coefficient of (P_i - P_j) in Eq. (21), with m_j
                    // replaced by the pair mean (m_i + m_j)/2: the same for one phase, and
                    // symmetric across two (the flux then sees 4 V / (rho_i + rho_j))
                    let m = 0.5 * (p.mass[i] + p.mass[j]);
                    let c_ij = -m * 8.0 / (rs * rs) * nb.f[q] * r2 / (r2 + eta2);
                    diag += c_ij;
                    if j < nf {
                        if row_of[j] != u32::MAX {
                            entries.push((row_of[j] as usize, -c_ij));
                        }
                    } else {
                        let k = j - nf;
                        b += c_ij * wall.kappa[k];
                        let s = wall.inv_wsum[k];
                        for qq in nb.range(j) {
                            let f = nb.j[qq] as usize;
                            if row_of[f] != u32::MAX && nb.w[qq] != 0.0 {
                                entries.push((row_of[f] as usize, -c_ij * nb.w[qq] * s));
                                sym = false;
                            }
                        }
                    }
                }
                if let Surface::GhostAir { full } = surface {
                    if p.free_surface[i] {
                        diag += AIR_FACTOR * (full[p.phase[i] as usize] - diag).max(0.0);
                    }
                }
                entries.push((r, diag));
                out.push_row(&mut entries);
                rhs.push(b);
            }
            (out, rhs, sym)
        })
        .collect();
    let mut rhs = Vec::with_capacity(n);
    let mut symmetric = true;
    let mut rows = Vec::with_capacity(chunks.len());
    for (c, b, sym) in chunks {
        rows.push(c);
        rhs.extend(b);
        symmetric &= sym;
    }
    let matrix = sparse::join(n, rows);
    PoissonSystem {
        matrix,
        rhs,
        particle,
        symmetric,
    }
}
