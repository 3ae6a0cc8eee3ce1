//! Smoothed-aggregation algebraic multigrid (Vaněk, Mandel & Brezina 1996, "Algebraic multigrid
//! by smoothed aggregation for second and fourth order elliptic problems", Computing 56) used as
//! a preconditioner: one V-cycle per application.
//!
//! Setup, level by level until at most `COARSEST_MAX` unknowns remain:
//! 1. strong connections: j is strong for row i when |a_ij| >= theta max_k |a_ik| (k != i);
//! 2. aggregation of the strong graph in Vaněk's three passes (whole neighbourhoods, then
//!    attach the rest to a neighbouring aggregate, then group the leftovers);
//! 3. tentative prolongator P0 (1 on a row's aggregate), smoothed by one damped Jacobi step:
//!    P = (I - omega D^-1 A) P0 with omega = 4 / (3 rho(D^-1 A)), rho bounded by Gershgorin;
//! 4. coarse operator A_c = P^T A P (Galerkin, with `sprs` products).
//!
//! The smoother is hybrid Gauss-Seidel: Gauss-Seidel inside fixed blocks of `BLOCK` rows, Jacobi
//! between blocks, forward before the coarse correction and backward after it, so the cycle is
//! a symmetric operator when A is (usable in CG). The blocks do not depend on the number of
//! threads, so the preconditioner gives bit-identical results on any number of them. The
//! coarsest system is solved by dense LU.
//!
//! Why: ILU(0)-preconditioned Krylov iterations on the SPH Poisson matrix grow like sqrt(N)
//! (46 at 16k particles, 355 at 1M, docs/convergence.md); a multigrid cycle removes error at
//! every scale, so its iteration count stays nearly flat in N.

use crate::sparse::{self, spmv, Csr, RowChunk};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Rows per Gauss-Seidel block (and per parallel chunk of the prolongator build).
const BLOCK: usize = 4096;
/// Unknowns at which coarsening stops and dense LU takes over.
const COARSEST_MAX: usize = 300;
const MAX_LEVELS: usize = 20;
/// Strength-of-connection threshold theta.
const STRENGTH_THETA: f64 = 0.25;
/// Coarsening that keeps more than this fraction of the unknowns is not worth a level.
const MIN_REDUCTION: f64 = 0.8;

/// The transfer between a level and the next coarser one.
struct Level {
    /// Prolongator n x n_c.
    p: Csr,
    /// Restriction P^T, n_c x n.
    r: Csr,
}

/// Everything of a smoothed-aggregation set-up but the finest operator and its diagonal: the
/// transfers, the Galerkin operators below the finest level and the coarsest factorisation.
/// It can be kept across time steps (`Amg::reuse`): the finest level then smooths with the
/// step's own matrix, the coarse levels correct with the operators of the step it was built at.
pub struct Hierarchy {
    levels: Vec<Level>,
    /// Galerkin operators of levels 1, 2, ... (level 0 is A).
    coarse_ops: Vec<Csr>,
    /// Inverse diagonals of `coarse_ops`.
    coarse_inv_diag: Vec<Vec<f64>>,
    /// Rows of the finest matrix it was built for.
    fine_unknowns: usize,
    coarsest: Coarsest,
}

/// A smoothed-aggregation preconditioner for one matrix A: the inverse diagonal of A (its
/// smoother's) and a hierarchy, built from A (`Amg::new`) or kept from an earlier matrix of the
/// same unknowns (`Amg::reuse`). It does not keep A itself: `apply` is given it again, so the
/// finest (largest) operator is stored once.
pub struct Amg {
    inv_diag: Vec<f64>,
    hierarchy: Arc<Hierarchy>,
}

struct Coarsest {
    unknowns: usize,
    inv_diag: Vec<f64>,
    lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
}

/// Shape of a hierarchy, for reports and tests.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AmgShape {
    /// Unknowns on each level, finest first (the last is solved directly).
    pub unknowns: Vec<usize>,
    /// Stored entries of each coarse level's matrix (level 1 first).
    pub coarse_nonzeros: Vec<usize>,
}

