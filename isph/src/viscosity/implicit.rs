//! Backward-Euler viscous step with the Morris operator (Morris, Fox & Zhu 1997, Eq. 29):
//!
//!   v**_i - dt sum_j c_ij (v**_j - v**_i) = v_i + g dt,
//!   c_ij = m 2 mu_ij / (rho_i rho_j) |r_ij . grad_i W_ij| / (r_ij^2 + eta^2) >= 0,
//!
//! with the viscosity mu of the step's start (a lagged, Picard linearisation). For a wall
//! neighbour j the wall velocity of the step's start (the mirrored fluid velocity, see
//! `boundary::adami2012::viscous_velocities`) goes to the right-hand side; with the pair mirror
//! (v_w = -r v_i, `boundary::morris1997::pair_mirror_ratios`) the pair adds dt c_iw (1 + r) to the
//! diagonal instead, implicit in v_i. Either way the matrix is
//! I + dt L with L a weighted graph Laplacian: symmetric, diagonally dominant and positive
//! definite for any dt and any viscosity, hence solved by preconditioned conjugate gradients
//! (ILU(0), which on a symmetric matrix is the incomplete Cholesky factor). Both velocity
//! components share the matrix. At dt -> 0 the step equals the explicit Morris step.

use crate::geometry::Vec2;
use crate::krylov::{self, Ilu0, Preconditioner, SolveReport};
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use crate::sparse::{self, RowChunk};
use rayon::prelude::*;

const CHUNK: usize = 512;

/// The assembled system for the fluid particles: matrix and the two right-hand sides.
pub struct ViscousSystem {
    pub matrix: sparse::Csr,
    pub rhs_x: Vec<f64>,
    pub rhs_y: Vec<f64>,
}

/// Assembles I + dt L and the right-hand side `start[i]` + dt sum_walls c_iw v_w.
/// `v` holds the velocity of every particle as the viscous term sees it (walls mirrored),
/// `pair_mu` the viscosity of every pair of the fluid rows [Pa s], `start` the fluid
/// velocities v_t + g dt, `ratios` the pair-mirror ratios (empty for the Shepard mirror).
#[allow(clippy::too_many_arguments)]
pub fn assemble(
    p: &Particles,
    nb: &Neighbours,
    v: &[Vec2],
    pair_mu: &[f64],
    eta: f64,
    dt: f64,
    start: &[Vec2],
    ratios: &[f64],
) -> ViscousSystem {
    let nf = p.n_fluid;
    let eta2 = eta * eta;
    let multiphase = p.is_multiphase();
    let m_ref = p.mass[0];
    let chunks: Vec<(RowChunk, Vec<Vec2>)> = (0..nf.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let rows = c * CHUNK..((c + 1) * CHUNK).min(nf);
            let mut out = RowChunk::with_capacity(rows.len(), 24);
            let mut rhs = Vec::with_capacity(rows.len());
            let mut entries: Vec<(usize, f64)> = Vec::with_capacity(64);
            for i in rows {
                entries.clear();
                let mut diag = 1.0;
                let mut b = start[i];
                for q in nb.range(i) {
                    if nb.f[q] == 0.0 {
                        continue; // a pair at the support's edge (dW/dr = 0) adds no entry
                    }
                    let j = nb.j[q] as usize;
                    let r2 = nb.rij[q].norm_squared();
                    // c_ij >= 0 (f = (dW/dr)/r <= 0)
                    let c_ij =
                        -p.mass[j] * 2.0 * pair_mu[q] / (p.density[i] * p.density[j]) * nb.f[q] * r2 / (r2 + eta2);
                    let a = dt * c_ij;
                    diag += a;
                    if j < nf {
                        entries.push((j, -a));
                    } else {
                        match ratios.get(q) {
                            // pair mirror v_w = -r v_i: c (v_i - v_w) = c (1 + r) v_i
                            Some(r) if !r.is_nan() => diag += a * r,
                            _ => b += v[j] * a,
                        }
                    }
                }
                if multiphase {
                    // row i times m_i / m_ref makes the matrix symmetric across phases of
                    // different particle mass (m_i c_ij = m_j c_ji), as CG needs
                    let s = p.mass[i] / m_ref;
                    entries.iter_mut().for_each(|e| e.1 *= s);
                    diag *= s;
                    b *= s;
                }
                entries.push((i, diag));
                out.push_row(&mut entries);
                rhs.push(b);
            }
            (out, rhs)
        })
        .collect();
    let (mut rhs_x, mut rhs_y) = (Vec::with_capacity(nf), Vec::with_capacity(nf));
    let mut rows = Vec::with_capacity(chunks.len());
    for (c, b) in chunks {
        rows.push(c);
        rhs_x.extend(b.iter().map(|v| v.x));
        rhs_y.extend(b.iter().map(|v| v.y));
    }
    ViscousSystem {
        matrix: sparse::join(nf, rows),
        rhs_x,
        rhs_y,
    }
}

/// Solves the system for both components, starting from `start`; returns the new fluid
/// velocities and one report (iterations summed over the components, the worse residual).
pub fn solve(sys: &ViscousSystem, start: &[Vec2], tol: f64, max_iter: usize) -> (Vec<Vec2>, SolveReport) {
    let pre = match Ilu0::new(&sys.matrix) {
        Some(f) => Preconditioner::Ilu0(f),
        None => Preconditioner::jacobi(&sys.matrix),
    };
    let mut x: Vec<f64> = start.iter().map(|v| v.x).collect();
    let mut y: Vec<f64> = start.iter().map(|v| v.y).collect();
    let [rx, ry] = krylov::cg_pair(
        &sys.matrix,
        [&sys.rhs_x, &sys.rhs_y],
        [&mut x, &mut y],
        &pre,
        tol,
        max_iter,
    );
    let v = x.iter().zip(&y).map(|(a, b)| Vec2::new(*a, *b)).collect();
    (
        v,
        SolveReport {
            iterations: rx.iterations + ry.iterations,
            relative_residual: rx.relative_residual.max(ry.relative_residual),
            converged: rx.converged && ry.converged,
        },
    )
}
