//! Cell-linked-list neighbour search, O(N), threaded with rayon.
//!
//! Particles are binned into cells at least half a kernel support wide (counting sort, stable in
//! particle index); each particle then scans the 5 x 5 block of cells around its own. Neighbour
//! lists are stored in compressed rows with the pair data every operator needs (r_ij, W_ij and
//! (dW/dr)/r); each list runs cell by cell in a fixed order. Work is split into fixed chunks of
//! particles and the chunks are concatenated in order, so the lists are identical for any
//! number of threads.
//!
//! Fluid particles list every particle within the support except themselves; wall particles list
//! only fluid particles (walls never interact with walls).

use crate::geometry::Vec2;
use crate::kernel::Kernel;
use rayon::prelude::*;

const CHUNK: usize = 512;
/// Cells per kernel support: a particle scans the BLOCK x BLOCK cells around its own. With
/// cells of half the support a 5 x 5 block covers (5/2)^2 = 6.25 supports squared against the
/// 9 of a 3 x 3 block of whole-support cells, so 30 % fewer candidates.
const REACH: usize = 2;
const BLOCK: usize = 2 * REACH + 1;

/// Neighbour lists in compressed-row form.
#[derive(Debug, Clone, Default)]
pub struct Neighbours {
    /// Row i is `start[i]..start[i + 1]`.
    pub start: Vec<usize>,
    /// Neighbour index j.
    pub j: Vec<u32>,
    /// r_ij = r_i - r_j [m] (minimum image when periodic).
    pub rij: Vec<Vec2>,
    /// W(|r_ij|) [1/m^2].
    pub w: Vec<f64>,
    /// (dW/dr)/r [1/m^4]: grad_i W_ij = f * r_ij.
    pub f: Vec<f64>,
}

impl Neighbours {
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i]..self.start[i + 1]
    }
    pub fn count(&self, i: usize) -> usize {
        self.start[i + 1] - self.start[i]
    }
    pub fn pairs(&self) -> usize {
        self.j.len()
    }

    /// Splits `per_pair`, one value per pair of rows `0..rows` (length `start[rows]`), into
    /// those rows: rows are contiguous, so each can be filled by its own thread.
    /// Calls `f(i, q, &mut per_pair[q])` for every pair q of rows `0..rows` (`per_pair` of
    /// length `start[rows]`), rows in parallel.
    pub fn for_each_pair<T: Send>(&self, per_pair: &mut [T], rows: usize, f: impl Fn(usize, usize, &mut T) + Sync) {
        self.split_rows(per_pair, rows)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, row)| {
                for (slot, q) in row.iter_mut().zip(self.range(i)) {
                    f(i, q, slot);
                }
            });
    }

    pub fn split_rows<'a, T>(&self, per_pair: &'a mut [T], rows: usize) -> Vec<&'a mut [T]> {
        let mut out = Vec::with_capacity(rows);
        let mut rest = per_pair;
        for i in 0..rows {
            let (row, tail) = rest.split_at_mut(self.count(i));
            out.push(row);
            rest = tail;
        }
        out
    }
}

/// Periodicity in x: the interval [x_min, x_max).
#[derive(Debug, Clone, Copy)]
pub struct PeriodicX {
    pub x_min: f64,
    pub x_max: f64,
}

impl PeriodicX {
    #[inline]
    pub fn length(&self) -> f64 {
        self.x_max - self.x_min
    }
    /// Wraps x into [x_min, x_max).
    #[inline]
    pub fn wrap(&self, x: f64) -> f64 {
        let l = self.length();
        let mut y = x;
        if y < self.x_min {
            y += l * ((self.x_min - y) / l).ceil();
        }
        if y >= self.x_max {
            y -= l * ((y - self.x_min) / l).floor();
        }
        if y >= self.x_max {
            y = self.x_min;
        }
        y
    }
    /// Minimum-image difference in x.
    #[inline]
    pub fn image(&self, dx: f64) -> f64 {
        let l = self.length();
        if dx > 0.5 * l {
            dx - l
        } else if dx < -0.5 * l {
            dx + l
        } else {
            dx
        }
    }
}