impl AmgShape {
    /// Operator complexity: entries of all levels over the `fine_nonzeros` of A.
    pub fn operator_complexity(&self, fine_nonzeros: usize) -> f64 {
        (fine_nonzeros + self.coarse_nonzeros.iter().sum::<usize>()) as f64 / fine_nonzeros.max(1) as f64
    }
}

/// A CSR matrix as plain vectors, for checkpoints (JSON with exact float round-trip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CsrState {
    pub rows: usize,
    pub cols: usize,
    pub indptr: Vec<usize>,
    pub indices: Vec<u32>,
    pub data: Vec<f64>,
}

impl CsrState {
    fn of(m: &Csr) -> Self {
        Self {
            rows: m.rows(),
            cols: m.cols(),
            indptr: m.indptr().raw_storage().iter().map(|&k| k as usize).collect(),
            indices: m.indices().to_vec(),
            data: m.data().to_vec(),
        }
    }

    fn matrix(&self) -> Option<Csr> {
        let indptr = self
            .indptr
            .iter()
            .map(|&k| u32::try_from(k).ok())
            .collect::<Option<Vec<u32>>>()?;
        Csr::try_new((self.rows, self.cols), indptr, self.indices.clone(), self.data.clone()).ok()
    }
}

/// What a `Hierarchy` is made from: the prolongators and the coarse operators. The restrictions,
/// the diagonals and the coarsest factorisation are recomputed from them, the same bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HierarchyState {
    pub fine_unknowns: usize,
    pub prolongators: Vec<CsrState>,
    pub coarse_ops: Vec<CsrState>,
}

impl Hierarchy {
    /// Builds the hierarchy below A (whose inverse diagonal is `inv_diag`).
    fn build(fine: &Csr, inv_diag: &[f64]) -> Option<Self> {
        let mut levels = Vec::new();
        let mut coarse_ops: Vec<Csr> = Vec::new();
        let mut coarse_inv_diag: Vec<Vec<f64>> = Vec::new();
        loop {
            let a = coarse_ops.last().unwrap_or(fine);
            let d = coarse_inv_diag.last().map_or(inv_diag, |v| v.as_slice());
            let n = a.rows();
            let coarsen = n > COARSEST_MAX && levels.len() + 1 < MAX_LEVELS;
            let aggregates = coarsen
                .then(|| aggregate(a, STRENGTH_THETA))
                .filter(|&(_, n_agg)| n_agg > 0 && n_agg as f64 <= MIN_REDUCTION * n as f64);
            let Some((agg, n_agg)) = aggregates else {
                let coarsest = Coarsest::new(a, d.to_vec());
                return Some(Self {
                    levels,
                    coarse_ops,
                    coarse_inv_diag,
                    fine_unknowns: fine.rows(),
                    coarsest,
                });
            };
            let p = smoothed_prolongator(a, d, &agg, n_agg);
            let r: Csr = p.transpose_view().to_csr();
            let ac = &r * &(a * &p);
            coarse_inv_diag.push(inverse_diagonal(&ac)?);
            levels.push(Level { p, r });
            coarse_ops.push(ac);
        }
    }

    /// Levels below the finest one: 0 when the finest matrix is solved directly.
    pub fn coarse_levels(&self) -> usize {
        self.levels.len()
    }

    /// Rows of the finest matrix it was built for.
    pub fn fine_unknowns(&self) -> usize {
        self.fine_unknowns
    }

    pub fn state(&self) -> HierarchyState {
        HierarchyState {
            fine_unknowns: self.fine_unknowns,
            prolongators: self.levels.iter().map(|l| CsrState::of(&l.p)).collect(),
            coarse_ops: self.coarse_ops.iter().map(CsrState::of).collect(),
        }
    }

