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

/// One chunk's rows: counts, j, r_ij, W, (dW/dr)/r.
type ChunkRows = (Vec<usize>, Vec<u32>, Vec<Vec2>, Vec<f64>, Vec<f64>);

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
    let r2max = support * support;
    let n = pos.len();
    let chunks: Vec<ChunkRows> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let range = c * CHUNK..((c + 1) * CHUNK).min(n);
            let mut counts = Vec::with_capacity(range.len());
            let cap = range.len() * 24;
            let (mut js, mut rs, mut ws, mut fs) = (
                Vec::with_capacity(cap),
                Vec::with_capacity(cap),
                Vec::with_capacity(cap),
                Vec::with_capacity(cap),
            );
            let mut cand: Vec<u32> = Vec::with_capacity(64);
            for i in range {
                let before = js.len();
                let pi = pos[i];
                let (ix, iy) = grid.coords(pi);
                cand.clear();
                for dy in -1i64..=1 {
                    let cy = iy as i64 + dy;
                    if cy < 0 || cy >= grid.ny as i64 {
                        continue;
                    }
                    for dxc in -1i64..=1 {
                        let mut cx = ix as i64 + dxc;
                        if grid.periodic {
                            cx = cx.rem_euclid(grid.nx as i64);
                        } else if cx < 0 || cx >= grid.nx as i64 {
                            continue;
                        }
                        let cell = cy as usize * grid.nx + cx as usize;
                        cand.extend_from_slice(&grid.sorted[grid.cell_start[cell]..grid.cell_start[cell + 1]]);
                    }
                }
                // a periodic grid of fewer than 3 cells visits a cell twice
                if grid.periodic && grid.nx < 3 {
                    cand.sort_unstable();
                    cand.dedup();
                }
                let fluid_i = i < n_fluid;
                for &j in &cand {
                    let j = j as usize;
                    if j == i || (!fluid_i && j >= n_fluid) {
                        continue;
                    }
                    let mut d = pi - pos[j];
                    if let Some(p) = periodic {
                        d.x = p.image(d.x);
                    }
                    let r2 = d.norm_squared();
                    if r2 < r2max {
                        let r = r2.sqrt();
                        js.push(j as u32);
                        rs.push(d);
                        ws.push(kernel.w(r));
                        fs.push(kernel.dw_over_r(r));
                    }
                }
                counts.push(js.len() - before);
            }
            (counts, js, rs, ws, fs)
        })
        .collect();
    let total: usize = chunks.iter().map(|c| c.1.len()).sum();
    let mut out = Neighbours {
        start: Vec::with_capacity(n + 1),
        j: Vec::with_capacity(total),
        rij: Vec::with_capacity(total),
        w: Vec::with_capacity(total),
        f: Vec::with_capacity(total),
        i: Vec::with_capacity(total),
    };
    out.start.push(0);
    for (counts, js, rs, ws, fs) in chunks {
        for c in counts {
            let last = *out.start.last().unwrap();
            let row = out.start.len() - 1;
            out.i.extend(std::iter::repeat_n(row as u32, c));
            out.start.push(last + c);
        }
        out.j.extend(js);
        out.rij.extend(rs);
        out.w.extend(ws);
        out.f.extend(fs);
    }
    out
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
