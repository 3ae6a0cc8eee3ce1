//! Preconditioned Krylov solvers for sparse systems in `sprs` CSR form: CG for symmetric
//! positive-definite matrices, BiCGSTAB (van der Vorst 1992) for the rest; Jacobi and ILU(0)
//! preconditioners (Saad 2003, Sec. 10.3) and algebraic multigrid (`crate::amg`).
//!
//! Reductions are summed over fixed chunks in a fixed order, so that results are bit-identical
//! for any number of threads.

use crate::sparse::{fill, spmv, spmv_pair, Csr, PARALLEL_MIN};
use rayon::prelude::*;

const CHUNK: usize = 4096;

/// How a solve ended.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct SolveReport {
    pub iterations: usize,
    /// ||b - A x|| / ||b|| at exit.
    pub relative_residual: f64,
    pub converged: bool,
}

/// Dot product, deterministic for any thread count.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let chunk = |(x, y): (&[f64], &[f64])| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let partial: Vec<f64> = if a.len() < PARALLEL_MIN {
        a.chunks(CHUNK).zip(b.chunks(CHUNK)).map(chunk).collect()
    } else {
        a.par_chunks(CHUNK).zip(b.par_chunks(CHUNK)).map(chunk).collect()
    };
    partial.iter().sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// A preconditioner M ~ A: z = M^-1 r.
pub enum Preconditioner {
    Jacobi(Vec<f64>),
    Ilu0(Ilu0),
    /// One smoothed-aggregation multigrid V-cycle (`crate::amg`).
    Amg(crate::amg::Amg),
}

impl Preconditioner {
    pub fn jacobi(a: &Csr) -> Self {
        let inv = a
            .outer_iterator()
            .enumerate()
            .map(|(i, row)| {
                let d = row.get(i).copied().unwrap_or(0.0);
                if d != 0.0 {
                    1.0 / d
                } else {
                    1.0
                }
            })
            .collect();
        Preconditioner::Jacobi(inv)
    }

    /// z = M^-1 r for the matrix `a` the preconditioner was built from.
    pub fn apply(&self, a: &Csr, r: &[f64], z: &mut [f64]) {
        match self {
            Preconditioner::Jacobi(inv) => fill(z, |k, _| r[k] * inv[k]),
            Preconditioner::Ilu0(f) => f.solve(r, z),
            Preconditioner::Amg(h) => h.apply(a, r, z),
        }
    }

    /// `apply` to two vectors; ILU(0) reads its factor once for both.
    fn apply_pair(&self, a: &Csr, r: [&[f64]; 2], z: [&mut [f64]; 2]) {
        match self {
            Preconditioner::Ilu0(f) => f.solve_pair(r, z),
            _ => {
                let [z0, z1] = z;
                self.apply(a, r[0], z0);
                self.apply(a, r[1], z1);
            }
        }
    }
}

/// Incomplete LU factorisation with the sparsity of A (rows with sorted column indices).
pub struct Ilu0 {
    ip: Vec<usize>,
    idx: Vec<u32>,
    val: Vec<f64>,
    diag: Vec<usize>,
}

impl Ilu0 {
    /// Factorises A; returns None if a pivot vanishes.
    pub fn new(a: &Csr) -> Option<Self> {
        let n = a.rows();
        let ip: Vec<usize> = a.indptr().raw_storage().iter().map(|&k| k as usize).collect();
        let idx: Vec<u32> = a.indices().to_vec();
        let mut val: Vec<f64> = a.data().to_vec();
        let mut diag = vec![usize::MAX; n];
        for (i, d) in diag.iter_mut().enumerate() {
            *d = ip[i] + idx[ip[i]..ip[i + 1]].iter().position(|&c| c as usize == i)?;
        }
        let mut pos = vec![usize::MAX; n];
        for i in 0..n {
            for p in ip[i]..ip[i + 1] {
                pos[idx[p] as usize] = p;
            }
            for p in ip[i]..diag[i] {
                let k = idx[p] as usize;
                let piv = val[diag[k]];
                if piv == 0.0 {
                    return None;
                }
                let lik = val[p] / piv;
                val[p] = lik;
                for q in diag[k] + 1..ip[k + 1] {
                    let jp = pos[idx[q] as usize];
                    if jp != usize::MAX {
                        val[jp] -= lik * val[q];
                    }
                }
            }
            for p in ip[i]..ip[i + 1] {
                pos[idx[p] as usize] = usize::MAX;
            }
            if val[diag[i]] == 0.0 || !val[diag[i]].is_finite() {
                return None;
            }
        }
        Some(Self { ip, idx, val, diag })
    }