    /// The hierarchy of a `state`; None when it is inconsistent (shapes that do not chain, or a
    /// coarse operator with a zero diagonal) or has no coarse level.
    pub fn from_state(s: &HierarchyState) -> Option<Self> {
        if s.prolongators.is_empty() || s.prolongators.len() != s.coarse_ops.len() {
            return None;
        }
        let mut levels = Vec::new();
        let mut coarse_ops = Vec::new();
        let mut coarse_inv_diag = Vec::new();
        let mut n = s.fine_unknowns;
        for (p, ac) in s.prolongators.iter().zip(&s.coarse_ops) {
            let (p, ac) = (p.matrix()?, ac.matrix()?);
            if p.rows() != n || ac.rows() != p.cols() || ac.cols() != p.cols() {
                return None;
            }
            n = p.cols();
            coarse_inv_diag.push(inverse_diagonal(&ac)?);
            let r: Csr = p.transpose_view().to_csr();
            levels.push(Level { p, r });
            coarse_ops.push(ac);
        }
        let coarsest = Coarsest::new(coarse_ops.last()?, coarse_inv_diag.last()?.clone());
        Some(Self {
            levels,
            coarse_ops,
            coarse_inv_diag,
            fine_unknowns: s.fine_unknowns,
            coarsest,
        })
    }
}

impl Amg {
    /// Builds the hierarchy of A; None when a row has a zero or non-finite diagonal.
    pub fn new(fine: &Csr) -> Option<Self> {
        let inv_diag = inverse_diagonal(fine)?;
        let hierarchy = Arc::new(Hierarchy::build(fine, &inv_diag)?);
        Some(Self { inv_diag, hierarchy })
    }

    /// The preconditioner for A from a hierarchy built for an earlier matrix of the same
    /// unknowns: Gauss-Seidel on A at the finest level, the kept transfers and coarse operators
    /// below. The cycle stays symmetric for a symmetric A, so CG may use it; it is a weaker
    /// approximation of A^-1 the more A has changed. None when A's size differs from the one
    /// the hierarchy was built for, when it has no coarse level, or when A has a zero diagonal.
    pub fn reuse(fine: &Csr, hierarchy: &Arc<Hierarchy>) -> Option<Self> {
        if fine.rows() != hierarchy.fine_unknowns || hierarchy.levels.is_empty() {
            return None;
        }
        Some(Self {
            inv_diag: inverse_diagonal(fine)?,
            hierarchy: Arc::clone(hierarchy),
        })
    }

    /// The hierarchy below the finest level, to keep for later matrices.
    pub fn hierarchy(&self) -> &Arc<Hierarchy> {
        &self.hierarchy
    }

    pub fn shape(&self) -> AmgShape {
        let h = &self.hierarchy;
        let mut unknowns: Vec<usize> = h.levels.iter().map(|l| l.p.rows()).collect();
        unknowns.push(h.coarsest.unknowns);
        AmgShape {
            unknowns,
            coarse_nonzeros: h.coarse_ops.iter().map(|a| a.nnz()).collect(),
        }
    }

    /// z = one V(1,1)-cycle for the matrix A of this preconditioner, applied to r, from a zero
    /// initial guess.
    pub fn apply(&self, a: &Csr, r: &[f64], z: &mut [f64]) {
        z.iter_mut().for_each(|v| *v = 0.0);
        self.cycle(0, a, &self.inv_diag, r, z);
    }

    fn cycle(&self, l: usize, a: &Csr, inv_diag: &[f64], b: &[f64], x: &mut [f64]) {
        let h = &*self.hierarchy;
        let Some(lev) = h.levels.get(l) else {
            h.coarsest.solve(a, b, x);
            return;
        };
        let n = b.len();
        hybrid_gauss_seidel(a, inv_diag, b, x, false);
        let mut res = vec![0.0; n];
        spmv(a, x, &mut res);
        res.iter_mut().zip(b).for_each(|(r, bi)| *r = bi - *r);
        let nc = lev.r.rows();
        let mut bc = vec![0.0; nc];
        spmv(&lev.r, &res, &mut bc);
        let mut xc = vec![0.0; nc];
        self.cycle(l + 1, &h.coarse_ops[l], &h.coarse_inv_diag[l], &bc, &mut xc);
        spmv(&lev.p, &xc, &mut res);
        x.iter_mut().zip(&res).for_each(|(v, e)| *v += e);
        hybrid_gauss_seidel(a, inv_diag, b, x, true);
    }
}