struct Grid {
    lo: Vec2,
    cell: Vec2,
    nx: usize,
    ny: usize,
    periodic: bool,
    /// Particles sorted by cell; `cell_start[c]..cell_start[c + 1]` are the ones in cell c.
    sorted: Vec<u32>,
    cell_start: Vec<usize>,
}

impl Grid {
    fn new(pos: &[Vec2], support: f64, periodic: Option<PeriodicX>) -> Self {
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // Cells of at least support / REACH, so that the (2 REACH + 1)^2 cells around a particle
        // hold all its neighbours. A particle flung far away must not make more cells than
        // memory holds: past 8 cells per particle the cells grow (the search stays complete,
        // only slower).
        let support = support / REACH as f64;
        let span = hi - lo;
        let natural_x = match periodic {
            Some(p) => (p.length() / support).floor().max(1.0),
            None => (span.x / support).floor() + 1.0,
        };
        let natural_y = (span.y / support).floor() + 1.0;
        let limit = (8 * pos.len()).max(1024) as f64;
        let scale = (natural_x * natural_y / limit).sqrt().max(1.0);
        // clamped to the limit: with one particle flung 1e30 m along x the square-root scaling
        // alone left 5e16 columns (found by the checkpoint fuzz)
        let max_nx = (natural_x / scale).floor().clamp(1.0, limit);
        let max_ny = (limit / max_nx).floor().max(1.0);
        let (nx, cx, px) = match periodic {
            Some(p) => {
                lo.x = p.x_min;
                let n = natural_x.min(max_nx);
                (n as usize, p.length() / n, n >= BLOCK as f64)
            }
            None => {
                let n = natural_x.min(max_nx);
                (n as usize, (span.x / n).max(support), false)
            }
        };
        let ny_f = natural_y.min(max_ny);
        let (ny, cy) = (ny_f as usize, (span.y / ny_f).max(support));
        let cell = Vec2::new(cx, cy);
        let mut grid = Self {
            lo,
            cell,
            nx,
            ny,
            periodic: px || periodic.is_some(),
            sorted: Vec::new(),
            cell_start: Vec::new(),
        };
        let cells: Vec<u32> = pos.par_iter().map(|p| grid.cell_of(*p) as u32).collect();
        let mut counts = vec![0usize; nx * ny + 1];
        for &c in &cells {
            counts[c as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut sorted = vec![0u32; pos.len()];
        for (i, &c) in cells.iter().enumerate() {
            sorted[fill[c as usize]] = i as u32;
            fill[c as usize] += 1;
        }
        grid.sorted = sorted;
        grid.cell_start = counts;
        grid
    }

    #[inline]
    fn coords(&self, p: Vec2) -> (usize, usize) {
        let ix = (((p.x - self.lo.x) / self.cell.x).floor().max(0.0) as usize).min(self.nx - 1);
        let iy = (((p.y - self.lo.y) / self.cell.y).floor().max(0.0) as usize).min(self.ny - 1);
        (ix, iy)
    }

    /// The runs of `sorted` that hold the BLOCK x BLOCK cells around cell (ix, iy), row by row
    /// and, within a row, cell by cell from left to right (the order of the lists). A row's
    /// cells are consecutive in `sorted` except where a periodic row wraps, which splits it.
    fn block_runs(&self, ix: usize, iy: usize, runs: &mut Vec<std::ops::Range<usize>>) {
        runs.clear();
        let reach = REACH as i64;
        for dy in -reach..=reach {
            let cy = iy as i64 + dy;
            if cy < 0 || cy >= self.ny as i64 {
                continue;
            }
            let row = cy as usize * self.nx;
            if self.periodic {
                if self.nx < BLOCK {
                    // fewer columns than the block: every cell of the row once
                    runs.push(self.cell_start[row]..self.cell_start[row + self.nx]);
                    continue;
                }
                for dxc in -reach..=reach {
                    let cx = (ix as i64 + dxc).rem_euclid(self.nx as i64) as usize;
                    let a = self.cell_start[row + cx];
                    let b = self.cell_start[row + cx + 1];
                    // extend the previous run when this cell follows it in memory
                    match runs.last_mut() {
                        Some(last) if last.end == a && dxc > -reach => last.end = b,
                        _ => runs.push(a..b),
                    }
                }
            } else {
                let lo = ix.saturating_sub(REACH);
                let hi = (ix + REACH).min(self.nx - 1);
                runs.push(self.cell_start[row + lo]..self.cell_start[row + hi + 1]);
            }
        }
    }

    #[inline]
    fn cell_of(&self, p: Vec2) -> usize {
        let (ix, iy) = self.coords(p);
        iy * self.nx + ix
    }
}

/// Builds the neighbour lists of all particles at positions `pos`, of which the first `n_fluid`
/// are fluid: every pair closer than the kernel's support.
///
/// One pass over fixed chunks of particles: each chunk scans its particles' cell blocks
/// into a buffer of neighbour indices of its own (positions in cell order as separate x and y
/// arrays, so a row of the block is one contiguous run of each); the chunks are joined in
/// order, so the lists are identical for any number of threads, and a second, branch-free pass
/// over the joined rows writes r_ij and the kernel (`pair_data`). (Measured 2026-12-17 on the
/// K-O dam break at 0.3 s, 5,702 particles, 1 thread: 3.8 ms a build with a counting pass, a
/// zero-filled output and a filling pass; the numbers after this version are in
/// docs/validation.md.)
pub fn build(pos: &[Vec2], n_fluid: usize, kernel: &Kernel, periodic: Option<PeriodicX>) -> Neighbours {
    let support = kernel.support();
    let grid = Grid::new(pos, support, periodic);
    let n = pos.len();
    let search = Search {
        xs: grid.sorted.par_iter().map(|&k| pos[k as usize].x).collect(),
        ys: grid.sorted.par_iter().map(|&k| pos[k as usize].y).collect(),
        grid,
        pos,
        n_fluid,
        periodic,
        r2max: support * support,
    };
    let chunks: Vec<ChunkLists> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| search.chunk(c * CHUNK..((c + 1) * CHUNK).min(n)))
        .collect();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0);
    for c in &chunks {
        for &len in &c.len {
            start.push(start.last().unwrap() + len as usize);
        }
    }
    // joined in parallel (crate::sparse::concat)
    let j = crate::sparse::concat(&chunks.iter().map(|c| c.j.as_slice()).collect::<Vec<_>>());
    drop(chunks);
    let (rij, w, f) = pair_data(pos, &start, &j, periodic, kernel);
    Neighbours { start, j, rij, w, f }
}