    /// `solve` for two right-hand sides in one pass over the factor, each to the bit as alone.
    fn solve_pair(&self, r: [&[f64]; 2], z: [&mut [f64]; 2]) {
        let n = r[0].len();
        let (ip, idx, val, diag) = (&self.ip, &self.idx, &self.val, &self.diag);
        let [z0, z1] = z;
        for i in 0..n {
            let (lo, d) = (ip[i], diag[i]);
            let (a, b) = val[lo..d]
                .iter()
                .zip(&idx[lo..d])
                .fold((r[0][i], r[1][i]), |(s0, s1), (v, &c)| {
                    let c = c as usize;
                    (s0 - v * z0[c], s1 - v * z1[c])
                });
            (z0[i], z1[i]) = (a, b);
        }
        for i in (0..n).rev() {
            let (d, hi) = (diag[i], ip[i + 1]);
            let (a, b) = val[d + 1..hi]
                .iter()
                .zip(&idx[d + 1..hi])
                .fold((z0[i], z1[i]), |(s0, s1), (v, &c)| {
                    let c = c as usize;
                    (s0 - v * z0[c], s1 - v * z1[c])
                });
            (z0[i], z1[i]) = (a / val[d], b / val[d]);
        }
    }

    fn solve(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        let (ip, idx, val, diag) = (&self.ip, &self.idx, &self.val, &self.diag);
        // loops over each row's slices (no bounds check on the factor), sums in storage order
        for i in 0..n {
            let (lo, d) = (ip[i], diag[i]);
            z[i] = val[lo..d]
                .iter()
                .zip(&idx[lo..d])
                .fold(r[i], |s, (v, &c)| s - v * z[c as usize]);
        }
        for i in (0..n).rev() {
            let (d, hi) = (diag[i], ip[i + 1]);
            let s = val[d + 1..hi]
                .iter()
                .zip(&idx[d + 1..hi])
                .fold(z[i], |s, (v, &c)| s - v * z[c as usize]);
            z[i] = s / val[d];
        }
    }
}

fn axpy_into(out: &mut [f64], a: &[f64], s: f64, b: &[f64]) {
    fill(out, |k, _| a[k] + s * b[k]);
}

/// The initial residual r = b - A x, ||b|| and ||r|| / ||b||, or the finished report when b = 0
/// or the warm start already meets the tolerance.
fn start(a: &Csr, b: &[f64], x: &mut [f64], tol: f64) -> Result<(Vec<f64>, f64, f64), SolveReport> {
    let bn = norm(b);
    if bn == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Err(SolveReport {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        });
    }
    let mut r = vec![0.0; b.len()];
    spmv(a, x, &mut r);
    fill(&mut r, |k, v| b[k] - v);
    let rel = norm(&r) / bn;
    if rel <= tol {
        return Err(SolveReport {
            iterations: 0,
            relative_residual: rel,
            converged: true,
        });
    }
    Ok((r, bn, rel))
}

/// Preconditioned conjugate gradients for symmetric positive-definite A. `x` holds the initial
/// guess (warm start) and receives the solution.
pub fn cg(a: &Csr, b: &[f64], x: &mut [f64], m: &Preconditioner, tol: f64, max_iter: usize) -> SolveReport {
    cg_systems(a, vec![(b, x)], m, tol, max_iter)[0]
}

/// `cg` on two systems with one matrix and preconditioner (the two velocity components of the
/// implicit viscous step): each system takes exactly the operations `cg` would, so the results
/// are those of two `cg` calls to the bit, but while both iterate, the matrix products and the
/// ILU(0) sweeps read A and the factor once for the pair.
pub fn cg_pair(
    a: &Csr,
    b: [&[f64]; 2],
    x: [&mut [f64]; 2],
    m: &Preconditioner,
    tol: f64,
    max_iter: usize,
) -> [SolveReport; 2] {
    let [x0, x1] = x;
    let r = cg_systems(a, vec![(b[0], x0), (b[1], x1)], m, tol, max_iter);
    [r[0], r[1]]
}

/// The state of one system in `cg_systems`.
struct CgState<'a> {
    x: &'a mut [f64],
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    ap: Vec<f64>,
    rz: f64,
    bn: f64,
    rel: f64,
    done: Option<SolveReport>,
}

