//! The VOF mesh of a scene: a 2-D multi-block structured mesh on a tensor grid of break lines.
//!
//! The scene's one-sided walls must trace a tank: a vertical left side, a bed and a vertical
//! right side. The bed is flat or a polyline with x increasing (the landslide's slope). A sloped
//! bed is a staircase: the mesh covers the tank's bounding box and the cells whose centre lies on
//! or below the bed are removed by `subsetMesh`. A cell the bed cuts in half (a 45-degree slope
//! through cell corners) thus goes to the wall, as a lattice site on a wall line goes to the wall
//! in ISPH, so both solvers' fluid bodies shrink on a slope instead of the VOF one growing by
//! half a cell per column. (A terrain-following mesh was tried first: its thin,
//! 40-degree-skewed cells at the water line set off air currents of 1e6 m/s in the first step
//! of multiphaseInterFoam.) Two-sided walls must be vertical plates (gates), on a flat bed. The
//! x break lines are the tank sides, the corners of a sloped bed and each plate's two faces, the
//! y break lines the bed, the top and each plate's lower and upper ends. Every rectangle between
//! neighbouring break lines is one blockMesh block unless a plate fills it. Each interval gets
//! round(length / cell) cells (at least one), so the mesh is a tensor grid of cell centres with
//! the plate and buried cells left out, which is what the sampling contours.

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
    /// The bed as a polyline from the left side to the right one: x [m] and y [m] of its corners.
    pub bed_x: Vec<f64>,
    pub bed_y: Vec<f64>,
    /// buried[iy * nx + ix]: the cell's centre lies on or below a sloped bed, so `subsetMesh`
    /// removes it (a staircase bed); empty on a flat bed.
    pub buried: Vec<bool>,
}

const EPS: f64 = 1e-9;

impl Layout {
    /// The mesh of `scene` at cell size `cell` [m]: the tank (its box, bed and closed sides), the
    /// open top and the plates are read and checked in that order, then the break lines, the
    /// cells per interval, the blocks the plates fill and, on a sloped bed, the buried staircase
    /// are laid out.
    pub fn from_scene(scene: &Scene, cell: f64) -> Result<Self, CaseError> {
        let (lo, hi) = tank_box(scene)?;
        let (covered, bed_segments) = tank_segments(scene, lo, hi)?;
        let (bed_x, bed_y) = chain_bed(&bed_segments, lo, hi)?;
        check_sides_closed(covered, &bed_y, lo, hi)?;
        let flat = bed_y.iter().all(|&y| (y - lo[1]).abs() < EPS);
        let top = open_top(scene, &bed_y, hi[1], cell)?;
        let plates = plates(scene, flat, lo, hi)?;
        let xb = x_breaks(flat, &bed_x, lo, hi, &plates);
        let yb = y_breaks(lo[1], top, &plates);
        let (nx, ny) = (cells_per_interval(&xb, cell), cells_per_interval(&yb, cell));
        let solid = solid_blocks(&xb, &yb, &plates);
        let mut layout = Layout {
            x_breaks: xb,
            y_breaks: yb,
            nx,
            ny,
            solid,
            dz: cell,
            bed_x,
            bed_y,
            buried: Vec::new(),
        };
        if !flat {
            layout.buried = layout.buried_cells();
        }
        Ok(layout)
    }

    /// buried[iy * nx + ix] of the tensor grid: whether the cell's centre lies on or below the
    /// bed (heights in m, compared within `EPS`), the staircase `subsetMesh` cuts out of a sloped
    /// bed. Needs the break lines, cell counts and bed of `self`.
    fn buried_cells(&self) -> Vec<bool> {
        let (xc, yc) = self.centres();
        yc.iter()
            .flat_map(|&y| xc.iter().map(move |&x| (x, y)))
            // a centre on the bed (within rounding) is buried too: see the module doc
            .map(|(x, y)| y <= self.bed_at(x) + EPS)
            .collect()
    }

    /// Height of the bed at x [m].
    pub fn bed_at(&self, x: f64) -> f64 {
        interpolate(&self.bed_x, &self.bed_y, x)
    }