/// r_ij (the minimum image when periodic: the same operations as the scan's, so the same bits),
/// W_ij and (dW/dr)/r of every pair, written straight into the joined lists by chunks of rows in
/// parallel. The chunks keep only j: the pair data is 32 of a pair's 36 bytes, and holding it
/// twice, in the chunk buffers and in the joined lists, was the peak memory of a step at a
/// million particles (heaptrack, `isph bench --sizes 1000000`: 1.96 GB live, 1.44 GB of it the
/// lists and their chunks).
fn pair_data(
    pos: &[Vec2],
    start: &[usize],
    j: &[u32],
    periodic: Option<PeriodicX>,
    kernel: &Kernel,
) -> (Vec<Vec2>, Vec<f64>, Vec<f64>) {
    let total = j.len();
    let (mut rij, mut w, mut f) = (
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
    );
    let mut pieces: Vec<Piece> = Vec::new();
    let (mut rest_r, mut rest_w, mut rest_f) = (
        &mut rij.spare_capacity_mut()[..total],
        &mut w.spare_capacity_mut()[..total],
        &mut f.spare_capacity_mut()[..total],
    );
    let rows = start.len() - 1;
    for c in 0..rows.div_ceil(CHUNK) {
        let range = c * CHUNK..((c + 1) * CHUNK).min(rows);
        let len = start[range.end] - start[range.start];
        let (r, tr) = rest_r.split_at_mut(len);
        let (wq, tw) = rest_w.split_at_mut(len);
        let (fq, tf) = rest_f.split_at_mut(len);
        pieces.push((range, r, wq, fq));
        (rest_r, rest_w, rest_f) = (tr, tw, tf);
    }
    let lists = Rows { pos, start, j, kernel };
    match periodic {
        None => lists.write(pieces, |d| d),
        Some(p) => lists.write(pieces, |mut d: Vec2| {
            d.x = p.image(d.x);
            d
        }),
    }
    // SAFETY: the pieces tile [..total] of each array (split off one after another, their
    // lengths start[end] - start[begin] of consecutive row ranges summing to start[rows] =
    // total), and every pair of every row of a piece was written above
    unsafe {
        rij.set_len(total);
        w.set_len(total);
        f.set_len(total);
    }
    (rij, w, f)
}