/// Preconditioned CG on each system (b, x) with one A and M, each system stopping on its own.
/// While two systems iterate, their products with A and M go through `spmv_pair` and
/// `apply_pair`, which give the same bits as one product at a time.
fn cg_systems(
    a: &Csr,
    systems: Vec<(&[f64], &mut [f64])>,
    m: &Preconditioner,
    tol: f64,
    max_iter: usize,
) -> Vec<SolveReport> {
    let mut st: Vec<CgState> = systems
        .into_iter()
        .map(|(b, x)| match start(a, b, x, tol) {
            Ok((r, bn, rel)) => {
                let mut z = vec![0.0; b.len()];
                m.apply(a, &r, &mut z);
                let rz = dot(&r, &z);
                CgState {
                    x,
                    p: z.clone(),
                    ap: vec![0.0; b.len()],
                    r,
                    z,
                    rz,
                    bn,
                    rel,
                    done: None,
                }
            }
            Err(done) => CgState {
                x,
                r: Vec::new(),
                z: Vec::new(),
                p: Vec::new(),
                ap: Vec::new(),
                rz: 0.0,
                bn: 0.0,
                rel: 0.0,
                done: Some(done),
            },
        })
        .collect();
    for it in 1..=max_iter {
        let mut active: Vec<&mut CgState> = st.iter_mut().filter(|s| s.done.is_none()).collect();
        match &mut active[..] {
            [] => break,
            [s0, s1] => spmv_pair(a, [&s0.p, &s1.p], [&mut s0.ap, &mut s1.ap]),
            more => more.iter_mut().for_each(|s| spmv(a, &s.p, &mut s.ap)),
        }
        for s in active {
            let pap = dot(&s.p, &s.ap);
            if pap <= 0.0 || !pap.is_finite() {
                s.done = Some(SolveReport {
                    iterations: it,
                    relative_residual: s.rel,
                    converged: false,
                });
                continue;
            }
            let alpha = s.rz / pap;
            let (p, ap) = (&s.p, &s.ap);
            fill(s.x, |k, v| v + alpha * p[k]);
            fill(&mut s.r, |k, v| v - alpha * ap[k]);
            s.rel = norm(&s.r) / s.bn;
            if s.rel <= tol {
                s.done = Some(SolveReport {
                    iterations: it,
                    relative_residual: s.rel,
                    converged: true,
                });
            }
        }
        let mut going: Vec<&mut CgState> = st.iter_mut().filter(|s| s.done.is_none()).collect();
        match &mut going[..] {
            [] => break,
            [s0, s1] => m.apply_pair(a, [&s0.r, &s1.r], [&mut s0.z, &mut s1.z]),
            more => more.iter_mut().for_each(|s| m.apply(a, &s.r, &mut s.z)),
        }
        for s in going {
            let rz_new = dot(&s.r, &s.z);
            let beta = rz_new / s.rz;
            s.rz = rz_new;
            let z = &s.z;
            fill(&mut s.p, |k, v| z[k] + beta * v);
        }
    }
    st.iter()
        .map(|s| {
            s.done.unwrap_or(SolveReport {
                iterations: max_iter,
                relative_residual: s.rel,
                converged: false,
            })
        })
        .collect()
}

