//! Plane geometry of walls and regions: polylines, signed distances, crossings, polygons.

use nalgebra::Vector2;

pub type Vec2 = Vector2<f64>;

/// A wall polyline with the side that is solid.
#[derive(Debug, Clone)]
pub struct Polyline {
    pub points: Vec<Vec2>,
}

/// Closest point of segment [a, b] to p, with its parameter t in [0, 1].
#[inline]
pub fn closest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> (Vec2, f64) {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (a + ab * t, t)
}

#[inline]
fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

impl Polyline {
    pub fn new(points: Vec<Vec2>) -> Self {
        Self { points }
    }

    pub fn segments(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        self.points.windows(2).map(|w| (w[0], w[1]))
    }

    /// Distance from p to the polyline and the side p lies on: +1 left, -1 right of the
    /// direction of travel. At a vertex the side is taken from the angle-weighted pseudo-normal
    /// (the mean of the two segment normals), which is exact for convex and concave corners alike.
    pub fn signed_side_distance(&self, p: Vec2) -> (f64, f64) {
        let mut best = (f64::INFINITY, 1.0);
        let n = self.points.len();
        for (k, (a, b)) in self.segments().enumerate() {
            let (c, t) = closest_on_segment(p, a, b);
            let d = (p - c).norm();
            if d < best.0 - 1e-14 {
                let ab = b - a;
                let left_normal = Vec2::new(-ab.y, ab.x).normalize();
                // a closed polyline (last point = first) has a corner at its first vertex too
                let closed = n > 3 && (self.points[0] - self.points[n - 1]).norm() < 1e-12;
                let prev_pt = if k > 0 {
                    Some(self.points[k - 1])
                } else if closed {
                    Some(self.points[n - 2])
                } else {
                    None
                };
                let next_pt = if k + 2 < n {
                    Some(self.points[k + 2])
                } else if closed {
                    Some(self.points[1])
                } else {
                    None
                };
                let normal = if let (true, Some(pp)) = (t <= 0.0, prev_pt) {
                    let prev = a - pp;
                    (left_normal + Vec2::new(-prev.y, prev.x).normalize()).normalize()
                } else if let (true, Some(np)) = (t >= 1.0, next_pt) {
                    let next = np - b;
                    (left_normal + Vec2::new(-next.y, next.x).normalize()).normalize()
                } else {
                    left_normal
                };
                let s = (p - c).dot(&normal);
                best = (d, if s >= 0.0 { 1.0 } else { -1.0 });
            }
        }
        best
    }

    /// Distance from p to the polyline [m].
    pub fn distance(&self, p: Vec2) -> f64 {
        self.segments()
            .map(|(a, b)| (p - closest_on_segment(p, a, b).0).norm())
            .fold(f64::INFINITY, f64::min)
    }
}

/// Parameter s in [0, 1] along p0->p1 where it crosses segment [a, b], if it does.
pub fn segment_crossing(p0: Vec2, p1: Vec2, a: Vec2, b: Vec2) -> Option<f64> {
    let r = p1 - p0;
    let s = b - a;
    let denom = cross(r, s);
    if denom.abs() < 1e-300 {
        return None;
    }
    let q = a - p0;
    let t = cross(q, s) / denom;
    let u = cross(q, r) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
        Some(t)
    } else {
        None
    }
}

/// Even-odd point-in-polygon test.
pub fn point_in_polygon(p: Vec2, poly: &[Vec2]) -> bool {
    let mut inside = false;
    let n = poly.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_and_crossings_of_a_tank() {
        // tank walls travelled down-right-up: the solid is on the right
        let tank = Polyline::new(vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
        ]);
        assert_eq!(tank.signed_side_distance(Vec2::new(0.5, 0.5)).1, 1.0);
        assert_eq!(tank.signed_side_distance(Vec2::new(0.5, -0.1)).1, -1.0);
        // the outside corner region is solid too
        let (d, s) = tank.signed_side_distance(Vec2::new(-0.1, -0.1));
        assert!((d - 0.1 * 2f64.sqrt()).abs() < 1e-12 && s == -1.0);
        let (d, s) = tank.signed_side_distance(Vec2::new(0.05, 0.05));
        assert!((d - 0.05).abs() < 1e-12 && s == 1.0);
        let t = segment_crossing(
            Vec2::new(0.5, 0.1),
            Vec2::new(0.5, -0.1),
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
        );
        assert!((t.unwrap() - 0.5).abs() < 1e-12);
        assert!(point_in_polygon(
            Vec2::new(0.2, 0.2),
            &[Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)]
        ));
        assert!(!point_in_polygon(
            Vec2::new(0.8, 0.8),
            &[Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)]
        ));
    }
}
