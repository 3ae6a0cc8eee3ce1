//! The free surface as the 0.5 isoline of an SPH colour function, the same definition a VOF
//! solver's alpha = 0.5 isoline has, so the two compare like for like.
//!
//!   C(x) = sum_j V_j W(x - x_j),   V_j = m / rho_0,
//!
//! over fluid and wall particles (a wall counts as filled, so the fluid's contact with a wall
//! leaves no spurious contour). C is sampled on a grid of spacing dx/2 and contoured by
//! marching squares (saddles resolved by the cell-centre mean). Grid cells with a node closer
//! than dx/2 to a wall are skipped, which removes the wall-air contour above the fluid; the
//! free surface therefore stops dx/2 short of a wall.

use crate::boundary::Walls;
use crate::geometry::Vec2;
use crate::kernel::Kernel;
use crate::particles::Particles;
use std::collections::HashMap;

/// Polylines of the 0.5 isoline, each a list of points [m].
pub fn isolines(
    p: &Particles,
    kernel: &Kernel,
    walls: &Walls,
    dx: f64,
    periodic_x: Option<(f64, f64)>,
) -> Vec<Vec<Vec2>> {
    if p.n_fluid == 0 {
        return Vec::new();
    }
    let support = kernel.support();
    let mut lo = Vec2::repeat(f64::INFINITY);
    let mut hi = Vec2::repeat(f64::NEG_INFINITY);
    for q in &p.pos[..p.n_fluid] {
        lo = lo.inf(q);
        hi = hi.sup(q);
    }
    lo -= Vec2::repeat(support + dx);
    hi += Vec2::repeat(support + dx);
    if let Some((x0, x1)) = periodic_x {
        lo.x = x0;
        hi.x = x1;
    }
    let s = 0.5 * dx;
    let nx = ((hi.x - lo.x) / s).ceil() as usize + 1;
    let ny = ((hi.y - lo.y) / s).ceil() as usize + 1;
    let mut c = vec![0.0; nx * ny];
    let reach = (support / s).ceil() as i64;
    for (k, q) in p.pos.iter().enumerate() {
        let vol = p.mass[k] / p.rest_density[k];
        if q.x < lo.x - support || q.x > hi.x + support || q.y < lo.y - support || q.y > hi.y + support {
            continue;
        }
        let ci = ((q.x - lo.x) / s).round() as i64;
        let cj = ((q.y - lo.y) / s).round() as i64;
        for j in (cj - reach).max(0)..=(cj + reach).min(ny as i64 - 1) {
            for i in (ci - reach)..=(ci + reach) {
                let (ii, mut ddx) = (i, lo.x + i as f64 * s - q.x);
                let ii = if let Some((x0, x1)) = periodic_x {
                    let l = x1 - x0;
                    if ddx > 0.5 * l {
                        ddx -= l;
                    } else if ddx < -0.5 * l {
                        ddx += l;
                    }
                    ii.rem_euclid(nx as i64)
                } else if ii < 0 || ii >= nx as i64 {
                    continue;
                } else {
                    ii
                };
                let ddy = lo.y + j as f64 * s - q.y;
                let r = (ddx * ddx + ddy * ddy).sqrt();
                if r < support {
                    c[j as usize * nx + ii as usize] += vol * kernel.w(r);
                }
            }
        }
    }
    let node = |i: usize, j: usize| Vec2::new(lo.x + i as f64 * s, lo.y + j as f64 * s);
    let masked: Vec<bool> = (0..nx * ny)
        .map(|k| !walls.shapes.is_empty() && walls.min_signed_distance(node(k % nx, k / nx)) < 0.5 * dx)
        .collect();
    contour(&c, &masked, nx, ny, 0.5, node)
}

/// Elevation of the free surface at x [m]: the highest point where an isoline crosses the
/// vertical x (linear between polyline points); NaN if none does. Water-surface gauges and the
/// profile comparisons of both solvers are read so. Points are `Vec2` or `(x, y)`.
pub fn elevation_at<P: Copy + Into<[f64; 2]>>(lines: &[Vec<P>], x: f64) -> f64 {
    let mut top = f64::NAN;
    for l in lines {
        for s in l.windows(2) {
            let ([x0, y0], [x1, y1]) = (s[0].into(), s[1].into());
            if (x0 - x) * (x1 - x) > 0.0 || x0 == x1 {
                continue;
            }
            let y = y0 + (x - x0) / (x1 - x0) * (y1 - y0);
            if top.is_nan() || y > top {
                top = y;
            }
        }
    }
    top
}