    /// Whether the bed is flat (no cell is buried under it).
    pub fn flat_bed(&self) -> bool {
        self.buried.is_empty()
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

    /// Global (ix, iy) of each OpenFOAM cell, in the order blockMesh numbers them (block by block,
    /// x fastest within a block), without the buried cells: `subsetMesh` keeps the order of the
    /// cells it keeps.
    pub fn cell_order(&self) -> Vec<(usize, usize)> {
        self.block_mesh_cells()
            .filter(|&(_, kept)| kept)
            .map(|(cell, _)| cell)
            .collect()
    }

    /// Labels of the cells blockMesh makes that the case keeps (all but the buried ones), in
    /// blockMesh's numbering: the cellSet `subsetMesh` is given.
    pub fn kept_block_mesh_cells(&self) -> Vec<usize> {
        self.block_mesh_cells()
            .enumerate()
            .filter(|(_, (_, kept))| *kept)
            .map(|(label, _)| label)
            .collect()
    }

    /// Every cell blockMesh makes, in its numbering (block by block, x fastest within a
    /// block): its global (ix, iy) and whether the case keeps it (it is not buried).
    fn block_mesh_cells(&self) -> impl Iterator<Item = ((usize, usize), bool)> + '_ {
        let (ox, oy) = (offsets(&self.nx), offsets(&self.ny));
        let n_x: usize = self.nx.iter().sum();
        self.blocks().flat_map(move |(bi, bj)| {
            let (x0, y0) = (ox[bi], oy[bj]);
            (0..self.ny[bj]).flat_map(move |j| {
                (0..self.nx[bi]).map(move |i| {
                    let (ix, iy) = (x0 + i, y0 + j);
                    ((ix, iy), !self.buried.get(iy * n_x + ix).copied().unwrap_or(false))
                })
            })
        })
    }

    /// Number of cells of the case (after `subsetMesh`).
    pub fn n_cells(&self) -> usize {
        let all: usize = self.blocks().map(|(bi, bj)| self.nx[bi] * self.ny[bj]).sum();
        all - self.buried.iter().filter(|&&b| b).count()
    }

    /// Cell edges of a global column or row index: (lower, upper) [m].
    pub fn x_edges(&self) -> Vec<f64> {
        edges(&self.x_breaks, &self.nx)
    }

    pub fn y_edges(&self) -> Vec<f64> {
        edges(&self.y_breaks, &self.ny)
    }
}

