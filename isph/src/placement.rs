//! The initial particles of a scene: fluid on a square lattice of spacing dx filling each
//! material's regions, wall particles on the same lattice inside the walls.

use crate::boundary::Walls;
use crate::geometry::Vec2;
use crate::particles::Particles;
use crate::scene::Scene;

/// Places fluid particles on a square lattice of spacing dx filling the scene's regions
/// (at least dx/2 away from every wall) and wall particles on the same lattice within the
/// walls.
pub fn place(scene: &Scene, walls: &Walls) -> Particles {
    let dx = scene.numerics.dx_m;
    let origin = lattice_origin(scene);
    let materials = scene.materials();
    let mut fluid: Vec<(Vec2, u8)> = Vec::new();
    for (phase, region) in materials
        .iter()
        .enumerate()
        .flat_map(|(k, m)| m.regions.iter().map(move |r| (k as u8, r)))
    {
        let (lo, hi) = region.bbox();
        let i0 = ((lo.x - origin.x) / dx - 0.5).floor() as i64;
        let i1 = ((hi.x - origin.x) / dx).ceil() as i64;
        let j0 = ((lo.y - origin.y) / dx - 0.5).floor() as i64;
        let j1 = ((hi.y - origin.y) / dx).ceil() as i64;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let p = origin + Vec2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                if region.contains(p) && walls.admits_fluid(p) {
                    fluid.push((p, phase));
                }
            }
        }
    }
    // regions may overlap: keep one particle per lattice site, in a fixed order, of the
    // last phase that claims the site
    fluid.sort_by(|a, b| {
        a.0.y
            .total_cmp(&b.0.y)
            .then(a.0.x.total_cmp(&b.0.x))
            .then(b.1.cmp(&a.1))
    });
    fluid.dedup_by(|a, b| (a.0 - b.0).norm() < 1e-6 * dx);
    let periodic_x = scene.periodic.as_ref().map(|p| (p.x_min_m, p.x_max_m));
    let wall = walls.lattice_particles(origin, dx, periodic_x);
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

/// The lattice is anchored at the lower-left corner of the first fluid region, so that a
/// rectangular column against a wall gets exactly dx/2 of clearance.
pub fn lattice_origin(scene: &Scene) -> Vec2 {
    scene.fluid.regions[0].bbox().0
}
