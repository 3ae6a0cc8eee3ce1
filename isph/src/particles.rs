//! Particles as plain arrays (structure of arrays), and their initial placement from a scene.
//!
//! Fluid particles come first (`0..n_fluid`), wall particles after them. Wall particles never
//! move; they carry the pressure extrapolated from the fluid and, for the viscous term, a mirrored
//! velocity.

use crate::boundary::Walls;
use crate::geometry::Vec2;
use crate::kernel::Kernel;
use crate::scene::{Region, Scene};

#[derive(Debug, Clone)]
pub struct Particles {
    /// Number of fluid particles; they occupy indices `0..n_fluid`.
    pub n_fluid: usize,
    /// Positions [m].
    pub pos: Vec<Vec2>,
    /// Velocities [m/s]; zero for wall particles.
    pub vel: Vec<Vec2>,
    /// Pressure [Pa].
    pub pressure: Vec<f64>,
    /// Kernel-sum density at the last projection (Eq. 11), scaled so that a full lattice gives
    /// rho_0 [kg/m^3]; rho_0 for wall particles.
    pub kernel_density: Vec<f64>,
    /// Density the operators use (Eqs. 19-23) [kg/m^3]: the kernel-sum density, except on the
    /// free surface, where the kernel sum is truncated by the missing air and rho_0 is used.
    pub density: Vec<f64>,
    /// Free-surface flag of the last projection (fluid particles only; false for walls).
    pub free_surface: Vec<bool>,
    /// Phase of every particle: index into `Scene::materials()` (0 = `fluid`). Walls: 0.
    pub phase: Vec<u8>,
    /// Mass of every particle [kg per m of span]: rest density times dx^2.
    pub mass: Vec<f64>,
    /// Reference density rho_0 of every particle's phase [kg/m^3]. A wall particle takes the
    /// Shepard mean of its fluid neighbours' (`Simulation`, multi-phase scenes only), so that
    /// a heavy phase on a wall sees a wall of its own density.
    pub rest_density: Vec<f64>,
    /// Number of phases of the scene.
    pub n_phases: usize,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid
    }
    #[inline]
    pub fn is_fluid(&self, i: usize) -> bool {
        i < self.n_fluid
    }

    /// Places fluid particles on a square lattice of spacing dx filling the scene's regions
    /// (at least dx/2 away from every wall) and wall particles on the same lattice within the
    /// walls.
    pub fn from_scene(scene: &Scene, walls: &Walls) -> Self {
        let dx = scene.numerics.dx_m;
        let origin = lattice_origin(scene);
        let materials = scene.materials();
        let mut fluid: Vec<(Vec2, u8)> = Vec::new();
        for (phase, region) in materials
            .iter()
            .enumerate()
            .flat_map(|(k, m)| m.regions.iter().map(move |r| (k as u8, r)))
        {
            let (lo, hi) = region_bbox(region);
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
        Self {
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

    /// Total fluid mass [kg per m of span].
    pub fn fluid_mass(&self) -> f64 {
        self.phase_masses().iter().sum()
    }

    /// Fluid particles of each phase.
    pub fn phase_counts(&self) -> Vec<usize> {
        let mut count = vec![0usize; self.n_phases];
        for &k in &self.phase[..self.n_fluid] {
            count[k as usize] += 1;
        }
        count
    }

    /// Fluid mass of each phase [kg per m of span]: the phase's particle mass times its count.
    pub fn phase_masses(&self) -> Vec<f64> {
        let mut mass = vec![0.0; self.n_phases];
        for i in 0..self.n_fluid {
            mass[self.phase[i] as usize] = self.mass[i];
        }
        mass.iter()
            .zip(self.phase_counts())
            .map(|(m, c)| m * c as f64)
            .collect()
    }

    /// Smallest rest density of a fluid particle [kg/m^3] (for kinematic-viscosity bounds).
    pub fn min_rest_density(&self) -> f64 {
        self.rest_density[..self.n_fluid]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    pub fn is_multiphase(&self) -> bool {
        self.n_phases > 1
    }

    /// Multi-phase scenes: every wall particle takes the Shepard mean of its fluid neighbours'
    /// rest density (and the matching mass), keeping the last value where it has none. Single
    /// phase: nothing to do (all are rho_0 already).
    pub fn update_wall_density(&mut self, nb: &crate::neighbours::Neighbours, dx: f64) {
        if !self.is_multiphase() {
            return;
        }
        let nf = self.n_fluid;
        let (fluid, wall) = self.rest_density.split_at_mut(nf);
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
        for w in nf..self.len() {
            let r = self.rest_density[w];
            self.mass[w] = r * dx * dx;
            self.density[w] = r;
            self.kernel_density[w] = r;
        }
    }
}

/// The lattice is anchored at the lower-left corner of the first fluid region, so that a
/// rectangular column against a wall gets exactly dx/2 of clearance.
pub fn lattice_origin(scene: &Scene) -> Vec2 {
    region_bbox(&scene.fluid.regions[0]).0
}

pub(crate) fn region_bbox(r: &Region) -> (Vec2, Vec2) {
    match r {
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

/// Kernel sum of a full square lattice of spacing dx (including the particle itself) [1/m^2]:
/// times the particle mass, the density a particle deep inside the fluid sees.
pub fn lattice_kernel_sum(kernel: &Kernel, dx: f64) -> f64 {
    let n = (kernel.support() / dx).ceil() as i64 + 1;
    let mut s = 0.0;
    for j in -n..=n {
        for i in -n..=n {
            s += kernel.w(((i * i + j * j) as f64).sqrt() * dx);
        }
    }
    s
}