/// Marching squares on a node grid: the `level` isolines of `c` (node values, x fastest, `nx` by
/// `ny`), skipping squares with a masked corner; `node(i, j)` gives a node's position, so the grid
/// may be a non-uniform tensor grid. Returns chained polylines. The VOF sampling uses it too.
pub fn contour(
    c: &[f64],
    masked: &[bool],
    nx: usize,
    ny: usize,
    level: f64,
    node: impl Fn(usize, usize) -> Vec2,
) -> Vec<Vec<Vec2>> {
    // edge ids: horizontal edge from node (i,j) to (i+1,j) is 2k, vertical from (i,j) to (i,j+1) is 2k+1
    let edge_point = |id: usize| -> Vec2 {
        let k = id / 2;
        let (i, j) = (k % nx, k / nx);
        let (a, b) = if id.is_multiple_of(2) {
            ((i, j), (i + 1, j))
        } else {
            ((i, j), (i, j + 1))
        };
        let (ca, cb) = (c[a.1 * nx + a.0], c[b.1 * nx + b.0]);
        let t = ((level - ca) / (cb - ca)).clamp(0.0, 1.0);
        node(a.0, a.1) * (1.0 - t) + node(b.0, b.1) * t
    };
    let mut segments: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let k00 = j * nx + i;
            let (k10, k01, k11) = (k00 + 1, k00 + nx, k00 + nx + 1);
            if masked[k00] || masked[k10] || masked[k01] || masked[k11] {
                continue;
            }
            let idx = (c[k00] > level) as u8
                | ((c[k10] > level) as u8) << 1
                | ((c[k11] > level) as u8) << 2
                | ((c[k01] > level) as u8) << 3;
            let bottom = 2 * k00;
            let top = 2 * k01;
            let left = 2 * k00 + 1;
            let right = 2 * k10 + 1;
            let centre_in = (c[k00] + c[k10] + c[k01] + c[k11]) * 0.25 > level;
            match idx {
                0 | 15 => {}
                1 | 14 => segments.push((left, bottom)),
                2 | 13 => segments.push((bottom, right)),
                3 | 12 => segments.push((left, right)),
                4 | 11 => segments.push((right, top)),
                6 | 9 => segments.push((bottom, top)),
                7 | 8 => segments.push((left, top)),
                5 => {
                    if centre_in {
                        segments.push((left, top));
                        segments.push((bottom, right));
                    } else {
                        segments.push((left, bottom));
                        segments.push((right, top));
                    }
                }
                10 => {
                    if centre_in {
                        segments.push((left, bottom));
                        segments.push((right, top));
                    } else {
                        segments.push((left, top));
                        segments.push((bottom, right));
                    }
                }
                _ => unreachable!(),
            }
        }
    }
    // chain segments through shared edge points
    let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
    for (k, &(a, b)) in segments.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut chain = std::collections::VecDeque::from([segments[start].0, segments[start].1]);
        for forward in [true, false] {
            loop {
                let end = if forward {
                    *chain.back().unwrap()
                } else {
                    *chain.front().unwrap()
                };
                let next = at[&end].iter().copied().find(|&k| !used[k]);
                let Some(k) = next else { break };
                used[k] = true;
                let (a, b) = segments[k];
                let other = if a == end { b } else { a };
                if forward {
                    chain.push_back(other);
                } else {
                    chain.push_front(other);
                }
            }
        }
        lines.push(chain.into_iter().map(edge_point).collect::<Vec<_>>());
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elevation_is_the_highest_crossing() {
        let v = |x: f64, y: f64| Vec2::new(x, y);
        // a sloping line and, above it, a flat one that ends at x = 1
        let lines = vec![vec![v(0.0, 0.0), v(2.0, 1.0)], vec![v(1.0, 3.0), v(0.0, 3.0)]];
        assert!((elevation_at(&lines, 0.5) - 3.0).abs() < 1e-15);
        assert!((elevation_at(&lines, 1.5) - 0.75).abs() < 1e-15);
        assert!(elevation_at(&lines, 2.5).is_nan());
    }

    #[test]
    fn contour_of_a_disc_is_one_closed_circle() {
        let n = 41;
        let node = |i: usize, j: usize| Vec2::new(i as f64 * 0.05 - 1.0, j as f64 * 0.05 - 1.0);
        let c: Vec<f64> = (0..n * n).map(|k| 1.0 - node(k % n, k / n).norm()).collect();
        let lines = contour(&c, &vec![false; n * n], n, n, 0.5, node);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert!((l[0] - l[l.len() - 1]).norm() < 1e-12, "closed");
        for q in l {
            // linear interpolation of a cone: exact radius
            assert!((q.norm() - 0.5).abs() < 2e-3, "{q:?}");
        }
    }
}
