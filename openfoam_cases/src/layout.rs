//! The VOF mesh of a scene: a 2-D multi-block structured mesh on a tensor grid of break lines.
//!
//! The scene's one-sided walls must trace the left, bottom and right sides of a rectangle (the
//! tank); its two-sided walls must be vertical plates (gates). The x break lines are the tank
//! sides and each plate's two faces, the y break lines the bed, the top and each plate's lower and
//! upper ends. Every rectangle between neighbouring break lines is one blockMesh block unless a
//! plate fills it. Each interval gets round(length / cell) cells (at least one), so the mesh is a
//! tensor grid of cell centres with the plate cells left out, which is what the sampling contours.

use crate::CaseError;
use isph::scene::{Scene, SolidSide};

/// The block structure and cell geometry of one VOF mesh.
#[derive(Debug, Clone)]
pub struct Layout {
    /// x break lines [m], increasing.
    pub x_breaks: Vec<f64>,
    /// y break lines [m], increasing; the last is the open top.
    pub y_breaks: Vec<f64>,
    /// Cells in each x interval.
    pub nx: Vec<usize>,
    /// Cells in each y interval.
    pub ny: Vec<usize>,
    /// solid[bj * n_bx + bi]: block (bi, bj) is inside a plate and not meshed.
    pub solid: Vec<bool>,
    /// Thickness of the 2-D mesh in z [m] (one cell).
    pub dz: f64,
}

const EPS: f64 = 1e-9;

