//! Walls as geometry: polylines with a solid side, the wall particles on the fluid lattice, and
//! the guarantee that no fluid particle crosses a wall.
//!
//! Wall particles fill a band of the solid as thick as the kernel support, on the same square
//! lattice as the fluid, so that a fluid particle next to a wall sees a full kernel support.
//! What they carry (pressure, velocity) is the business of the wall methods (`adami2012`,
//! `morris1997`).

use super::config::{SolidSide, Wall, WallSlip};
use crate::geometry::{segment_crossing, Polyline, Vec2};

/// One wall of the scene, ready for geometry queries.
#[derive(Debug, Clone)]
pub struct WallShape {
    pub line: Polyline,
    pub side: SolidSide,
    /// Half the thickness of a two-sided wall [m]; 0 for one-sided walls.
    pub half_thickness: f64,
    pub slip: WallSlip,
    lo: Vec2,
    hi: Vec2,
}

/// All walls of a scene.
#[derive(Debug, Clone)]
pub struct Walls {
    pub shapes: Vec<WallShape>,
    /// Thickness of one-sided walls [m]: whole layers covering the kernel support.
    pub band: f64,
    /// Fluid particles keep at least this distance from a wall line [m].
    pub clearance: f64,
    dx: f64,
}

impl Walls {
    /// The walls of a scene at spacing `dx` [m] with smoothing length `h` [m].
    pub fn new(walls: &[Wall], dx: f64, h: f64) -> Self {
        let support = 2.0 * h;
        let layers = (support / dx - 1e-9).ceil();
        let band = layers * dx;
        let shapes = walls
            .iter()
            .map(|w| {
                let line = Polyline::new(w.points_m.iter().map(|p| Vec2::new(p[0], p[1])).collect());
                let mut lo = Vec2::repeat(f64::INFINITY);
                let mut hi = Vec2::repeat(f64::NEG_INFINITY);
                for p in &line.points {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                WallShape {
                    line,
                    side: w.solid_side,
                    half_thickness: w.thickness_m.unwrap_or(0.0) / 2.0,
                    slip: w.slip,
                    lo,
                    hi,
                }
            })
            .collect();
        Self {
            shapes,
            band,
            clearance: 0.5 * dx,
            dx,
        }
    }

    /// Signed distance from the solid of one wall: positive in the fluid, negative in the solid.
    fn signed_distance(w: &WallShape, p: Vec2) -> f64 {
        let (d, side) = w.line.signed_side_distance(p);
        match w.side {
            SolidSide::Left => -side * d,
            SolidSide::Right => side * d,
            SolidSide::Both => d - w.half_thickness,
        }
    }

    /// The wall a wall particle at `q` belongs to (the closest line), its unit normal there,
    /// pointing from the solid into the fluid, and the particle's depth behind the wall's
    /// fluid face [m].
    pub fn owner_normal_depth(&self, q: Vec2) -> (usize, Vec2, f64) {
        let mut best = (f64::INFINITY, 0usize, Vec2::zeros(), Vec2::zeros());
        for (k, w) in self.shapes.iter().enumerate() {
            for (a, b) in w.line.segments() {
                let (c, _) = crate::geometry::closest_on_segment(q, a, b);
                let d = (q - c).norm();
                if d < best.0 - 1e-12 {
                    let t = (b - a).normalize();
                    best = (d, k, c, Vec2::new(-t.y, t.x));
                }
            }
        }
        let (d, k, c, left) = best;
        let w = &self.shapes[k];
        let n = match w.side {
            SolidSide::Both if d > 0.0 => (q - c) / d,
            SolidSide::Both => left,
            _ if d > 0.0 => (c - q) / d,
            SolidSide::Right => left,
            SolidSide::Left => -left,
        };
        let depth = match w.side {
            SolidSide::Both => (w.half_thickness - d).max(0.0),
            _ => d,
        };
        (k, n, depth)
    }

    /// Smallest signed distance to any wall's solid [m]: negative inside a wall.
    pub fn min_signed_distance(&self, p: Vec2) -> f64 {
        self.shapes
            .iter()
            .map(|w| Self::signed_distance(w, p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether a site may hold a fluid particle: on the fluid side of every wall and at least
    /// `clearance` [m] from it (`self.clearance`, dx/2, for the square lattice).
    pub fn admits_fluid(&self, p: Vec2, clearance: f64) -> bool {
        self.shapes
            .iter()
            .all(|w| Self::signed_distance(w, p) >= clearance * (1.0 - 1e-6))
    }

    /// Wall particles in layers parallel to each wall segment (`placement::Placement::
    /// Conforming`), so that every wall's face is where its line says at any dx: along a
    /// segment of length L, round(L / dx) particles a row (spacing L / round(L / dx)); one-sided
    /// walls in rows at depths (k + 1/2) dx behind the line, to the band; a two-sided wall as
    /// the rectangle its line and thickness span (the segment lengthened by half the thickness
    /// at each end, round(T / dx) columns across). Rows run on past a segment's ends by the band
    /// to fill the corners; where two walls' or segments' particles fall within dx/2 of each
    /// other, the first (in scene order) stays, and a particle outside its wall's solid band
    /// is dropped.
    pub fn layered_particles(&self) -> Vec<Vec2> {
        let dx = self.dx;
        let layers = (self.band / dx).round() as i64;
        let mut out: Vec<Vec2> = Vec::new();
        let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
        let cell = |p: Vec2| ((p.x / dx).floor() as i64, (p.y / dx).floor() as i64);
        for w in &self.shapes {
            for (a, b) in w.line.segments() {
                let len = (b - a).norm();
                if len == 0.0 {
                    continue;
                }
                let t = (b - a) / len;
                let left = Vec2::new(-t.y, t.x);
                let mut rows: Vec<Vec2> = Vec::new();
                if w.side == SolidSide::Both {
                    let th = 2.0 * w.half_thickness;
                    let (start, span) = (a - t * w.half_thickness, len + th);
                    let n_along = (span / dx).round().max(1.0) as i64;
                    let n_across = (th / dx).round().max(1.0) as i64;
                    let (s, c) = (span / n_along as f64, th / n_across as f64);
                    for k in 0..n_across {
                        for j in 0..n_along {
                            rows.push(
                                start + t * ((j as f64 + 0.5) * s) + left * (-w.half_thickness + (k as f64 + 0.5) * c),
                            );
                        }
                    }
                } else {
                    // the solid's side, judged at the segment's middle
                    let mid = (a + b) * 0.5;
                    let into = if Self::signed_distance(w, mid + left * (0.25 * dx)) < 0.0 {
                        left
                    } else {
                        -left
                    };
                    let n_along = (len / dx).round().max(1.0) as i64;
                    let s = len / n_along as f64;
                    let ext = (self.band / s).ceil() as i64;
                    for k in 0..layers {
                        for j in -ext..n_along + ext {
                            rows.push(a + t * ((j as f64 + 0.5) * s) + into * ((k as f64 + 0.5) * dx));
                        }
                    }
                }
                for p in rows {
                    let d = Self::signed_distance(w, p);
                    let in_band = match w.side {
                        SolidSide::Both => d < 0.0,
                        _ => d < 0.0 && d > -self.band,
                    };
                    if !in_band {
                        continue;
                    }
                    let (ci, cj) = cell(p);
                    let taken = (-1..=1).any(|di| {
                        (-1..=1).any(|dj| {
                            grid.get(&(ci + di, cj + dj))
                                .is_some_and(|v| v.iter().any(|&q| (out[q] - p).norm() < 0.5 * dx))
                        })
                    });
                    if !taken {
                        grid.entry((ci, cj)).or_default().push(out.len());
                        out.push(p);
                    }
                }
            }
        }
        out
    }

    /// Lattice sites inside the solid band of any wall (within [x_min, x_max) when periodic).
    pub fn lattice_particles(&self, origin: Vec2, dx: f64, periodic_x: Option<(f64, f64)>) -> Vec<Vec2> {
        let mut out = Vec::new();
        if self.shapes.is_empty() {
            return out;
        }
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        for w in &self.shapes {
            lo = lo.inf(&w.lo);
            hi = hi.sup(&w.hi);
        }
        let pad = self.band + self.shapes.iter().map(|w| w.half_thickness).fold(0.0, f64::max);
        lo -= Vec2::repeat(pad);
        hi += Vec2::repeat(pad);
        let i0 = ((lo.x - origin.x) / dx).floor() as i64 - 1;
        let i1 = ((hi.x - origin.x) / dx).ceil() as i64;
        let j0 = ((lo.y - origin.y) / dx).floor() as i64 - 1;
        let j1 = ((hi.y - origin.y) / dx).ceil() as i64;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let p = origin + Vec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                let solid = self.shapes.iter().any(|w| {
                    let s = Self::signed_distance(w, p);
                    match w.side {
                        SolidSide::Both => s < 0.0,
                        _ => s < 0.0 && s > -self.band,
                    }
                });
                let inside_period = periodic_x.is_none_or(|(x0, x1)| p.x >= x0 && p.x < x1);
                if solid && inside_period {
                    out.push(p);
                }
            }
        }
        out
    }

    /// Moves a fluid particle that crossed a wall, or came closer to it than a quarter spacing,
    /// back to that distance on the side it came from, and removes its velocity into the wall.
    /// Returns whether it had to.
    pub fn keep_out(&self, old: Vec2, new: &mut Vec2, vel: &mut Vec2) -> bool {
        let min_gap = 0.25 * self.dx;
        let mut touched = false;
        for w in &self.shapes {
            let reach = w.half_thickness + min_gap;
            let (blo, bhi) = (w.lo - Vec2::repeat(reach), w.hi + Vec2::repeat(reach));
            if new.x < blo.x && old.x < blo.x
                || new.x > bhi.x && old.x > bhi.x
                || new.y < blo.y && old.y < blo.y
                || new.y > bhi.y && old.y > bhi.y
            {
                continue;
            }
            let crossed = w.half_thickness == 0.0
                && w.line
                    .segments()
                    .any(|(a, b)| segment_crossing(old, *new, a, b).is_some());
            let s = Self::signed_distance(w, *new);
            if !crossed && s >= min_gap {
                continue;
            }
            // push out along the normal of the closest segment, towards the side of `old`
            let mut best = (f64::INFINITY, Vec2::zeros(), Vec2::zeros());
            for (a, b) in w.line.segments() {
                let (c, _) = crate::geometry::closest_on_segment(*new, a, b);
                let d = (*new - c).norm();
                if d < best.0 {
                    let t = (b - a).normalize();
                    best = (d, c, Vec2::new(-t.y, t.x));
                }
            }
            let (_, c, mut n) = best;
            // choose the normal pointing to the fluid side, judged from the old position
            let old_side = (old - c).dot(&n);
            if old_side < 0.0
                || (old_side == 0.0 && Self::signed_distance(w, c + n * 1e-9) < Self::signed_distance(w, c - n * 1e-9))
            {
                n = -n;
            }
            let along = *new - c - n * (*new - c).dot(&n);
            *new = c + along + n * reach;
            let vn = vel.dot(&n);
            if vn < 0.0 {
                *vel -= n * vn;
            }
            touched = true;
        }
        touched
    }
}
