//! Assembly of the pressure Poisson equation (paper Eq. 15) in `sprs` CSR form.
//!
//! Unknowns are the fluid particles off the free surface; free-surface particles carry the
//! Dirichlet value P = 0. The Laplacian is Eq. (21) (Cummins & Rudman 1999),
//!
//!   L_i = sum_j m_j 8/(rho_i + rho_j)^2 (P_i - P_j) r_ij . grad_i W_ij / (r_ij^2 + eta^2),
//!
//! and the source is Eq. (19), div V* / dt. Wall particles are not unknowns: their pressure is
//! the affine extrapolation P_w = sum_f omega_wf P_f + kappa_w of `boundary`, substituted into the
//! rows of the fluid particles that see them. That substitution is what makes the matrix
//! non-symmetric next to walls; away from walls the matrix is symmetric and an M-matrix.
//! Rows are multiplied by -1, so the diagonal is positive.

use crate::geometry::Vec2;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use crate::sparse::{self, RowChunk};
use rayon::prelude::*;
use sprs::CsMat;

const CHUNK: usize = 256;

/// One chunk's rows, right-hand sides, symmetric so far.
type ChunkRows = (RowChunk, Vec<f64>, bool);

/// The missing part of a free-surface particle's support is filled with ghost air at P = 0 with
/// twice the lattice coefficient: in the 1-D limit that puts P = 0 half a spacing beyond the
/// outermost particles, where the surface of the fluid they represent lies (a column of N
/// particles of spacing dx is N dx deep), so a tank at rest gets P = rho g (H - y).
const AIR_FACTOR: f64 = 2.0;

/// Affine wall pressure P_w = sum_f omega_wf P_f + kappa_w, omega_wf = W_wf / sum_f W_wf.
///
/// kappa_w extends the pressure from each fluid neighbour f to the wall particle along
/// r_wf = r_w - r_f with the gradient the momentum equation prescribes there (Adami, Hu & Adams
/// 2012, Eq. 27): normal to the wall, the projection's Neumann condition
/// dP/dn = rho (V*.n) / dt, which makes V_{t+1}.n = 0 at a wall at rest; along the wall, the
/// hydrostatic rho g.t of a fluid that does not accelerate there. For a fluid at rest both give
/// rho g . r_wf, so a tank at rest has exactly linear wall pressures:
///
///   kappa_w = sum_f omega_wf rho_f [ (V*_f/dt . n)(n . r_wf) + (g . t)(t . r_wf) ].
///
/// A wall particle above the free surface would get a negative, suction pressure from that
/// extension, which pulls the fluid up the wall; walls see air there, so wall pressure is clipped
/// at 0: a wall particle whose extrapolated pressure was negative at the previous step (`dry`)
/// is held at P = 0 in the system, and negative values are clipped after the solve.
#[derive(Debug, Clone, Default)]
pub struct WallPressure {
    /// 1 / sum_f W_wf per wall particle (0 for a wall with no fluid neighbour: P_w = 0).
    pub inv_wsum: Vec<f64>,
    /// kappa_w [Pa].
    pub kappa: Vec<f64>,
}

impl WallPressure {
    /// `accel[f]` = V*_f / dt of every fluid particle, `normal[k]` the unit normal of wall
    /// particle n_fluid + k, pointing into the fluid.
    pub fn new(p: &Particles, nb: &Neighbours, accel: &[Vec2], normal: &[Vec2], g: Vec2, dry: &[bool]) -> Self {
        let nf = p.n_fluid;
        let (inv_wsum, kappa) = (p.n_fluid..p.len())
            .into_par_iter()
            .map(|w| {
                let n = normal[w - nf];
                let t = Vec2::new(-n.y, n.x);
                let mut ws = 0.0;
                let mut k = 0.0;
                for q in nb.range(w) {
                    let f = nb.j[q] as usize;
                    ws += nb.w[q];
                    let r = nb.rij[q];
                    k += nb.w[q] * p.density[f] * (accel[f].dot(&n) * n.dot(&r) + g.dot(&t) * t.dot(&r));
                }
                if ws > 0.0 && !dry[w - nf] {
                    (1.0 / ws, k / ws)
                } else {
                    (0.0, 0.0)
                }
            })
            .unzip();
        Self { inv_wsum, kappa }
    }

    /// Shepard mean of a fluid vector field at every wall particle.
    pub fn wall_mean(&self, p: &Particles, nb: &Neighbours, v: &[Vec2]) -> Vec<Vec2> {
        (p.n_fluid..p.len())
            .into_par_iter()
            .map(|w| {
                let mut s = Vec2::zeros();
                for q in nb.range(w) {
                    s += v[nb.j[q] as usize] * nb.w[q];
                }
                s * self.inv_wsum[w - p.n_fluid]
            })
            .collect()
    }

    /// Fills the pressure of every wall particle from the fluid pressures, clipped at 0, and
    /// marks in `dry` the wall particles whose extrapolation was negative. With `clip` false (a
    /// closed domain, where pressure is relative) nothing is clipped and no wall is dry.
    pub fn apply(&self, p: &mut Particles, nb: &Neighbours, dry: &mut [bool], clip: bool) {
        let nf = p.n_fluid;
        let (fluid, wall) = p.pressure.split_at_mut(nf);
        wall.par_iter_mut()
            .zip(dry.par_iter_mut())
            .enumerate()
            .for_each(|(k, (pw, d))| {
                let w = nf + k;
                let mut s = 0.0;
                for q in nb.range(w) {
                    s += nb.w[q] * fluid[nb.j[q] as usize];
                }
                let raw = s * self.inv_wsum[k] + self.kappa[k];
                if clip {
                    // a wall particle with no fluid neighbour is dry as well
                    *d = raw < 0.0 || self.inv_wsum[k] == 0.0 && nb.range(w).is_empty();
                    *pw = raw.max(0.0);
                } else {
                    *d = false;
                    *pw = raw;
                }
            });
    }
}

/// The assembled system A P = b over the unknown particles.
pub struct PoissonSystem {
    pub matrix: CsMat<f64>,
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
    GhostAir { full: [f64; crate::scene::MAX_PHASES] },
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
                        continue; // a Verlet-list pair outside the support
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