/// Right-preconditioned BiCGSTAB for a general square A, warm-started from `x`.
pub fn bicgstab(a: &Csr, b: &[f64], x: &mut [f64], m: &Preconditioner, tol: f64, max_iter: usize) -> SolveReport {
    let n = b.len();
    let (mut r, bn, mut rel) = match start(a, b, x, tol) {
        Ok(v) => v,
        Err(done) => return done,
    };
    let r_hat = r.clone();
    let (mut rho, mut alpha, mut omega) = (1.0, 1.0, 1.0);
    let mut v = vec![0.0; n];
    let mut p = vec![0.0; n];
    let mut y = vec![0.0; n];
    let mut s = vec![0.0; n];
    let mut z = vec![0.0; n];
    let mut t = vec![0.0; n];
    for it in 1..=max_iter {
        let rho_new = dot(&r_hat, &r);
        if rho_new == 0.0 || !rho_new.is_finite() {
            return SolveReport {
                iterations: it,
                relative_residual: rel,
                converged: false,
            };
        }
        let beta = (rho_new / rho) * (alpha / omega);
        rho = rho_new;
        fill(&mut p, |k, pv| r[k] + beta * (pv - omega * v[k]));
        m.apply(a, &p, &mut y);
        spmv(a, &y, &mut v);
        let rv = dot(&r_hat, &v);
        if rv == 0.0 || !rv.is_finite() {
            return SolveReport {
                iterations: it,
                relative_residual: rel,
                converged: false,
            };
        }
        alpha = rho / rv;
        axpy_into(&mut s, &r, -alpha, &v);
        let sn = norm(&s) / bn;
        if sn <= tol {
            fill(x, |k, v| v + alpha * y[k]);
            return SolveReport {
                iterations: it,
                relative_residual: sn,
                converged: true,
            };
        }
        m.apply(a, &s, &mut z);
        spmv(a, &z, &mut t);
        let tt = dot(&t, &t);
        omega = if tt > 0.0 { dot(&t, &s) / tt } else { 0.0 };
        fill(x, |k, v| v + alpha * y[k] + omega * z[k]);
        axpy_into(&mut r, &s, -omega, &t);
        rel = norm(&r) / bn;
        if rel <= tol {
            return SolveReport {
                iterations: it,
                relative_residual: rel,
                converged: true,
            };
        }
        if omega == 0.0 {
            return SolveReport {
                iterations: it,
                relative_residual: rel,
                converged: false,
            };
        }
    }
    SolveReport {
        iterations: max_iter,
        relative_residual: rel,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprs::TriMatI;

    /// 1-D Laplacian with Dirichlet ends, plus an optional skew part to make it non-symmetric.
    fn laplacian(n: usize, skew: f64) -> Csr {
        let mut t = TriMatI::<f64, u32>::new((n, n));
        for i in 0..n {
            t.add_triplet(i, i, 2.0);
            if i > 0 {
                t.add_triplet(i, i - 1, -1.0 - skew);
            }
            if i + 1 < n {
                t.add_triplet(i, i + 1, -1.0 + skew);
            }
        }
        t.to_csr()
    }

    #[test]
    fn cg_pair_is_two_cg_solves_to_the_bit() {
        // the pair must not change a result, only the passes over A: with ILU(0) (exact on this
        // tridiagonal matrix) the two right-hand sides converge after 1 and 2 iterations, with
        // Jacobi both run to the cap of 60, and a zero right-hand side stops at the start
        let n = 20_000; // above PARALLEL_MIN, so the threaded paths run too
        let a = laplacian(n, 0.0);
        let b0: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
        let b1: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64).collect();
        for m in [Preconditioner::jacobi(&a), Preconditioner::Ilu0(Ilu0::new(&a).unwrap())] {
            for (rhs0, rhs1) in [(&b0, &b1), (&b0, &vec![0.0; n])] {
                let (mut x0, mut x1) = (vec![0.1; n], vec![-0.2; n]);
                let (mut y0, mut y1) = (x0.clone(), x1.clone());
                let pair = cg_pair(&a, [rhs0, rhs1], [&mut x0, &mut x1], &m, 1e-9, 60);
                let r0 = cg(&a, rhs0, &mut y0, &m, 1e-9, 60);
                let r1 = cg(&a, rhs1, &mut y1, &m, 1e-9, 60);
                assert_eq!((x0, x1), (y0, y1));
                assert_eq!(pair[0].iterations, r0.iterations);
                assert_eq!(pair[1].iterations, r1.iterations);
                assert_eq!(pair[0].relative_residual.to_bits(), r0.relative_residual.to_bits());
            }
        }
    }

    #[test]
    fn solvers_reach_the_tolerance_on_known_systems() {
        let n = 300;
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.05).sin()).collect();
        for (skew, symmetric) in [(0.0, true), (0.3, false)] {
            let a = laplacian(n, skew);
            let mut b = vec![0.0; n];
            spmv(&a, &x_true, &mut b);
            for m in [Preconditioner::jacobi(&a), Preconditioner::Ilu0(Ilu0::new(&a).unwrap())] {
                let mut x = vec![0.0; n];
                let rep = if symmetric {
                    cg(&a, &b, &mut x, &m, 1e-10, 5000)
                } else {
                    bicgstab(&a, &b, &mut x, &m, 1e-10, 5000)
                };
                assert!(rep.converged, "{rep:?}");
                let err = x.iter().zip(&x_true).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                // condition number ~ n^2 = 1e5: 1e-10 relative residual leaves < 1e-5 error
                assert!(err < 1e-5, "max error {err}");
            }
        }
        // ILU(0) of a tridiagonal matrix is its exact LU: one iteration suffices
        let a = laplacian(n, 0.3);
        let mut b = vec![0.0; n];
        spmv(&a, &x_true, &mut b);
        let mut x = vec![0.0; n];
        let rep = bicgstab(&a, &b, &mut x, &Preconditioner::Ilu0(Ilu0::new(&a).unwrap()), 1e-10, 10);
        assert!(rep.converged && rep.iterations <= 1, "{rep:?}");
    }
}