/// A vertical two-sided wall (a gate) as the rectangle it fills [m]: its faces x0 < x1 and its
/// lower and upper ends y0 < y1, thickness included.
#[derive(Debug, Clone, Copy)]
struct Plate {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

/// A bed segment: its ends (x [m], y [m]) with x increasing and the index of its wall.
type BedSegment = ([f64; 2], [f64; 2], usize);

/// The refusal of `walls[k]` for the reason `why`.
fn unsupported_wall(k: usize, why: &str) -> CaseError {
    CaseError::Unsupported {
        field: format!("walls[{k}]"),
        why: why.to_string(),
    }
}

/// The tank: the bounding box of the one-sided walls' points, (lower-left, upper-right) as
/// (x, y) [m]. Refused when the scene has no one-sided wall.
fn tank_box(scene: &Scene) -> Result<([f64; 2], [f64; 2]), CaseError> {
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
    Ok((lo, hi))
}

/// Sorts every one-sided wall segment of the tank `lo`..`hi` [m] onto the left side, the right
/// side or the bed: the lengths [m] of the left and right sides the walls cover, and the bed
/// segments oriented with x increasing, ordered by their left end. A vertical segment inside the
/// tank (a step in the bed) is refused.
fn tank_segments(scene: &Scene, lo: [f64; 2], hi: [f64; 2]) -> Result<([f64; 2], Vec<BedSegment>), CaseError> {
    let mut covered = [0.0f64; 2];
    let mut bed_segments: Vec<BedSegment> = Vec::new();
    for (k, w) in scene.walls.iter().enumerate() {
        if w.solid_side == SolidSide::Both {
            continue;
        }
        for s in w.points_m.windows(2) {
            let (a, b) = (s[0], s[1]);
            if (a[0] - lo[0]).abs() < EPS && (b[0] - lo[0]).abs() < EPS {
                covered[0] += (b[1] - a[1]).abs();
            } else if (a[0] - hi[0]).abs() < EPS && (b[0] - hi[0]).abs() < EPS {
                covered[1] += (b[1] - a[1]).abs();
            } else if (a[0] - b[0]).abs() < EPS {
                return Err(unsupported_wall(
                    k,
                    &format!(
                        "segment ({}, {}) - ({}, {}) is a vertical step inside the tank [{}, {}]; \
                         the VOF bed must be a polyline with x increasing",
                        a[0], a[1], b[0], b[1], lo[0], hi[0]
                    ),
                ));
            } else if a[0] < b[0] {
                bed_segments.push((a, b, k));
            } else {
                bed_segments.push((b, a, k));
            }
        }
    }
    bed_segments.sort_by(|p, q| p.0[0].total_cmp(&q.0[0]));
    Ok((covered, bed_segments))
}

/// Chains the bed segments (ordered by x) into one polyline from the tank's left side `lo[0]` to
/// its right side `hi[0]`: the x [m] and y [m] of its corners. Refused when a segment does not
/// start where the previous one ended or the bed does not reach the right side.
fn chain_bed(bed_segments: &[BedSegment], lo: [f64; 2], hi: [f64; 2]) -> Result<(Vec<f64>, Vec<f64>), CaseError> {
    let mut bed_x = vec![lo[0]];
    let mut bed_y = Vec::new();
    for &(a, b, k) in bed_segments {
        let x_last = *bed_x.last().expect("starts with the left side");
        if (a[0] - x_last).abs() > EPS || bed_y.last().is_some_and(|&y: &f64| (y - a[1]).abs() > EPS) {
            return Err(unsupported_wall(
                k,
                &format!(
                    "segment ({}, {}) - ({}, {}) does not continue the bed from x = {x_last} m: \
                     a VOF tank has one bed from its left side to its right side and an open top",
                    a[0], a[1], b[0], b[1]
                ),
            ));
        }
        if bed_y.is_empty() {
            bed_y.push(a[1]);
        }
        bed_x.push(b[0]);
        bed_y.push(b[1]);
    }
    let width = hi[0] - lo[0];
    let bed_end = *bed_x.last().expect("one point at least");
    if bed_y.is_empty() || (bed_end - hi[0]).abs() > EPS {
        return Err(CaseError::Unsupported {
            field: "walls".into(),
            why: format!(
                "the bed of the tank covers x = {} to {bed_end} m of its {width} m length; a VOF \
                 case needs it closed from side to side",
                lo[0]
            ),
        });
    }
    Ok((bed_x, bed_y))
}

/// Checks that the one-sided walls close both sides of the tank `lo`..`hi` [m] from the bed
/// (heights `bed_y` [m] of its corners) up to the tank's top `hi[1]`, given the lengths
/// `covered` [m] of the left and right sides they cover.
fn check_sides_closed(covered: [f64; 2], bed_y: &[f64], lo: [f64; 2], hi: [f64; 2]) -> Result<(), CaseError> {
    let (left, right) = (hi[1] - bed_y[0], hi[1] - bed_y[bed_y.len() - 1]);
    if covered[0] < left - EPS || covered[1] < right - EPS {
        let height = hi[1] - lo[1];
        return Err(CaseError::Unsupported {
            field: "walls".into(),
            why: format!(
                "the one-sided walls cover {:.4} m of the left side ({left} m above the bed) and \
                 {:.4} m of the right side ({right} m above the bed) of the tank, {height} m high; \
                 a VOF case needs both closed",
                covered[0], covered[1]
            ),
        });
    }
    Ok(())
}

/// The open top of the mesh [m]: the scene's `vof.top_m`, else the top `tank_top` [m] of the
/// tank's walls. Refused when it leaves fewer than four cells of size `cell` [m] above the
/// highest bed corner (heights `bed_y` [m]).
fn open_top(scene: &Scene, bed_y: &[f64], tank_top: f64, cell: f64) -> Result<f64, CaseError> {
    let hi_bed = bed_y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match scene.vof.as_ref().and_then(|v| v.top_m) {
        Some(t) if t <= hi_bed + 4.0 * cell => Err(CaseError::Unsupported {
            field: "vof.top_m".into(),
            why: format!("{t} m leaves less than four cells above the bed at y = {hi_bed} m"),
        }),
        Some(t) => Ok(t),
        None => Ok(tank_top),
    }
}

/// The scene's two-sided walls as plates [m], in wall order. Refused unless each is a vertical
/// plate standing strictly inside the tank `lo`..`hi` [m] on a `flat` bed.
fn plates(scene: &Scene, flat: bool, lo: [f64; 2], hi: [f64; 2]) -> Result<Vec<Plate>, CaseError> {
    let mut plates = Vec::new();
    for (k, w) in scene.walls.iter().enumerate() {
        if w.solid_side != SolidSide::Both {
            continue;
        }
        if !flat {
            return Err(unsupported_wall(k, "a plate needs a flat bed in a VOF case"));
        }
        let x = w.points_m[0][0];
        if w.points_m.iter().any(|p| (p[0] - x).abs() > EPS) {
            return Err(unsupported_wall(
                k,
                "a two-sided wall must be a vertical plate in a VOF case",
            ));
        }
        let half = 0.5 * w.thickness_m.unwrap_or(0.0);
        let y0 = w.points_m.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min) - half;
        let y1 = w.points_m.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max) + half;
        if x - half <= lo[0] + EPS || x + half >= hi[0] - EPS {
            return Err(unsupported_wall(k, "a plate must stand inside the tank"));
        }
        plates.push(Plate {
            x0: x - half,
            x1: x + half,
            y0,
            y1,
        });
    }
    Ok(plates)
}

