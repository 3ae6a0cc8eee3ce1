//! Configuration of walls and boundaries: the `[[walls]]` and `[periodic]` tables, and the wall
//! velocity method of the viscous term (`numerics.viscosity.wall_velocity`).

use crate::config::{invalid, points, positive, SceneError, MAX_COORDINATE_M};
use serde::{Deserialize, Serialize};

/// Which side of a wall polyline is solid, looking along the polyline from its first point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolidSide {
    Left,
    Right,
    /// A thin plate (a gate): solid within thickness_m / 2 on both sides.
    Both,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Polyline vertices [m].
    pub points_m: Vec<[f64; 2]>,
    pub solid_side: SolidSide,
    /// Thickness of a two-sided wall [m]; required for `solid_side = "both"`.
    #[serde(default)]
    pub thickness_m: Option<f64>,
    /// Tangential condition for the viscous term.
    #[serde(default)]
    pub slip: WallSlip,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallSlip {
    /// Velocity zero at the wall line (Adami et al. 2012 extrapolation).
    #[default]
    NoSlip,
    /// No tangential stress.
    FreeSlip,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Periodic {
    /// The periodic interval in x [m].
    pub x_min_m: f64,
    pub x_max_m: f64,
}

/// The velocity a no-slip wall particle w shows the viscous term of fluid particle i.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallVelocity {
    /// Minus the Shepard mean of w's fluid neighbours (Adami et al. 2012), one value per wall
    /// particle. The default.
    #[default]
    Shepard,
    /// Per pair, v_w = -(d_w / d_i) v_i with the distances d of both particles from w's wall line
    /// (Morris, Fox & Zhu 1997): a linear extrapolation through zero on the wall, implicit in
    /// the viscous solve.
    Pair,
    /// The Shepard mean with only its tangential part mirrored and its normal part copied, plus
    /// the implicit predictor's g dt (`adami2012::viscous_velocities`): no normal viscous stress
    /// at the wall, where du_n/dn = 0. Measured (docs/validation.md, "ISPH's wall loads on a
    /// viscous bed"): a resting mud's bed carries its weight by pressure (the default's mirror
    /// carried 5 % of it as a viscous force, 13 % on the submerged gate), but the arrested mud
    /// of `dambreak_mud_arrest.toml` creeps at about 2.5 mm/s instead of stopping.
    ShepardTangential,
}

impl Wall {
    /// Checks the wall; `f` is its field path, `dx_m` the spacing [m].
    pub fn validate(&self, f: &str, dx_m: f64) -> Result<(), SceneError> {
        points(&format!("{f}.points_m"), &self.points_m, 2)?;
        for (s, pair) in self.points_m.windows(2).enumerate() {
            let len = ((pair[1][0] - pair[0][0]).powi(2) + (pair[1][1] - pair[0][1]).powi(2)).sqrt();
            if len < 1e-12 {
                return Err(invalid(
                    &format!("{f}.points_m[{}]", s + 1),
                    format!("{:?}", pair[1]),
                    "a point distinct from the previous one",
                ));
            }
        }
        match (self.solid_side, self.thickness_m) {
            (SolidSide::Both, None) => Err(invalid(
                &format!("{f}.thickness_m"),
                "missing",
                "a thickness > 0 m when solid_side = \"both\"",
            )),
            (SolidSide::Both, Some(t)) => {
                positive(&format!("{f}.thickness_m"), t)?;
                if t < dx_m {
                    return Err(invalid(
                        &format!("{f}.thickness_m"),
                        t,
                        &format!("at least dx_m = {dx_m}"),
                    ));
                }
                Ok(())
            }
            (_, Some(t)) => Err(invalid(
                &format!("{f}.thickness_m"),
                t,
                "only with solid_side = \"both\" (one-sided walls are as thick as the kernel support)",
            )),
            _ => Ok(()),
        }
    }
}

/// Checks every wall of a scene.
pub fn validate_walls(walls: &[Wall], dx_m: f64) -> Result<(), SceneError> {
    for (k, w) in walls.iter().enumerate() {
        w.validate(&format!("walls[{k}]"), dx_m)?;
    }
    Ok(())
}

impl Periodic {
    /// Checks the interval against the smoothing length `h_m` [m]: it must hold three kernel
    /// supports.
    pub fn validate(&self, h_m: f64) -> Result<(), SceneError> {
        let finite = [self.x_min_m, self.x_max_m]
            .iter()
            .all(|c| c.is_finite() && c.abs() <= MAX_COORDINATE_M);
        if !finite || self.x_max_m - self.x_min_m < 3.0 * 2.0 * h_m {
            return Err(invalid(
                "periodic.x_max_m",
                self.x_max_m,
                &format!(
                    "finite, within +-1e4 m, and at least x_min_m + 3 kernel supports = {}",
                    self.x_min_m + 6.0 * h_m
                ),
            ));
        }
        Ok(())
    }
}
