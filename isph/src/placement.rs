//! The initial particles of a scene, in one of two ways ([`Placement`]):
//!
//! - `lattice` (the default): fluid on one square lattice of spacing dx filling each
//!   material's regions, wall particles on the same lattice inside the walls. Every length of
//!   the scene is rounded to that lattice, by up to dx/2, with a sign that changes from one
//!   spacing to the next (docs/convergence.md: a 31 mm gate opening is 30.0 / 29.4 / 30.8 /
//!   30.0 mm at 6 / 4.2 / 2.8 / 2.0 mm).
//! - `conforming`: walls in layers parallel to their lines, the first a half spacing inside the
//!   solid (`Walls::layered_particles`), and each rectangle region its own lattice spanning it
//!   exactly, with as many particles as its area holds at dx^2 each. The kernel density here is
//!   a number density (`pressure::kernel_density`), so a region's particle count, not its
//!   lattice, sets its volume at rest: ny rows of nx columns at spacings (W / nx, H / ny) with
//!   nx ny dx^2 = W H (to one column) keep both the region's edges and its volume.

use crate::boundary::Walls;
use crate::config::{invalid, SceneError};
use crate::geometry::Vec2;
use crate::material::Material;
use crate::particles::Particles;
use crate::region::Region;
use serde::{Deserialize, Serialize};

/// How the initial particles represent the scene's geometry (`numerics.placement`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// One square lattice for fluid and walls, anchored at the first region's corner.
    #[default]
    Lattice,
    /// Walls in layers from their lines, each rectangle region a lattice of its own.
    Conforming,
}