/// The x break lines [m], increasing: the tank's sides `lo[0]` and `hi[0]`, the bed's corners
/// `bed_x` [m] unless the bed is `flat` (its mesh stays the one of a plain rectangle), and both
/// faces of every plate.
fn x_breaks(flat: bool, bed_x: &[f64], lo: [f64; 2], hi: [f64; 2], plates: &[Plate]) -> Vec<f64> {
    let mut xb = if flat { vec![lo[0], hi[0]] } else { bed_x.to_vec() };
    for p in plates {
        xb.extend([p.x0, p.x1]);
    }
    sorted_breaks(xb)
}

/// The y break lines [m], increasing: the bed `bottom` [m], the open `top` [m] and each plate's
/// lower and upper end that lies strictly between them.
fn y_breaks(bottom: f64, top: f64, plates: &[Plate]) -> Vec<f64> {
    let mut yb = vec![bottom, top];
    for p in plates {
        for y in [p.y0, p.y1] {
            if y > bottom + EPS && y < top - EPS {
                yb.push(y);
            }
        }
    }
    sorted_breaks(yb)
}

/// Break lines `v` [m] sorted, with lines closer than `EPS` merged into the first.
fn sorted_breaks(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < EPS);
    v
}

/// Cells in each interval between neighbouring break lines `b` [m]: round(length / `cell` [m]),
/// at least one.
fn cells_per_interval(b: &[f64], cell: f64) -> Vec<usize> {
    b.windows(2)
        .map(|w| (((w[1] - w[0]) / cell).round() as usize).max(1))
        .collect()
}

/// solid[bj * n_bx + bi] for the blocks between the break lines `xb`, `yb` [m]: whether block
/// (bi, bj) lies inside a plate (its centre strictly inside the plate's rectangle), so it is not
/// meshed.
fn solid_blocks(xb: &[f64], yb: &[f64], plates: &[Plate]) -> Vec<bool> {
    let n_bx = xb.len() - 1;
    let mut solid = vec![false; n_bx * (yb.len() - 1)];
    for bj in 0..yb.len() - 1 {
        for bi in 0..n_bx {
            let (xm, ym) = (0.5 * (xb[bi] + xb[bi + 1]), 0.5 * (yb[bj] + yb[bj + 1]));
            solid[bj * n_bx + bi] = plates.iter().any(|p| xm > p.x0 && xm < p.x1 && ym > p.y0 && ym < p.y1);
        }
    }
    solid
}

fn edges(b: &[f64], n: &[usize]) -> Vec<f64> {
    let mut e = vec![b[0]];
    for (w, &k) in b.windows(2).zip(n) {
        let d = (w[1] - w[0]) / k as f64;
        e.extend((1..=k).map(|i| if i == k { w[1] } else { w[0] + i as f64 * d }));
    }
    e
}