impl Coarsest {
    fn new(a: &Csr, inv_diag: Vec<f64>) -> Self {
        let n = a.rows();
        let lu = (n <= COARSEST_MAX * 4).then(|| {
            let mut d = DMatrix::<f64>::zeros(n, n);
            for (i, row) in a.outer_iterator().enumerate() {
                for (j, &v) in row.iter() {
                    d[(i, j)] = v;
                }
            }
            d.lu()
        });
        Self {
            unknowns: n,
            inv_diag,
            lu,
        }
    }

    fn solve(&self, a: &Csr, b: &[f64], x: &mut [f64]) {
        if let Some(sol) = self.lu.as_ref().and_then(|lu| lu.solve(&DVector::from_column_slice(b))) {
            if sol.iter().all(|v| v.is_finite()) {
                x.copy_from_slice(sol.as_slice());
                return;
            }
        }
        // singular or too large for dense LU: smoothing only
        for _ in 0..10 {
            hybrid_gauss_seidel(a, &self.inv_diag, b, x, false);
            hybrid_gauss_seidel(a, &self.inv_diag, b, x, true);
        }
    }
}

fn inverse_diagonal(a: &Csr) -> Option<Vec<f64>> {
    a.outer_iterator()
        .enumerate()
        .map(|(i, row)| {
            let d = row.get(i).copied().unwrap_or(0.0);
            (d != 0.0 && d.is_finite()).then(|| 1.0 / d)
        })
        .collect()
}

/// One sweep of Gauss-Seidel inside each block of `BLOCK` rows, with the values of the other
/// blocks from before the sweep; rows in reverse order when `backward`.
fn hybrid_gauss_seidel(a: &Csr, inv_diag: &[f64], b: &[f64], x: &mut [f64], backward: bool) {
    let ip = a.indptr();
    let ip = ip.raw_storage();
    let (idx, val) = (a.indices(), a.data());
    if x.len() <= BLOCK {
        // one block: plain Gauss-Seidel (the same operations as the blocked sweep)
        let mut row = |i: usize| {
            let mut s = b[i];
            let (lo, hi) = (ip[i] as usize, ip[i + 1] as usize);
            for (v, &j) in val[lo..hi].iter().zip(&idx[lo..hi]) {
                s -= v * x[j as usize];
            }
            x[i] += s * inv_diag[i];
        };
        if backward {
            (0..b.len()).rev().for_each(&mut row);
        } else {
            (0..b.len()).for_each(&mut row);
        }
        return;
    }
    let old = x.to_vec();
    let sweep = |(c, xs): (usize, &mut [f64])| {
        let start = c * BLOCK;
        let len = xs.len();
        let mut row = |k: usize| {
            let i = start + k;
            let mut s = b[i];
            let (lo, hi) = (ip[i] as usize, ip[i + 1] as usize);
            for (v, &j) in val[lo..hi].iter().zip(&idx[lo..hi]) {
                // j in this block (one unsigned comparison): its value of this sweep
                let j = j as usize;
                let local = j.wrapping_sub(start);
                let xj = if local < len { xs[local] } else { old[j] };
                s -= v * xj;
            }
            xs[k] += s * inv_diag[i];
        };
        if backward {
            (0..len).rev().for_each(&mut row);
        } else {
            (0..len).for_each(&mut row);
        }
    };
    x.par_chunks_mut(BLOCK).enumerate().for_each(sweep);
}

/// The strong connections of every row: j != i with |a_ij| >= theta max_(k != i) |a_ik|, as
/// (j, |a_ij|) in row order; none for a row without off-diagonal entries. Stored in compressed
/// rows, built by blocks of rows in parallel: one vector per row cost a third of the AMG set-up
/// at 64k unknowns, most of it waiting for the allocator's lock (perf).
struct StrongGraph {
    start: Vec<usize>,
    entries: Vec<(u32, f64)>,
}

