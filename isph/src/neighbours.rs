//! Cell-linked-list neighbour search, O(N), threaded with rayon.
//!
//! Particles are binned into square cells at least one kernel support wide (counting sort, stable
//! in particle index); each particle then scans the 3x3 block of cells around its own. Neighbour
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
    /// Particle i of each pair (the row it belongs to).
    pub i: Vec<u32>,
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
        // Cells of at least the support, so that the 3 x 3 cells around a particle hold all its
        // neighbours. A particle flung far away must not make more cells than memory holds: past
        // 4 cells per particle the cells grow (the search stays complete, only slower).
        let span = hi - lo;
        let natural_x = match periodic {
            Some(p) => (p.length() / support).floor().max(1.0),
            None => (span.x / support).floor() + 1.0,
        };
        let natural_y = (span.y / support).floor() + 1.0;
        let limit = (4 * pos.len()).max(1024) as f64;
        let scale = (natural_x * natural_y / limit).sqrt().max(1.0);
        // clamped to the limit: with one particle flung 1e30 m along x the square-root scaling
        // alone left 5e16 columns (found by the checkpoint fuzz)
        let max_nx = (natural_x / scale).floor().clamp(1.0, limit);
        let max_ny = (limit / max_nx).floor().max(1.0);
        let (nx, cx, px) = match periodic {
            Some(p) => {
                lo.x = p.x_min;
                let n = natural_x.min(max_nx);
                (n as usize, p.length() / n, n >= 3.0)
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

    /// The runs of `sorted` that hold the 3 x 3 cells around cell (ix, iy), row by row and,
    /// within a row, cell by cell from left to right (the order of the lists). A row's cells are
    /// consecutive in `sorted` except where a periodic row wraps, which splits it.
    fn block_runs(&self, ix: usize, iy: usize, runs: &mut Vec<std::ops::Range<usize>>) {
        runs.clear();
        for dy in -1i64..=1 {
            let cy = iy as i64 + dy;
            if cy < 0 || cy >= self.ny as i64 {
                continue;
            }
            let row = cy as usize * self.nx;
            if self.periodic {
                if self.nx < 3 {
                    // fewer than 3 columns: every cell of the row once
                    runs.push(self.cell_start[row]..self.cell_start[row + self.nx]);
                    continue;
                }
                for dxc in -1i64..=1 {
                    let cx = (ix as i64 + dxc).rem_euclid(self.nx as i64) as usize;
                    let a = self.cell_start[row + cx];
                    let b = self.cell_start[row + cx + 1];
                    // extend the previous run when this cell follows it in memory
                    match runs.last_mut() {
                        Some(last) if last.end == a && dxc > -1 => last.end = b,
                        _ => runs.push(a..b),
                    }
                }
            } else {
                let lo = ix.saturating_sub(1);
                let hi = (ix + 1).min(self.nx - 1);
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
/// are fluid.
pub fn build(pos: &[Vec2], n_fluid: usize, kernel: &Kernel, periodic: Option<PeriodicX>) -> Neighbours {
    build_with_skin(pos, n_fluid, kernel, periodic, 0.0)
}

/// As `build`, but listing pairs up to the support plus `skin` [m] (a Verlet list): pairs beyond
/// the support carry W = 0, and `refresh` can move the list to positions that moved by less
/// than skin / 2 each.
pub fn build_with_skin(
    pos: &[Vec2],
    n_fluid: usize,
    kernel: &Kernel,
    periodic: Option<PeriodicX>,
    skin: f64,
) -> Neighbours {
    let support = kernel.support() + skin;
    let grid = Grid::new(pos, support, periodic);
    let n = pos.len();
    let search = Search {
        // positions in cell order: the cells of one row of the 3 x 3 block are consecutive, so
        // a particle scans three contiguous runs of this array
        sorted_pos: grid.sorted.iter().map(|&k| pos[k as usize]).collect(),
        grid,
        pos,
        n_fluid,
        periodic,
        r2max: support * support,
    };
    // two passes over fixed chunks of particles: count each row, then fill the rows in place,
    // so the lists are written once, in order, for any number of threads
    let chunks: Vec<std::ops::Range<usize>> = (0..n.div_ceil(CHUNK))
        .map(|c| c * CHUNK..((c + 1) * CHUNK).min(n))
        .collect();
    let counts: Vec<Vec<usize>> = chunks
        .par_iter()
        .map(|range| {
            let mut scratch = Scratch::default();
            range
                .clone()
                .map(|i| {
                    let mut c = 0;
                    search.for_each(i, &mut scratch, |_, _, _| c += 1);
                    c
                })
                .collect()
        })
        .collect();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0);
    for c in counts.iter().flatten() {
        start.push(start.last().unwrap() + c);
    }
    let total = start[n];
    let mut out = Neighbours {
        j: vec![0; total],
        rij: vec![Vec2::zeros(); total],
        w: vec![0.0; total],
        f: vec![0.0; total],
        i: vec![0; total],
        start,
    };
    // each chunk's pairs are one contiguous slice of every array
    let mut parts = Vec::with_capacity(chunks.len());
    {
        let (mut j, mut rij, mut w, mut f, mut ii) = (
            &mut out.j[..],
            &mut out.rij[..],
            &mut out.w[..],
            &mut out.f[..],
            &mut out.i[..],
        );
        for range in &chunks {
            let len = out.start[range.end] - out.start[range.start];
            let (j0, j1) = j.split_at_mut(len);
            let (r0, r1) = rij.split_at_mut(len);
            let (w0, w1) = w.split_at_mut(len);
            let (f0, f1) = f.split_at_mut(len);
            let (i0, i1) = ii.split_at_mut(len);
            parts.push((range.clone(), j0, r0, w0, f0, i0));
            (j, rij, w, f, ii) = (j1, r1, w1, f1, i1);
        }
    }
    parts.into_par_iter().for_each(|(range, js, rs, ws, fs, is)| {
        let mut scratch = Scratch::default();
        let mut q = 0;
        for i in range {
            search.for_each(i, &mut scratch, |j, d, r2| {
                let r = r2.sqrt();
                js[q] = j as u32;
                rs[q] = d;
                ws[q] = kernel.w(r);
                fs[q] = kernel.dw_over_r(r);
                is[q] = i as u32;
                q += 1;
            });
        }
    });
    out
}

/// The cell grid and what a particle's scan of it needs.
struct Search<'a> {
    grid: Grid,
    sorted_pos: Vec<Vec2>,
    pos: &'a [Vec2],
    n_fluid: usize,
    periodic: Option<PeriodicX>,
    r2max: f64,
}

/// Per-thread buffers of a scan.
#[derive(Default)]
struct Scratch {
    runs: Vec<std::ops::Range<usize>>,
    by_index: Vec<usize>,
}

impl Search<'_> {
    /// Calls `pair(j, r_ij, r_ij^2)` for every neighbour j of particle i within the search
    /// radius, in list order: cell by cell, and within a cell in particle order.
    #[inline]
    fn for_each(&self, i: usize, s: &mut Scratch, mut pair: impl FnMut(usize, Vec2, f64)) {
        let grid = &self.grid;
        let pi = self.pos[i];
        let (ix, iy) = grid.coords(pi);
        grid.block_runs(ix, iy, &mut s.runs);
        if grid.periodic && grid.nx < 3 {
            // a periodic grid of fewer than 3 columns: whole rows, in particle order
            s.by_index.clear();
            s.by_index.extend(s.runs.iter().flat_map(|r| r.clone()));
            s.by_index.sort_unstable_by_key(|&k| grid.sorted[k]);
            s.runs.clear();
            s.runs.extend(s.by_index.iter().map(|&k| k..k + 1));
        }
        let fluid_i = i < self.n_fluid;
        for run in &s.runs {
            for k in run.clone() {
                let j = grid.sorted[k] as usize;
                if j == i || (!fluid_i && j >= self.n_fluid) {
                    continue;
                }
                let mut d = pi - self.sorted_pos[k];
                if let Some(p) = self.periodic {
                    d.x = p.image(d.x);
                }
                let r2 = d.norm_squared();
                if r2 < self.r2max {
                    pair(j, d, r2);
                }
            }
        }
    }
}

/// Recomputes the pair data of a Verlet list for new positions (same pairs).
pub fn refresh(nb: &mut Neighbours, pos: &[Vec2], kernel: &Kernel, periodic: Option<PeriodicX>) {
    let (is, js) = (&nb.i, &nb.j);
    nb.rij
        .par_iter_mut()
        .zip(nb.w.par_iter_mut())
        .zip(nb.f.par_iter_mut())
        .enumerate()
        .for_each(|(q, ((d, w), f))| {
            let mut r = pos[is[q] as usize] - pos[js[q] as usize];
            if let Some(p) = periodic {
                r.x = p.image(r.x);
            }
            let len = r.norm();
            *d = r;
            *w = kernel.w(len);
            *f = kernel.dw_over_r(len);
        });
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
        let k = Kernel::new(KernelKind::CubicSpline, 0.03);
        for periodic in [None, Some(PeriodicX { x_min: 0.0, x_max: 1.0 })] {
            let nb = build(&pos, 500, &k, periodic);
            let reference = brute(&pos, 500, k.support(), periodic);
            for (i, expected) in reference.iter().enumerate() {
                // lists run cell by cell; as sets they must equal the brute-force ones
                let mut got = nb.j[nb.range(i)].to_vec();
                got.sort_unstable();
                assert_eq!(&got, expected, "particle {i}");
            }
        }
    }
}