/// What `pair_data` reads.
struct Rows<'a> {
    pos: &'a [Vec2],
    start: &'a [usize],
    j: &'a [u32],
    kernel: &'a Kernel,
}

/// Rows of a chunk and its slices of r_ij, W_ij and (dW/dr)/r, to be written.
type Piece<'a> = (
    std::ops::Range<usize>,
    &'a mut [std::mem::MaybeUninit<Vec2>],
    &'a mut [std::mem::MaybeUninit<f64>],
    &'a mut [std::mem::MaybeUninit<f64>],
);

impl Rows<'_> {
    /// Writes every pair of every piece's rows, pieces in parallel.
    fn write(&self, pieces: Vec<Piece>, image: impl Fn(Vec2) -> Vec2 + Sync) {
        pieces.into_par_iter().for_each(|(range, r, wq, fq)| {
            let mut k = 0;
            for i in range {
                let pi = self.pos[i];
                for &jq in &self.j[self.start[i]..self.start[i + 1]] {
                    let d = image(pi - self.pos[jq as usize]);
                    let (wv, fv) = self.kernel.w_and_dw_over_r(d.norm());
                    r[k].write(d);
                    wq[k].write(wv);
                    fq[k].write(fv);
                    k += 1;
                }
            }
            debug_assert_eq!(k, r.len());
        });
    }
}

/// One row's candidates, reused from row to row.
#[derive(Default)]
struct Scratch {
    j: Vec<u32>,
    /// The candidates of a periodic row narrower than the block, in particle order.
    by_index: Vec<usize>,
}

/// The lists of one chunk of rows (the pair data is computed after the join, `pair_data`).
#[derive(Default)]
struct ChunkLists {
    len: Vec<u32>,
    j: Vec<u32>,
}

/// The cell grid and what a particle's scan of it needs.
struct Search<'a> {
    grid: Grid,
    /// Positions in cell order (`grid.sorted`), x and y apart.
    xs: Vec<f64>,
    ys: Vec<f64>,
    pos: &'a [Vec2],
    n_fluid: usize,
    periodic: Option<PeriodicX>,
    r2max: f64,
}