impl StrongGraph {
    fn new(a: &Csr, theta: f64) -> Self {
        let n = a.rows();
        // per block: each row's count and the block's entries
        type Block = (Vec<u32>, Vec<(u32, f64)>);
        let blocks: Vec<Block> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let rows = b * BLOCK..((b + 1) * BLOCK).min(n);
                let mut lens = Vec::with_capacity(rows.len());
                let mut entries = Vec::with_capacity(rows.len() * 8);
                for i in rows {
                    let before = entries.len();
                    let row = a.outer_view(i).expect("row in range");
                    let max = row
                        .iter()
                        .filter(|(j, _)| *j != i)
                        .map(|(_, v)| v.abs())
                        .fold(0.0, f64::max);
                    if max > 0.0 {
                        entries.extend(
                            row.iter()
                                .filter(|&(j, v)| j != i && v.abs() >= theta * max)
                                .map(|(j, v)| (j as u32, v.abs())),
                        );
                    }
                    lens.push((entries.len() - before) as u32);
                }
                (lens, entries)
            })
            .collect();
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for (lens, _) in &blocks {
            for &l in lens {
                start.push(start.last().unwrap() + l as usize);
            }
        }
        let entries = sparse::concat(&blocks.iter().map(|(_, e)| e.as_slice()).collect::<Vec<_>>());
        Self { start, entries }
    }

    fn row(&self, i: usize) -> &[(u32, f64)] {
        &self.entries[self.start[i]..self.start[i + 1]]
    }
}

/// Vaněk's aggregation of the strong-connection graph: the aggregate of each row and the number
/// of aggregates. Every row gets an aggregate (a row without strong neighbours is its own).
fn aggregate(a: &Csr, theta: f64) -> (Vec<u32>, usize) {
    const NONE: u32 = u32::MAX;
    let n = a.rows();
    let strong = StrongGraph::new(a, theta);
    let mut agg = vec![NONE; n];
    let mut count = 0u32;
    // pass 1: rows whose whole strong neighbourhood is free start an aggregate
    for i in 0..n {
        let row = strong.row(i);
        if agg[i] == NONE && !row.is_empty() && row.iter().all(|&(j, _)| agg[j as usize] == NONE) {
            agg[i] = count;
            for &(j, _) in row {
                agg[j as usize] = count;
            }
            count += 1;
        }
    }
    // pass 2: the rest join the aggregate of their strongest pass-1 neighbour
    let first = agg.clone();
    for (i, a) in agg.iter_mut().enumerate() {
        if *a == NONE {
            let best = strong
                .row(i)
                .iter()
                .filter(|&&(j, _)| first[j as usize] != NONE)
                .max_by(|x, y| x.1.total_cmp(&y.1));
            if let Some(&(j, _)) = best {
                *a = first[j as usize];
            }
        }
    }
    // pass 3: leftovers form aggregates with their free strong neighbours
    for i in 0..n {
        if agg[i] == NONE {
            agg[i] = count;
            for &(j, _) in strong.row(i) {
                if agg[j as usize] == NONE {
                    agg[j as usize] = count;
                }
            }
            count += 1;
        }
    }
    (agg, count as usize)
}

