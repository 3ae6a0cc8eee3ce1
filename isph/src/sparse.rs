//! Building `sprs` CSR matrices row by row in parallel chunks, as the Poisson (Eq. 15) and the
//! implicit viscous systems do: each chunk collects its rows in order, and the chunks are joined
//! in order, so the matrix is the same for any number of threads.

use rayon::prelude::*;

/// A CSR matrix with 4-byte row pointers and column indices: the Poisson and viscous systems
/// and the AMG levels. At a million particles an 8-byte index was a third of each matrix and of
/// the memory the solves stream (the scene check allows 6e6 particles, about 2e8 entries, below
/// u32::MAX).
pub type Csr = sprs::CsMatI<f64, u32>;

/// Below this length vector operations run on one thread: waking the pool costs more than the
/// work (measured: 1.1 ms against 0.3 ms per BiCGSTAB iteration at 4k unknowns on 2 cores).
/// At 65,536 the fine AMG level of a 64k-particle dam break ran on one thread and 2 threads
/// were 1.24x faster than 1; at 8,192 they are 1.81x faster (540 -> 299 ms a step, isph bench,
/// 2026-12-17), 1.28x at 16k. Results do not depend on it (element-wise work, fixed chunks).
pub const PARALLEL_MIN: usize = 8_192;

/// Consecutive rows of a CSR matrix.
#[derive(Debug, Default)]
pub struct RowChunk {
    counts: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl RowChunk {
    pub fn with_capacity(rows: usize, per_row: usize) -> Self {
        Self {
            counts: Vec::with_capacity(rows),
            cols: Vec::with_capacity(rows * per_row),
            vals: Vec::with_capacity(rows * per_row),
        }
    }

    /// Appends one row from (column, value) entries in any order; entries of the same column
    /// are summed. `entries` is sorted in place.
    pub fn push_row(&mut self, entries: &mut [(usize, f64)]) {
        entries.sort_unstable_by_key(|e| e.0);
        let before = self.cols.len();
        for &(col, v) in entries.iter() {
            // columns are particle rows, below the scene check's particle limit
            debug_assert!(col < u32::MAX as usize, "column index {col} beyond u32");
            let col = col as u32;
            if self.cols.len() > before && *self.cols.last().unwrap() == col {
                *self.vals.last_mut().unwrap() += v;
            } else {
                self.cols.push(col);
                self.vals.push(v);
            }
        }
        self.counts.push(self.cols.len() - before);
    }
}

/// Joins chunks, in order, into an n_rows x n_cols CSR matrix.
pub fn join(n_cols: usize, chunks: Vec<RowChunk>) -> Csr {
    let n_rows: usize = chunks.iter().map(|c| c.counts.len()).sum();
    // checked before the row pointers are summed in u32
    assert!(
        u32::try_from(chunks.iter().map(|c| c.cols.len()).sum::<usize>()).is_ok(),
        "entries below u32::MAX"
    );
    let mut indptr: Vec<u32> = Vec::with_capacity(n_rows + 1);
    indptr.push(0);
    for c in &chunks {
        for &k in &c.counts {
            indptr.push(indptr.last().unwrap() + k as u32);
        }
    }
    let indices = concat(&chunks.iter().map(|c| c.cols.as_slice()).collect::<Vec<_>>());
    let data = concat(&chunks.iter().map(|c| c.vals.as_slice()).collect::<Vec<_>>());
    Csr::new((n_rows, n_cols), indptr, indices, data)
}

/// The slices `parts` concatenated in order, copied in parallel: the join of arrays that chunks
/// of rows filled on their own (CSR rows here, neighbour lists in `neighbours`). At a million
/// particles a sequential join of the neighbour lists took 520 ms of a 780 ms build.
pub fn concat<T: Copy + Send + Sync>(parts: &[&[T]]) -> Vec<T> {
    let total: usize = parts.iter().map(|p| p.len()).sum();
    let mut out: Vec<T> = Vec::with_capacity(total);
    let mut pieces = Vec::with_capacity(parts.len());
    let mut rest = &mut out.spare_capacity_mut()[..total];
    for src in parts {
        let (piece, tail) = rest.split_at_mut(src.len());
        pieces.push((piece, *src));
        rest = tail;
    }
    pieces.into_par_iter().for_each(|(piece, src)| {
        for (d, s) in piece.iter_mut().zip(src) {
            d.write(*s);
        }
    });
    // SAFETY: the pieces tile out[..total] (split off one after another, their lengths summing
    // to total) and each was written element by element above, so all total elements are
    // initialised
    unsafe { out.set_len(total) };
    out
}

/// out[k] = f(k) for every k, in parallel only for long vectors.
pub fn fill(out: &mut [f64], f: impl Fn(usize, f64) -> f64 + Sync) {
    if out.len() < PARALLEL_MIN {
        out.iter_mut().enumerate().for_each(|(k, o)| *o = f(k, *o));
    } else {
        out.par_iter_mut().enumerate().for_each(|(k, o)| *o = f(k, *o));
    }
}

/// y = A x.
pub fn spmv(a: &Csr, x: &[f64], y: &mut [f64]) {
    let indptr = a.indptr();
    let ip = indptr.raw_storage();
    let idx = a.indices();
    let val = a.data();
    fill(y, |r, _| {
        let (lo, hi) = (ip[r] as usize, ip[r + 1] as usize);
        // over the row's slices: no bounds check on the matrix arrays; the sum in storage order
        val[lo..hi]
            .iter()
            .zip(&idx[lo..hi])
            .fold(0.0, |s, (v, &c)| s + v * x[c as usize])
    });
}

/// y0 = A x0 and y1 = A x1 in one pass over A: each the same sums as `spmv`, to the bit.
pub fn spmv_pair(a: &Csr, x: [&[f64]; 2], y: [&mut [f64]; 2]) {
    let indptr = a.indptr();
    let ip = indptr.raw_storage();
    let (idx, val) = (a.indices(), a.data());
    let [x0, x1] = x;
    let row = |r: usize| {
        let (lo, hi) = (ip[r] as usize, ip[r + 1] as usize);
        val[lo..hi]
            .iter()
            .zip(&idx[lo..hi])
            .fold((0.0, 0.0), |(s0, s1), (v, &c)| {
                let c = c as usize;
                (s0 + v * x0[c], s1 + v * x1[c])
            })
    };
    let [y0, y1] = y;
    if y0.len() < PARALLEL_MIN {
        y0.iter_mut()
            .zip(y1.iter_mut())
            .enumerate()
            .for_each(|(r, (a, b))| (*a, *b) = row(r));
    } else {
        y0.par_iter_mut()
            .zip(y1.par_iter_mut())
            .enumerate()
            .for_each(|(r, (a, b))| (*a, *b) = row(r));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_merge_duplicates_and_chunks_join_in_order() {
        let mut a = RowChunk::default();
        a.push_row(&mut [(2, 1.0), (0, 2.0), (2, 0.5)]);
        let mut b = RowChunk::default();
        b.push_row(&mut [(1, 3.0)]);
        b.push_row(&mut []);
        let m = join(3, vec![a, b]);
        assert_eq!(m.rows(), 3);
        assert_eq!(m.get(0, 0), Some(&2.0));
        assert_eq!(m.get(0, 2), Some(&1.5));
        assert_eq!(m.get(1, 1), Some(&3.0));
        assert_eq!(m.nnz(), 3);
    }
}