impl Placement {
    /// `conforming` needs rectangle regions that do not overlap (each is filled on its own) and
    /// no periodic direction (its walls' spacing would have to match the period).
    pub fn validate(self, materials: &[Material], periodic: bool) -> Result<(), SceneError> {
        if self != Placement::Conforming {
            return Ok(());
        }
        if periodic {
            return Err(invalid(
                "numerics.placement",
                "\"conforming\"",
                "\"lattice\" in a periodic scene (the conforming wall layers do not follow a period)",
            ));
        }
        let rects: Vec<(String, (Vec2, Vec2))> = materials
            .iter()
            .enumerate()
            .flat_map(|(m, mat)| {
                mat.regions.iter().enumerate().map(move |(k, r)| {
                    let field = if m == 0 {
                        format!("fluid.regions[{k}]")
                    } else {
                        format!("phases[{}].regions[{k}]", m - 1)
                    };
                    (field, r)
                })
            })
            .map(|(field, r)| match r {
                Region::Rectangle { .. } => Ok((field, r.bbox())),
                Region::Polygon { .. } => Err(invalid(
                    &field,
                    "a polygon",
                    "a rectangle under numerics.placement = \"conforming\" (or placement \"lattice\")",
                )),
            })
            .collect::<Result<_, _>>()?;
        for (a, (field, (lo, hi))) in rects.iter().enumerate() {
            for (other, (lo2, hi2)) in &rects[a + 1..] {
                let overlap = (hi.x.min(hi2.x) - lo.x.max(lo2.x)).min(hi.y.min(hi2.y) - lo.y.max(lo2.y));
                if overlap > 1e-12 {
                    return Err(invalid(
                        field,
                        format!("a rectangle overlapping {other}"),
                        "rectangles that do not overlap under numerics.placement = \"conforming\"",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The initial fluid and wall particles of a scene (`Scene::initial_particles`): its materials
/// (fluid first), its spacing dx [m], its `numerics.placement` and its periodic x range [m].
pub fn place(
    materials: &[Material],
    dx: f64,
    placement: Placement,
    periodic_x: Option<(f64, f64)>,
    walls: &Walls,
) -> Particles {
    let (mut fluid, wall) = match placement {
        Placement::Lattice => {
            let origin = lattice_origin(materials);
            (
                lattice_fluid(materials, walls, origin, dx),
                walls.lattice_particles(origin, dx, periodic_x),
            )
        }
        Placement::Conforming => (conforming_fluid(materials, walls, dx), walls.layered_particles()),
    };
    // regions may overlap: keep one particle per lattice site, in a fixed order, of the
    // last phase that claims the site
    fluid.sort_by(|a, b| {
        a.0.y
            .total_cmp(&b.0.y)
            .then(a.0.x.total_cmp(&b.0.x))
            .then(b.1.cmp(&a.1))
    });
    fluid.dedup_by(|a, b| (a.0 - b.0).norm() < 1e-6 * dx);
    let n_fluid = fluid.len();
    let mut phase: Vec<u8> = fluid.iter().map(|f| f.1).collect();
    let mut pos: Vec<Vec2> = fluid.into_iter().map(|f| f.0).collect();
    pos.extend(wall);
    let n = pos.len();
    phase.resize(n, 0);
    let rest_density: Vec<f64> = phase.iter().map(|&k| materials[k as usize].density_kg_m3).collect();
    Particles {
        n_fluid,
        vel: vec![Vec2::zeros(); n],
        pressure: vec![0.0; n],
        density: rest_density.clone(),
        kernel_density: rest_density.clone(),
        free_surface: vec![false; n],
        mass: rest_density.iter().map(|r| r * dx * dx).collect(),
        rest_density,
        phase,
        n_phases: materials.len(),
        pos,
    }
}

/// Every region of every material with the material's phase index, in scene order.
fn phase_regions<'a>(materials: &'a [Material]) -> impl Iterator<Item = (u8, &'a Region)> + 'a {
    materials
        .iter()
        .enumerate()
        .flat_map(|(k, m)| m.regions.iter().map(move |r| (k as u8, r)))
}

/// Fluid sites of the one lattice of spacing dx at `origin`: those inside a region and at least
/// dx/2 from every wall.
fn lattice_fluid(materials: &[Material], walls: &Walls, origin: Vec2, dx: f64) -> Vec<(Vec2, u8)> {
    let mut fluid = Vec::new();
    for (phase, region) in phase_regions(materials) {
        let (lo, hi) = region.bbox();
        let i0 = ((lo.x - origin.x) / dx - 0.5).floor() as i64;
        let i1 = ((hi.x - origin.x) / dx).ceil() as i64;
        let j0 = ((lo.y - origin.y) / dx - 0.5).floor() as i64;
        let j1 = ((hi.y - origin.y) / dx).ceil() as i64;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let p = origin + Vec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                if region.contains(p) && walls.admits_fluid(p, walls.clearance) {
                    fluid.push((p, phase));
                }
            }
        }
    }
    fluid
}

/// Columns and rows of a conforming rectangle W x H [m] at spacing dx: rows within two of
/// round(H / dx), columns round(W H / (rows dx^2)), of those pairs whose cells are within 10 %
/// of square the one whose count nx ny dx^2 comes closest to the area (the nearer-square one on
/// a tie; round(H / dx) rows if none is that square).
pub fn conforming_grid(w: f64, h: f64, dx: f64) -> (usize, usize) {
    let area = w * h;
    let ny0 = (h / dx).round().max(1.0) as usize;
    let nx0 = (area / (ny0 as f64 * dx * dx)).round().max(1.0) as usize;
    let mut best = (f64::INFINITY, f64::INFINITY, nx0, ny0);
    for ny in (ny0.saturating_sub(2)..=ny0 + 2).filter(|&n| n >= 1) {
        let nx = (area / (ny as f64 * dx * dx)).round().max(1.0) as usize;
        let volume_error = (nx as f64 * ny as f64 * dx * dx - area).abs();
        let aspect = ((w / nx as f64) / (h / ny as f64)).ln().abs();
        if aspect > 0.1f64.ln_1p() {
            continue;
        }
        if volume_error < best.0 - 1e-12 * area || (volume_error <= best.0 + 1e-12 * area && aspect < best.1) {
            best = (volume_error, aspect, nx, ny);
        }
    }
    (best.2, best.3)
}

/// Each rectangle region filled by its own grid (`conforming_grid`), cell centres, less the
/// sites closer to a wall than half the grid's smaller spacing.
fn conforming_fluid(materials: &[Material], walls: &Walls, dx: f64) -> Vec<(Vec2, u8)> {
    let mut fluid = Vec::new();
    for (phase, region) in phase_regions(materials) {
        let (lo, hi) = region.bbox();
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let (nx, ny) = conforming_grid(w, h, dx);
        let (sx, sy) = (w / nx as f64, h / ny as f64);
        let clearance = 0.5 * sx.min(sy);
        for j in 0..ny {
            for i in 0..nx {
                let p = lo + Vec2::new((i as f64 + 0.5) * sx, (j as f64 + 0.5) * sy);
                if walls.admits_fluid(p, clearance) {
                    fluid.push((p, phase));
                }
            }
        }
    }
    fluid
}

/// The lattice is anchored at the lower-left corner of the first fluid region, so that a
/// rectangular column against a wall gets exactly dx/2 of clearance.
fn lattice_origin(materials: &[Material]) -> Vec2 {
    materials[0].regions[0].bbox().0
}
