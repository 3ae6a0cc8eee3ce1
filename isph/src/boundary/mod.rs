//! Solid walls and the boundary conditions they impose. This module owns all wall state and
//! every wall method; the stages of a step call it and nothing else knows how walls work.
//!
//! - `config`: the `[[walls]]` and `[periodic]` tables and the wall-velocity choice, with their
//!   checks;
//! - `walls`: walls as polylines, wall particles on the fluid lattice, and the guarantee that no
//!   fluid particle crosses a wall;
//! - `adami2012`: the pressure extrapolation and the mirrored velocity of Adami, Hu & Adams
//!   (2012);
//! - `morris1997`: the pair mirror of Morris, Fox & Zhu (1997) for the viscous term;
//! - `wall_function`: the log-law wall stress (Launder & Spalding 1974) and a narrow channel's
//!   side walls (`[wall_function]`);
//! - here: `WallState` (normals, depths, slip and dry flags of every wall particle), the
//!   velocities a wall shows the viscous term (`viscous_wall_velocities`), `keep_inside` and the
//!   rest density of walls in multi-phase scenes.
//!
//! A new wall method is a new file here named after its source, a variant of its choice in
//! `config` (with the range of its parameters), and an arm in the function below that
//! dispatches on that choice.

pub mod adami2012;
pub mod config;
pub mod morris1997;
pub mod wall_function;
pub mod walls;

pub use config::{Periodic, SolidSide, Wall, WallSlip, WallVelocity};
pub use walls::{WallShape, Walls};

use crate::geometry::Vec2;
use crate::neighbours::{Neighbours, PeriodicX};
use crate::particles::Particles;
use rayon::prelude::*;

/// What every wall particle carries besides its position; entry k is particle `n_fluid + k`.
#[derive(Debug, Clone, Default)]
pub struct WallState {
    /// Whether the particle's wall is free-slip.
    pub free_slip: Vec<bool>,
    /// Unit normal of the particle's wall, from the solid into the fluid.
    pub normal: Vec<Vec2>,
    /// Depth of the particle behind its wall's fluid face [m].
    pub depth_m: Vec<f64>,
    /// Above the free surface at the last projection, so held at P = 0 (see
    /// `adami2012::WallPressure`).
    pub dry: Vec<bool>,
}

impl WallState {
    /// The state of the wall particles of `p` at rest, none dry.
    pub fn new(walls: &Walls, p: &Particles) -> Self {
        let mut depth_m = Vec::with_capacity(p.n_wall());
        let (free_slip, normal) = (p.n_fluid..p.len())
            .map(|w| {
                let (shape, normal, depth) = walls.owner_normal_depth(p.pos[w]);
                depth_m.push(depth);
                (walls.shapes[shape].slip == WallSlip::FreeSlip, normal)
            })
            .unzip();
        Self {
            free_slip,
            normal,
            depth_m,
            dry: vec![false; p.n_wall()],
        }
    }
}

/// The velocities the viscous term sees with wall method `method`: every particle's (the
/// fluid's own, walls by the Adami et al. mirror; under `ShepardTangential` its normal part
/// copied with the predictor's increment `body_dv` [m/s]), and the per-pair ratios of the
/// Morris et al. pair mirror (empty for the others, NaN for pairs it does not touch).
pub fn viscous_wall_velocities(
    method: WallVelocity,
    p: &Particles,
    nb: &Neighbours,
    state: &WallState,
    min_wall_distance_m: f64,
    body_dv: Vec2,
) -> (Vec<Vec2>, Vec<f64>) {
    let copy_normal = (method == WallVelocity::ShepardTangential).then_some((state.normal.as_slice(), body_dv));
    let v = adami2012::viscous_velocities(p, nb, &state.free_slip, copy_normal);
    let ratios = match method {
        WallVelocity::Pair => morris1997::pair_mirror_ratios(p, nb, state, min_wall_distance_m),
        WallVelocity::Shepard | WallVelocity::ShepardTangential => Vec::new(),
    };
    (v, ratios)
}

/// Keeps the fluid particles moving from `old` to `r` inside the walls (`Walls::keep_out`, which
/// also removes velocity into a wall) and wraps them into the periodic interval. Returns the
/// number of particles a wall had to correct.
pub fn keep_inside(walls: &Walls, periodic: Option<PeriodicX>, old: &[Vec2], r: &mut [Vec2], v: &mut [Vec2]) -> usize {
    r.par_iter_mut()
        .zip(v.par_iter_mut())
        .enumerate()
        .map(|(i, (r, v))| {
            let hit = !walls.shapes.is_empty() && walls.keep_out(old[i], r, v);
            if let Some(p) = periodic {
                r.x = p.wrap(r.x);
            }
            hit as usize
        })
        .sum()
}

/// Multi-phase scenes: every wall particle takes the Shepard mean of its fluid neighbours' rest
/// density (and the matching mass), keeping the last value where it has none, so that a heavy
/// phase on a wall sees a wall of its own density.
pub fn update_wall_rest_density(p: &mut Particles, nb: &Neighbours, dx: f64) {
    let nf = p.n_fluid;
    let (fluid, wall) = p.rest_density.split_at_mut(nf);
    wall.iter_mut().enumerate().for_each(|(k, rw)| {
        let (mut s, mut ws) = (0.0, 0.0);
        for q in nb.range(nf + k) {
            let j = nb.j[q] as usize;
            if j < nf {
                s += fluid[j] * nb.w[q];
                ws += nb.w[q];
            }
        }
        if ws > 0.0 {
            *rw = s / ws;
        }
    });
    for w in nf..p.len() {
        let r = p.rest_density[w];
        p.mass[w] = r * dx * dx;
        p.density[w] = r;
        p.kernel_density[w] = r;
    }
}