/// P = (I - omega D^-1 A) P0 with omega = 4 / (3 rho), rho >= rho(D^-1 A) by Gershgorin.
fn smoothed_prolongator(a: &Csr, inv_diag: &[f64], agg: &[u32], n_agg: usize) -> Csr {
    let n = a.rows();
    let rho = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| {
            let row = a.outer_view(i).expect("row in range");
            row.data().iter().map(|v| v.abs()).sum::<f64>() * inv_diag[i].abs()
        })
        .reduce(|| 0.0, f64::max);
    let omega = 4.0 / (3.0 * rho.max(1.0));
    let chunks: Vec<RowChunk> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|c| {
            let rows = c * BLOCK..((c + 1) * BLOCK).min(n);
            let mut out = RowChunk::with_capacity(rows.len(), 8);
            let mut entries = Vec::with_capacity(64);
            for i in rows {
                entries.clear();
                entries.push((agg[i] as usize, 1.0));
                let s = omega * inv_diag[i];
                for (j, &v) in a.outer_view(i).expect("row in range").iter() {
                    entries.push((agg[j] as usize, -s * v));
                }
                out.push_row(&mut entries);
            }
            out
        })
        .collect();
    sparse::join(n_agg, chunks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::krylov::{bicgstab, cg, Preconditioner};
    use sprs::TriMatI;

    /// 5-point Laplacian on an m x m grid with Dirichlet walls, plus an optional skew
    /// (convection-like) part that makes it non-symmetric.
    fn laplacian_2d(m: usize, skew: f64) -> Csr {
        let n = m * m;
        let mut t = TriMatI::<f64, u32>::new((n, n));
        for i in 0..m {
            for j in 0..m {
                let k = i * m + j;
                t.add_triplet(k, k, 4.0);
                let mut add = |ii: usize, jj: usize, v: f64| t.add_triplet(k, ii * m + jj, v);
                if i > 0 {
                    add(i - 1, j, -1.0 - skew);
                }
                if i + 1 < m {
                    add(i + 1, j, -1.0 + skew);
                }
                if j > 0 {
                    add(i, j - 1, -1.0);
                }
                if j + 1 < m {
                    add(i, j + 1, -1.0);
                }
            }
        }
        t.to_csr()
    }

    #[test]
    fn hierarchy_coarsens_to_a_direct_solve() {
        let a = laplacian_2d(100, 0.0);
        let amg = Amg::new(&a).unwrap();
        let s = amg.shape();
        assert_eq!(s.unknowns[0], 10_000);
        assert!(*s.unknowns.last().unwrap() <= COARSEST_MAX, "{s:?}");
        assert!(s.unknowns.windows(2).all(|w| w[1] < w[0]), "{s:?}");
        // smoothed aggregation on a 5-point stencil: complexity well below 2 (Vaněk et al.)
        assert!(s.operator_complexity(a.nnz()) < 2.0, "{s:?}");
    }

    /// The point of multigrid: iterations that do not grow with the grid. The ILU(0) iteration
    /// count grows like the grid side (x 4 here from 32 to 256); AMG-CG's may grow by a few.
    #[test]
    fn iterations_stay_flat_as_the_grid_grows() {
        let mut its = Vec::new();
        for m in [32usize, 256] {
            let a = laplacian_2d(m, 0.0);
            let b: Vec<f64> = (0..m * m).map(|k| ((k * 7919) % 13) as f64 - 6.0).collect();
            let pre = Preconditioner::Amg(Amg::new(&a).unwrap());
            let mut x = vec![0.0; m * m];
            let rep = cg(&a, &b, &mut x, &pre, 1e-8, 500);
            assert!(rep.converged, "{m}: {rep:?}");
            its.push(rep.iterations);
        }
        assert!(its[1] <= its[0] + 6, "{its:?}");
        assert!(its[1] <= 25, "{its:?}");
    }

    #[test]
    fn preconditions_a_non_symmetric_system_in_bicgstab() {
        let m = 128;
        let a = laplacian_2d(m, 0.3);
        let b = vec![1.0; m * m];
        let mut x = vec![0.0; m * m];
        let pre = Preconditioner::Amg(Amg::new(&a).unwrap());
        let rep = bicgstab(&a, &b, &mut x, &pre, 1e-10, 200);
        assert!(rep.converged && rep.iterations < 30, "{rep:?}");
        let mut ax = vec![0.0; m * m];
        spmv(&a, &x, &mut ax);
        let err = ax.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(err < 1e-7, "{err}");
    }

    #[test]
    fn small_systems_are_solved_directly() {
        let a = laplacian_2d(10, 0.0);
        let amg = Amg::new(&a).unwrap();
        assert_eq!(amg.shape().unknowns, vec![100]);
        let b = vec![1.0; 100];
        let mut z = vec![0.0; 100];
        amg.apply(&a, &b, &mut z);
        let mut az = vec![0.0; 100];
        spmv(&a, &z, &mut az);
        assert!(az.iter().all(|v| (v - 1.0).abs() < 1e-12));
    }
}