impl Search<'_> {
    /// The rows `range`: pairs in list order (cell by cell, within a cell in particle order).
    fn chunk(&self, range: std::ops::Range<usize>) -> ChunkLists {
        let mut out = ChunkLists {
            len: Vec::with_capacity(range.len()),
            j: Vec::with_capacity(range.len() * 24),
        };
        let mut runs = Vec::with_capacity(9);
        let mut scratch = Scratch::default();
        for i in range {
            let before = out.j.len();
            self.runs_of(i, &mut runs, &mut scratch.by_index);
            match self.periodic {
                None => self.scan(i, &runs, &mut scratch, &mut out, |d| d),
                Some(p) => self.scan(i, &runs, &mut scratch, &mut out, |mut d: Vec2| {
                    d.x = p.image(d.x);
                    d
                }),
            }
            out.len.push((out.j.len() - before) as u32);
        }
        out
    }

    /// The runs of cell-ordered positions particle i scans (see `Grid::block_runs`).
    fn runs_of(&self, i: usize, runs: &mut Vec<std::ops::Range<usize>>, by_index: &mut Vec<usize>) {
        let grid = &self.grid;
        let (ix, iy) = grid.coords(self.pos[i]);
        grid.block_runs(ix, iy, runs);
        if grid.periodic && grid.nx < BLOCK {
            // a periodic grid of fewer columns than the block: whole rows, in particle order
            by_index.clear();
            by_index.extend(runs.iter().flat_map(|r| r.clone()));
            by_index.sort_unstable_by_key(|&k| grid.sorted[k]);
            runs.clear();
            runs.extend(by_index.iter().map(|&k| k..k + 1));
        }
    }

    /// Appends every neighbour of i in `runs` to `out` (j; `image` takes the minimum image of
    /// r_ij for the distance): fluid particles list all particles but themselves, walls only fluid.
    /// Branch-free: every candidate is written to the scratch row and the row's end advances
    /// only past the accepted ones (about half of a 5 x 5 block is within the support, so a
    /// branch on it would be mispredicted often).
    #[inline(never)]
    fn scan(
        &self,
        i: usize,
        runs: &[std::ops::Range<usize>],
        scratch: &mut Scratch,
        out: &mut ChunkLists,
        image: impl Fn(Vec2) -> Vec2,
    ) {
        let pi = self.pos[i];
        let (sorted, xs, ys) = (&self.grid.sorted, &self.xs, &self.ys);
        let j_max = if i < self.n_fluid {
            u32::MAX
        } else {
            self.n_fluid as u32
        };
        let candidates: usize = runs.iter().map(|r| r.len()).sum();
        if scratch.j.len() < candidates {
            scratch.j.resize(candidates, 0);
        }
        let sj = &mut scratch.j[..candidates];
        let (px, py, r2max, me) = (pi.x, pi.y, self.r2max, i as u32);
        let mut n = 0;
        for run in runs {
            let (xs, ys, js) = (&xs[run.clone()], &ys[run.clone()], &sorted[run.clone()]);
            for ((&x, &y), &j) in xs.iter().zip(ys).zip(js) {
                let d = image(Vec2::new(px - x, py - y));
                let keep = (d.x * d.x + d.y * d.y < r2max) & (j != me) & (j < j_max);
                sj[n] = j;
                n += usize::from(keep);
            }
        }
        out.j.extend_from_slice(&sj[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;

    fn brute(pos: &[Vec2], n_fluid: usize, support: f64, periodic: Option<PeriodicX>) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                (0..pos.len())
                    .filter(|&j| {
                        if j == i || (i >= n_fluid && j >= n_fluid) {
                            return false;
                        }
                        let mut d = pos[i] - pos[j];
                        if let Some(p) = periodic {
                            d.x = p.image(d.x);
                        }
                        d.norm() < support
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_with_and_without_periodicity() {
        // a pseudo-random cloud, fixed seed (LCG), so the test is repeatable
        let mut s = 12345u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pos: Vec<Vec2> = (0..700).map(|_| Vec2::new(rnd(), 0.5 * rnd())).collect();
        // a periodic strip narrower than the cell block (0.1 m against 5 cells of 0.03 m)
        let narrow: Vec<Vec2> = (0..300).map(|_| Vec2::new(0.1 * rnd(), 0.5 * rnd())).collect();
        let k = Kernel::new(KernelKind::CubicSpline, 0.03);
        for (pos, periodic) in [
            (&pos, None),
            (&pos, Some(PeriodicX { x_min: 0.0, x_max: 1.0 })),
            (&narrow, Some(PeriodicX { x_min: 0.0, x_max: 0.1 })),
            (
                &narrow,
                Some(PeriodicX {
                    x_min: 0.0,
                    x_max: 0.16,
                }),
            ),
        ] {
            let nb = build(pos, 200, &k, periodic);
            assert_eq!(nb.start.len(), pos.len() + 1);
            let reference = brute(pos, 200, k.support(), periodic);
            for (i, expected) in reference.iter().enumerate() {
                // lists run cell by cell; as sets they must equal the brute-force ones
                let mut got = nb.j[nb.range(i)].to_vec();
                got.sort_unstable();
                assert_eq!(&got, expected, "particle {i}");
                for q in nb.range(i) {
                    let mut d = pos[i] - pos[nb.j[q] as usize];
                    if let Some(p) = periodic {
                        d.x = p.image(d.x);
                    }
                    assert_eq!((nb.rij[q], nb.w[q], nb.f[q]), (d, k.w(d.norm()), k.dw_over_r(d.norm())));
                }
            }
        }
    }
}
