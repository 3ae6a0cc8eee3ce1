//! Regions of the plane that hold the initial fluid of a material: rectangles and polygons.

use crate::config::{invalid, points, SceneError, MAX_COORDINATE_M};
use crate::geometry::{point_in_polygon, Vec2};
use serde::{Deserialize, Serialize};

/// A region of the plane, for the initial fluid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    Rectangle {
        x_min_m: f64,
        x_max_m: f64,
        y_min_m: f64,
        y_max_m: f64,
    },
    /// A simple polygon, vertices in order [m].
    Polygon { points_m: Vec<[f64; 2]> },
}

impl Region {
    /// Whether p lies strictly inside the region (a point on a rectangle's edge does not).
    pub fn contains(&self, p: Vec2) -> bool {
        match self {
            Region::Rectangle {
                x_min_m,
                x_max_m,
                y_min_m,
                y_max_m,
            } => p.x > *x_min_m && p.x < *x_max_m && p.y > *y_min_m && p.y < *y_max_m,
            Region::Polygon { points_m } => {
                let poly: Vec<_> = points_m.iter().map(|q| Vec2::new(q[0], q[1])).collect();
                point_in_polygon(p, &poly)
            }
        }
    }

    /// Lower-left and upper-right corners of the bounding box [m].
    pub fn bbox(&self) -> (Vec2, Vec2) {
        match self {
            Region::Rectangle {
                x_min_m,
                x_max_m,
                y_min_m,
                y_max_m,
            } => (Vec2::new(*x_min_m, *y_min_m), Vec2::new(*x_max_m, *y_max_m)),
            Region::Polygon { points_m } => {
                let mut lo = Vec2::repeat(f64::INFINITY);
                let mut hi = Vec2::repeat(f64::NEG_INFINITY);
                for p in points_m {
                    lo = lo.inf(&Vec2::new(p[0], p[1]));
                    hi = hi.sup(&Vec2::new(p[0], p[1]));
                }
                (lo, hi)
            }
        }
    }

    /// Checks the region; `f` is its field path, `dx_m` the spacing [m] (a rectangle must hold
    /// at least one particle row and column).
    pub fn validate(&self, f: &str, dx_m: f64) -> Result<(), SceneError> {
        match self {
            Region::Rectangle {
                x_min_m,
                x_max_m,
                y_min_m,
                y_max_m,
            } => {
                for (name, v) in [
                    ("x_min_m", x_min_m),
                    ("x_max_m", x_max_m),
                    ("y_min_m", y_min_m),
                    ("y_max_m", y_max_m),
                ] {
                    if !(v.is_finite() && v.abs() <= MAX_COORDINATE_M) {
                        return Err(invalid(
                            &format!("{f}.{name}"),
                            v,
                            &format!("a finite coordinate within +-{MAX_COORDINATE_M:e} m"),
                        ));
                    }
                }
                if x_max_m - x_min_m < dx_m {
                    return Err(invalid(
                        &format!("{f}.x_max_m"),
                        x_max_m,
                        &format!("at least x_min_m + dx_m = {}", x_min_m + dx_m),
                    ));
                }
                if y_max_m - y_min_m < dx_m {
                    return Err(invalid(
                        &format!("{f}.y_max_m"),
                        y_max_m,
                        &format!("at least y_min_m + dx_m = {}", y_min_m + dx_m),
                    ));
                }
                Ok(())
            }
            Region::Polygon { points_m } => points(&format!("{f}.points_m"), points_m, 3),
        }
    }
}
