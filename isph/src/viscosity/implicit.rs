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
use crate::pressure::config::PreconditionerKind;
use crate::sparse::{self, RowChunk};
use crate::viscosity::operators::morris_coefficient;
use rayon::prelude::*;

const CHUNK: usize = 512;

/// Fluid particles from which `PreconditionerKind::Auto` uses AMG for the viscous solve. Its
/// hierarchy is built at every step (the matrix changes with the viscosity), and a CG iteration
/// with its V-cycle costs about four with ILU(0), so it pays only where ILU(0)'s iterations
/// have grown. Measured on the paper's mud dam break over 40 steps (2026-12-18, implicit solve
/// s, ILU(0) / AMG, CG iterations a step over both components in brackets): 1 thread 0.26 / 0.46
/// at 2,664 particles (35 / 15), 1.58 / 1.68 at 10,878 (71 / 19), 4.54 / 4.51 at 24,309
/// (105 / 22); 2 threads 1.25 / 1.21 at 10,878, 3.79 / 3.99 at 24,309, 8.15 / 6.22 at 43,512
/// (104 / 21). See `resolve`.
pub const VISCOUS_AMG_MIN_UNKNOWNS: usize = 30_000;

/// The preconditioner the viscous solve uses for `unknowns` rows.
pub fn resolve(kind: PreconditionerKind, unknowns: usize) -> PreconditionerKind {
    kind.resolve_from(unknowns, VISCOUS_AMG_MIN_UNKNOWNS)
}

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
                    // c_ij >= 0 (f = (dW/dr)/r <= 0)
                    let c_ij = -morris_coefficient(p, nb, i, q, pair_mu[q], eta2);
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

/// The 2 x 2 block of a pair of the full-stress pair form (`ViscousOperator::FullStress`):
/// a (d + 2) e e^T with e = r_ij / |r_ij| and d = 2, a the pair's dt c_ij.
#[inline]
fn full_stress_block(rij: Vec2, a: f64) -> [f64; 4] {
    let r2 = rij.norm_squared();
    let s = 4.0 * a / r2;
    [
        s * rij.x * rij.x,
        s * rij.x * rij.y,
        s * rij.y * rij.x,
        s * rij.y * rij.y,
    ]
}

/// The full-stress pair form's system (`ViscousOperator::FullStress`): the same pair
/// coefficients as `assemble`, each acting on 4 e e^T (v_i - v_j), so the two components are
/// coupled. Unknowns interleaved, (u_0, v_0, u_1, v_1, ...); one right-hand side. The matrix
/// is I + dt L with x^T L x = sum over pairs of c_ij 4 (e . (x_i - x_j))^2 >= 0 (walls: the
/// pair mirror adds (1 + r) times the block to the diagonal, the Shepard mirror its v_w to the
/// right-hand side), so it is symmetric positive definite and CG applies.
#[allow(clippy::too_many_arguments)]
pub fn assemble_full_stress(
    p: &Particles,
    nb: &Neighbours,
    v: &[Vec2],
    pair_mu: &[f64],
    eta: f64,
    dt: f64,
    start: &[Vec2],
    ratios: &[f64],
) -> (sparse::Csr, Vec<f64>) {
    let nf = p.n_fluid;
    let eta2 = eta * eta;
    let multiphase = p.is_multiphase();
    let m_ref = p.mass[0];
    let chunks: Vec<(RowChunk, Vec<f64>)> = (0..nf.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let rows = c * CHUNK..((c + 1) * CHUNK).min(nf);
            let mut out = RowChunk::with_capacity(2 * rows.len(), 48);
            let mut rhs = Vec::with_capacity(2 * rows.len());
            let mut ex: Vec<(usize, f64)> = Vec::with_capacity(96);
            let mut ey: Vec<(usize, f64)> = Vec::with_capacity(96);
            for i in rows {
                ex.clear();
                ey.clear();
                let mut diag = [1.0, 0.0, 0.0, 1.0];
                let mut b = start[i];
                for q in nb.range(i) {
                    if nb.f[q] == 0.0 {
                        continue;
                    }
                    let j = nb.j[q] as usize;
                    let c_ij = -morris_coefficient(p, nb, i, q, pair_mu[q], eta2);
                    let blk = full_stress_block(nb.rij[q], dt * c_ij);
                    diag.iter_mut().zip(&blk).for_each(|(d, e)| *d += e);
                    if j < nf {
                        ex.push((2 * j, -blk[0]));
                        ex.push((2 * j + 1, -blk[1]));
                        ey.push((2 * j, -blk[2]));
                        ey.push((2 * j + 1, -blk[3]));
                    } else {
                        match ratios.get(q) {
                            // pair mirror v_w = -r v_i: B (v_i - v_w) = (1 + r) B v_i
                            Some(r) if !r.is_nan() => diag.iter_mut().zip(&blk).for_each(|(d, e)| *d += e * r),
                            _ => b += Vec2::new(blk[0] * v[j].x + blk[1] * v[j].y, blk[2] * v[j].x + blk[3] * v[j].y),
                        }
                    }
                }
                if multiphase {
                    let s = p.mass[i] / m_ref;
                    ex.iter_mut().chain(ey.iter_mut()).for_each(|e| e.1 *= s);
                    diag.iter_mut().for_each(|d| *d *= s);
                    b *= s;
                }
                ex.push((2 * i, diag[0]));
                ex.push((2 * i + 1, diag[1]));
                ey.push((2 * i, diag[2]));
                ey.push((2 * i + 1, diag[3]));
                out.push_row(&mut ex);
                out.push_row(&mut ey);
                rhs.push(b.x);
                rhs.push(b.y);
            }
            (out, rhs)
        })
        .collect();
    let mut rhs = Vec::with_capacity(2 * nf);
    let mut rows = Vec::with_capacity(chunks.len());
    for (c, b) in chunks {
        rows.push(c);
        rhs.extend(b);
    }
    (sparse::join(2 * nf, rows), rhs)
}