impl Layout {
    /// The mesh of `scene` at cell size `cell` [m].
    pub fn from_scene(scene: &Scene, cell: f64) -> Result<Self, CaseError> {
        let unsupported = |k: usize, why: &str| CaseError::Unsupported {
            field: format!("walls[{k}]"),
            why: why.to_string(),
        };
        // the tank: bounding box of the one-sided walls
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for w in scene.walls.iter().filter(|w| w.solid_side != SolidSide::Both) {
            for p in &w.points_m {
                for d in 0..2 {
                    lo[d] = lo[d].min(p[d]);
                    hi[d] = hi[d].max(p[d]);
                }
            }
        }
        if !lo[0].is_finite() {
            return Err(CaseError::Unsupported {
                field: "walls".into(),
                why: "a VOF case needs a tank: one-sided walls along the left, bottom and right \
                      sides of a rectangle"
                    .into(),
            });
        }
        // every one-sided segment lies on the left, bottom or right side; together they cover them
        let mut covered = [0.0f64; 3];
        for (k, w) in scene.walls.iter().enumerate() {
            if w.solid_side == SolidSide::Both {
                continue;
            }
            for s in w.points_m.windows(2) {
                let (a, b) = (s[0], s[1]);
                if (a[0] - lo[0]).abs() < EPS && (b[0] - lo[0]).abs() < EPS {
                    covered[0] += (b[1] - a[1]).abs();
                } else if (a[1] - lo[1]).abs() < EPS && (b[1] - lo[1]).abs() < EPS {
                    covered[1] += (b[0] - a[0]).abs();
                } else if (a[0] - hi[0]).abs() < EPS && (b[0] - hi[0]).abs() < EPS {
                    covered[2] += (b[1] - a[1]).abs();
                } else {
                    return Err(unsupported(
                        k,
                        &format!(
                            "segment ({}, {}) - ({}, {}) is not on the left, bottom or right side of \
                             the tank [{}, {}] x [{}, {}]; the VOF mesh is a rectangle (tilt gravity \
                             for a sloped bed)",
                            a[0], a[1], b[0], b[1], lo[0], hi[0], lo[1], hi[1]
                        ),
                    ));
                }
            }
        }
        let (width, height) = (hi[0] - lo[0], hi[1] - lo[1]);
        if covered[1] < width - EPS || covered[0] < height - EPS || covered[2] < height - EPS {
            return Err(CaseError::Unsupported {
                field: "walls".into(),
                why: format!(
                    "the one-sided walls cover {:.4} m of the left side, {:.4} m of the bed and {:.4} m \
                     of the right side of the tank ({height} m high, {width} m long); a VOF case \
                     needs all three closed",
                    covered[0], covered[1], covered[2]
                ),
            });
        }
        let top = match scene.vof.as_ref().and_then(|v| v.top_m) {
            Some(t) if t <= lo[1] + 4.0 * cell => {
                return Err(CaseError::Unsupported {
                    field: "vof.top_m".into(),
                    why: format!("{t} m leaves less than four cells above the bed at y = {} m", lo[1]),
                })
            }
            Some(t) => t,
            None => hi[1],
        };
        let mut xb = vec![lo[0], hi[0]];
        let mut yb = vec![lo[1], top];
        // plates: vertical two-sided walls
        let mut plates = Vec::new();
        for (k, w) in scene.walls.iter().enumerate() {
            if w.solid_side != SolidSide::Both {
                continue;
            }
            let x = w.points_m[0][0];
            if w.points_m.iter().any(|p| (p[0] - x).abs() > EPS) {
                return Err(unsupported(
                    k,
                    "a two-sided wall must be a vertical plate in a VOF case",
                ));
            }
            let half = 0.5 * w.thickness_m.unwrap_or(0.0);
            let y0 = w.points_m.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min) - half;
            let y1 = w.points_m.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max) + half;
            if x - half <= lo[0] + EPS || x + half >= hi[0] - EPS {
                return Err(unsupported(k, "a plate must stand inside the tank"));
            }
            xb.extend([x - half, x + half]);
            for y in [y0, y1] {
                if y > lo[1] + EPS && y < top - EPS {
                    yb.push(y);
                }
            }
            plates.push((x - half, x + half, y0, y1));
        }
        let dedup = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() < EPS);
        };
        dedup(&mut xb);
        dedup(&mut yb);
        let cells = |b: &[f64]| -> Vec<usize> {
            b.windows(2)
                .map(|w| (((w[1] - w[0]) / cell).round() as usize).max(1))
                .collect()
        };
        let (nx, ny) = (cells(&xb), cells(&yb));
        let n_bx = xb.len() - 1;
        let mut solid = vec![false; n_bx * (yb.len() - 1)];
        for bj in 0..yb.len() - 1 {
            for bi in 0..n_bx {
                let (xm, ym) = (0.5 * (xb[bi] + xb[bi + 1]), 0.5 * (yb[bj] + yb[bj + 1]));
                solid[bj * n_bx + bi] = plates
                    .iter()
                    .any(|&(x0, x1, y0, y1)| xm > x0 && xm < x1 && ym > y0 && ym < y1);
            }
        }
        Ok(Layout {
            x_breaks: xb,
            y_breaks: yb,
            nx,
            ny,
            solid,
            dz: cell,
        })
    }

    pub fn n_bx(&self) -> usize {
        self.x_breaks.len() - 1
    }

    pub fn n_by(&self) -> usize {
        self.y_breaks.len() - 1
    }

    /// Meshed blocks (bi, bj) in blockMesh order (bj outer, bi inner).
    pub fn blocks(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n_bx = self.n_bx();
        (0..self.n_by())
            .flat_map(move |bj| (0..n_bx).map(move |bi| (bi, bj)))
            .filter(move |&(bi, bj)| !self.solid[bj * n_bx + bi])
    }

    /// Cell-centre coordinates of the global tensor grid [m]: (x centres, y centres).
    pub fn centres(&self) -> (Vec<f64>, Vec<f64>) {
        let axis = |b: &[f64], n: &[usize]| -> Vec<f64> {
            b.windows(2)
                .zip(n)
                .flat_map(|(w, &n)| {
                    let d = (w[1] - w[0]) / n as f64;
                    (0..n).map(move |i| w[0] + (i as f64 + 0.5) * d)
                })
                .collect()
        };
        (axis(&self.x_breaks, &self.nx), axis(&self.y_breaks, &self.ny))
    }

    /// Global (ix, iy) of each OpenFOAM cell, in the order blockMesh numbers them: block by block,
    /// x fastest within a block.
    pub fn cell_order(&self) -> Vec<(usize, usize)> {
        let offset = |n: &[usize]| -> Vec<usize> {
            std::iter::once(0)
                .chain(n.iter().scan(0, |s, &k| {
                    *s += k;
                    Some(*s)
                }))
                .collect()
        };
        let (ox, oy) = (offset(&self.nx), offset(&self.ny));
        let mut out = Vec::new();
        for (bi, bj) in self.blocks() {
            for j in 0..self.ny[bj] {
                for i in 0..self.nx[bi] {
                    out.push((ox[bi] + i, oy[bj] + j));
                }
            }
        }
        out
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.blocks().map(|(bi, bj)| self.nx[bi] * self.ny[bj]).sum()
    }

    /// Cell edges of a global column or row index: (lower, upper) [m].
    pub fn x_edges(&self) -> Vec<f64> {
        edges(&self.x_breaks, &self.nx)
    }

    pub fn y_edges(&self) -> Vec<f64> {
        edges(&self.y_breaks, &self.ny)
    }
}

fn edges(b: &[f64], n: &[usize]) -> Vec<f64> {
    let mut e = vec![b[0]];
    for (w, &k) in b.windows(2).zip(n) {
        let d = (w[1] - w[0]) / k as f64;
        e.extend((1..=k).map(|i| if i == k { w[1] } else { w[0] + i as f64 * d }));
    }
    e
}