/// Index of the first cell of each interval.
fn offsets(n: &[usize]) -> Vec<usize> {
    std::iter::once(0)
        .chain(n.iter().scan(0, |s, &k| {
            *s += k;
            Some(*s)
        }))
        .collect()
}

/// Piecewise-linear interpolation of (xs, ys) at x, held constant beyond the ends.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    match xs.iter().position(|&xi| xi > x) {
        None => ys[ys.len() - 1],
        Some(0) => ys[0],
        Some(k) => ys[k - 1] + (x - xs[k - 1]) / (xs[k] - xs[k - 1]) * (ys[k] - ys[k - 1]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(walls: &str) -> Scene {
        Scene::from_toml_str(&format!(
            r#"
name = "tank"
[numerics]
dx_m = 0.01
t_end_s = 0.1
time_step = {{ mode = "fixed", dt_s = 0.001 }}
[fluid]
density_kg_m3 = 1000.0
rheology = {{ model = "inviscid" }}
regions = [{{ shape = "rectangle", x_min_m = 0.5, x_max_m = 0.9, y_min_m = 0.1, y_max_m = 0.3 }}]
[[walls]]
points_m = {walls}
solid_side = "right"
[output]
times_s = [0.05]
"#
        ))
        .unwrap()
    }

    #[test]
    fn a_sloped_bed_buries_the_cells_below_it() {
        // a 45-degree slope from (0, 0.4) to (0.4, 0), then flat to x = 1; cells of 0.1 m
        let l = Layout::from_scene(
            &scene("[[0.0, 0.6], [0.0, 0.4], [0.4, 0.0], [1.0, 0.0], [1.0, 0.6]]"),
            0.1,
        )
        .unwrap();
        assert!(!l.flat_bed());
        assert_eq!(l.x_breaks, [0.0, 0.4, 1.0]);
        assert_eq!(l.y_breaks, [0.0, 0.6]);
        // column k (centre 0.05 + 0.1 k) under the slope has the bed at 0.35 - 0.1 k: its rows
        // with centres on or below that are buried, 4 - k of them for k < 4
        let buried = l.buried.iter().filter(|&&b| b).count();
        assert_eq!(buried, 4 + 3 + 2 + 1);
        assert_eq!(l.n_cells(), 60 - 10);
        assert_eq!(l.cell_order().len(), l.n_cells());
        assert_eq!(l.kept_block_mesh_cells().len(), l.n_cells());
        let (xc, yc) = l.centres();
        assert!(l.cell_order().iter().all(|&(i, j)| yc[j] > l.bed_at(xc[i])));
        // a bed through the cell centres buries them: column 0 loses its row at y = 0.35
        assert!(!l.cell_order().contains(&(0, 3)) && l.cell_order().contains(&(0, 4)));
        assert!((l.bed_at(0.2) - 0.2).abs() < 1e-12 && l.bed_at(0.7) == 0.0);
    }

    #[test]
    fn a_flat_bed_keeps_the_rectangle() {
        let l = Layout::from_scene(
            &scene("[[0.0, 0.6], [0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.6]]"),
            0.1,
        )
        .unwrap();
        assert!(l.flat_bed());
        // the corner at x = 0.5 of a flat bed is no break line
        assert_eq!(l.x_breaks, [0.0, 1.0]);
        assert_eq!(l.n_cells(), 60);
    }

    #[test]
    fn a_broken_bed_is_refused_naming_the_wall() {
        for (walls, why) in [
            (
                "[[0.0, 0.6], [0.0, 0.0], [0.5, 0.0], [0.5, 0.1], [1.0, 0.1], [1.0, 0.6]]",
                "vertical step",
            ),
            (
                "[[0.0, 0.6], [0.0, 0.0], [1.0, 0.0], [1.0, 0.6], [0.0, 0.6]]",
                "does not continue the bed",
            ),
        ] {
            let e = Layout::from_scene(&scene(walls), 0.1).unwrap_err().to_string();
            assert!(e.contains("walls[0]") && e.contains(why), "{e}");
        }
    }
}