/// The preconditioner of `kind` for a viscous matrix (AMG's V-cycle is symmetric for a
/// symmetric matrix, so CG may use it).
fn preconditioner(m: &sparse::Csr, kind: PreconditionerKind) -> Preconditioner {
    match resolve(kind, m.rows()) {
        PreconditionerKind::Jacobi => Preconditioner::jacobi(m),
        PreconditionerKind::Amg => {
            crate::amg::Amg::new(m).map_or_else(|| Preconditioner::jacobi(m), Preconditioner::Amg)
        }
        _ => Ilu0::new(m).map_or_else(|| Preconditioner::jacobi(m), Preconditioner::Ilu0),
    }
}

/// Solves `assemble_full_stress`'s system by CG from `start`; returns the fluid velocities.
pub fn solve_full_stress(
    matrix: &sparse::Csr,
    rhs: &[f64],
    start: &[Vec2],
    kind: PreconditionerKind,
    tol: f64,
    max_iter: usize,
) -> (Vec<Vec2>, SolveReport) {
    let pre = preconditioner(matrix, kind);
    let mut x: Vec<f64> = start.iter().flat_map(|v| [v.x, v.y]).collect();
    let rep = krylov::cg(matrix, rhs, &mut x, &pre, tol, max_iter);
    (x.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect(), rep)
}

/// Solves the system for both components, starting from `start`; returns the new fluid
/// velocities and one report (iterations summed over the components, the worse residual).
pub fn solve(
    sys: &ViscousSystem,
    start: &[Vec2],
    kind: PreconditionerKind,
    tol: f64,
    max_iter: usize,
) -> (Vec<Vec2>, SolveReport) {
    let pre = preconditioner(&sys.matrix, kind);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// I + dt L on an m x m grid: L a graph Laplacian whose edge weights span four decades, as
    /// a yield-stress fluid's pair viscosities do between yielded and unyielded regions.
    fn system(m: usize) -> ViscousSystem {
        let n = m * m;
        let weight = |a: usize, b: usize| 10f64.powi(((a * 7 + b * 13) % 5) as i32);
        let mut chunk = RowChunk::default();
        for i in 0..n {
            let (x, y) = (i % m, i / m);
            let mut entries = Vec::new();
            let mut diag = 1.0;
            for (nx, ny) in [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)] {
                if nx < m && ny < m {
                    let j = ny * m + nx;
                    let c = 50.0 * weight(i.min(j), i.max(j));
                    entries.push((j, -c));
                    diag += c;
                }
            }
            entries.push((i, diag));
            chunk.push_row(&mut entries);
        }
        let rhs_x = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let rhs_y = (0..n).map(|i| ((i * 17) % 7) as f64).collect();
        ViscousSystem {
            matrix: sparse::join(n, vec![chunk]),
            rhs_x,
            rhs_y,
        }
    }

    #[test]
    fn every_preconditioner_solves_the_viscous_system_to_the_tolerance() {
        let sys = system(60);
        let start = vec![Vec2::zeros(); 3600];
        let tol = 1e-10;
        let mut solutions = Vec::new();
        for kind in [
            PreconditionerKind::Jacobi,
            PreconditionerKind::Ilu0,
            PreconditionerKind::Amg,
        ] {
            let (v, rep) = solve(&sys, &start, kind, tol, 5000);
            assert!(rep.converged, "{kind:?}: {rep:?}");
            eprintln!("{kind:?}: {} iterations", rep.iterations);
            solutions.push((kind, v, rep.iterations));
        }
        // the residual criterion ||b - A x|| <= 1e-10 ||b|| bounds each solution's error by
        // cond(A) 1e-10 of ||x||; cond(A) <= 1 + 8 * 50 * 1e4 = 4e6, so 1e-3 relative is a bound
        let norm = |v: &[Vec2]| v.iter().map(|a| a.norm_squared()).sum::<f64>().sqrt();
        let reference = &solutions[1].1;
        for (kind, v, _) in &solutions {
            let d: Vec<Vec2> = v.iter().zip(reference).map(|(a, b)| a - b).collect();
            assert!(
                norm(&d) <= 1e-3 * norm(reference),
                "{kind:?} differs by {:.2e}",
                norm(&d) / norm(reference)
            );
        }
        // what AMG is for: far fewer iterations than ILU(0) on a large, stiff system
        assert!(
            solutions[2].2 * 2 < solutions[1].2,
            "AMG {} against ILU(0) {} iterations",
            solutions[2].2,
            solutions[1].2
        );
    }

    #[test]
    fn auto_takes_amg_from_the_measured_crossover() {
        assert_eq!(
            resolve(PreconditionerKind::Auto, VISCOUS_AMG_MIN_UNKNOWNS - 1),
            PreconditionerKind::Ilu0
        );
        assert_eq!(
            resolve(PreconditionerKind::Auto, VISCOUS_AMG_MIN_UNKNOWNS),
            PreconditionerKind::Amg
        );
        assert_eq!(resolve(PreconditionerKind::Ilu0, 1 << 20), PreconditionerKind::Ilu0);
    }
}
