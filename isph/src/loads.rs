//! Loads: the pressure at probe points (wall sensors, points in the fluid) and the force the
//! fluid exerts on each wall segment, written at every history time when the scene asks for
//! them (`output.pressure_probes_m`, `output.wall_forces`).
//!
//! Probe pressure: the Shepard (zeroth-order) kernel mean over fluid and wall particles,
//!
//!   P(x) = sum_j P_j V_j W(x - x_j) / sum_j V_j W(x - x_j),   V_j = m_j / rho_j,
//!
//! where wall particles carry the pressure the wall method extrapolated into the solid (Adami,
//! Hu & Adams 2012, Eq. 27: the fluid's pressure extended along the wall normal with the
//! gradient the momentum equation prescribes; dry wall particles, which have no fluid to
//! extrapolate from, are left out). For a sensor on a wall line the wall particles
//! are the fluid's mirror images, so the mean is the wall pressure to second order in dx; inside
//! the fluid it is the usual SPH interpolation. The SPHERIC dam-break benchmarks interpolate
//! the same way (kernel mean of the particles around the sensor, walls included where they carry
//! the extrapolated pressure). A probe is dry, and reads 0, when the fluid fills less than
//! `DRY_FRACTION` of its kernel (sum over fluid particles of V_j W < DRY_FRACTION).
//!
//! Wall forces: the pair terms of the momentum equation between fluid and wall particles,
//! summed per wall segment, so that the force on the walls is exactly what the step applied to
//! the fluid (with the opposite sign):
//!
//! - pressure, Eq. (22): F_w = sum_{i fluid, j wall} m_i m_j (P_i / rho_i^2 + P_j / rho_j^2)
//!   grad_i W_ij, at the neighbours, densities and pressures of the last projection (r*); for
//!   several phases, the Hu & Adams (2006) pair force the step uses;
//! - viscous: the wall pairs' terms of the Morris et al. (1997) operator as the last step's
//!   viscous stage applied them, at the velocities it acted on (the implicit step's solution;
//!   `ViscousModel::wall_pair_forces`).
//!
//! A wall particle belongs to the segment of the scene's walls closest to it (half to each of
//! two equidistant ones, at a corner); for a two-sided plate that is both faces and the end.
//!
//! A history row is the mean of the loads after the step that reached the history time and
//! after the step before it (`StepLoads::mean_with`), as the VOF's rows are
//! (`openfoam_cases/src/loads/read.rs`): the pressure of a projection method swings from one
//! step to the next (the submerged gate's plate force by up to 26 N/m of 50 N/m between
//! consecutive steps at 2.8 mm), and one step's value per row aliases that swing into the
//! history. The row at t = 0 and a row after a step the run could not foresee (none today: the
//! step is `Simulation::next_dt`, known one step ahead) hold their own step's loads alone.

use crate::boundary::Walls;
use crate::config::{invalid, SceneError};
use crate::geometry::Vec2;
use crate::kernel::Kernel;
use crate::neighbours::{Neighbours, PeriodicX};
use crate::particles::Particles;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The loads of one state: the probe pressures [Pa] and the wall forces [N per m of span] in
/// the columns of `wall_forces.csv` after t_s, with the step count of the state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepLoads {
    pub step: u64,
    pub probes_pa: Vec<f64>,
    pub wall_forces_n_m: Vec<f64>,
}

impl StepLoads {
    /// The loads a history row holds: the mean of these and `before`'s when `before` was taken
    /// one step earlier, else these alone.
    pub fn mean_with(self, before: Option<StepLoads>) -> StepLoads {
        match before {
            Some(b) if b.step + 1 == self.step => {
                let mean = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect();
                StepLoads {
                    probes_pa: mean(&self.probes_pa, &b.probes_pa),
                    wall_forces_n_m: mean(&self.wall_forces_n_m, &b.wall_forces_n_m),
                    step: self.step,
                }
            }
            _ => self,
        }
    }
}

/// A probe whose kernel is filled by fluid to less than this fraction (sum of V_j W over fluid
/// particles) is dry and reads 0: a single particle at one spacing from the probe fills about
/// 0.1 of the kernel at h = 1.3 dx, so a probe reads a pressure once the fluid is within about
/// one spacing of it; a full kernel of fluid gives 1, a wall sensor under still water 0.5.
pub const DRY_FRACTION: f64 = 0.1;

/// Columns of `pressure_probes.csv`: t_s, then `p_<k>_pa` for each probe.
pub fn probe_header(n: usize) -> Vec<String> {
    std::iter::once("t_s".to_string())
        .chain((0..n).map(|k| format!("p_{k}_pa")))
        .collect()
}

/// The pressure at each probe point [Pa] (0 when dry), from the particle pressures. Wall
/// particles marked `dry` (entry k for particle n_fluid + k: above the free surface, or with no
/// fluid neighbour to extrapolate from) carry no pressure of the fluid and are left out.
pub fn probe_pressures(
    p: &Particles,
    kernel: &Kernel,
    periodic: Option<PeriodicX>,
    dry: &[bool],
    probes: &[[f64; 2]],
) -> Vec<f64> {
    let support = kernel.support();
    probes
        .par_iter()
        .map(|q| {
            let x = Vec2::new(q[0], q[1]);
            let (mut num, mut den, mut fluid) = (0.0, 0.0, 0.0);
            for j in 0..p.len() {
                if !p.is_fluid(j) && dry.get(j - p.n_fluid).copied().unwrap_or(false) {
                    continue;
                }
                let mut d = x - p.pos[j];
                if let Some(per) = periodic {
                    d.x = per.image(d.x);
                }
                if d.x.abs() >= support || d.y.abs() >= support {
                    continue;
                }
                let r = d.norm();
                if r >= support {
                    continue;
                }
                let vw = p.mass[j] / p.density[j] * kernel.w(r);
                num += p.pressure[j] * vw;
                den += vw;
                if p.is_fluid(j) {
                    fluid += vw;
                }
            }
            if fluid < DRY_FRACTION || den <= 0.0 {
                0.0
            } else {
                num / den
            }
        })
        .collect()
}

/// Every probe must lie in the fluid's part of the domain: inside the walls' extent and not
/// inside a solid by more than `tol` [m] (a point on a wall line is a wall sensor).
pub fn validate_probes(probes: &[[f64; 2]], walls: &Walls, tol: f64) -> Result<(), SceneError> {
    if walls.shapes.is_empty() {
        return Ok(());
    }
    let (mut lo, mut hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
    for w in &walls.shapes {
        for q in &w.line.points {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
    }
    for (k, q) in probes.iter().enumerate() {
        let x = Vec2::new(q[0], q[1]);
        let field = format!("output.pressure_probes_m[{k}]");
        let value = format!("[{}, {}]", q[0], q[1]);
        if x.x < lo.x - tol || x.x > hi.x + tol || x.y < lo.y - tol || x.y > hi.y + tol {
            return Err(invalid(
                &field,
                value,
                &format!(
                    "a point within the walls' extent, x in [{}, {}] m and y in [{}, {}] m",
                    lo.x, hi.x, lo.y, hi.y
                ),
            ));
        }
        let s = walls.min_signed_distance(x);
        if s < -tol {
            return Err(invalid(
                &field,
                value,
                &format!(
                    "a point in the fluid or on a wall's face, not {:.3e} m inside a solid",
                    -s
                ),
            ));
        }
    }
    Ok(())
}

/// Which wall segments each wall particle belongs to, and the segments' names.
#[derive(Debug, Clone)]
pub struct WallSegments {
    /// The segments wall particle n_fluid + k belongs to: the closest, or the two closest when
    /// it is equidistant from two (a corner's diagonal), each then taking half its force.
    pub of_particle: Vec<[usize; 2]>,
    /// (wall, segment of its polyline) of each segment index.
    pub segments: Vec<(usize, usize)>,
}

impl WallSegments {
    pub fn new(walls: &Walls, p: &Particles) -> Self {
        let mut segments = Vec::new();
        let mut lines = Vec::new();
        for (k, w) in walls.shapes.iter().enumerate() {
            for (s, ab) in w.line.segments().enumerate() {
                segments.push((k, s));
                lines.push(ab);
            }
        }
        let of_particle = (p.n_fluid..p.len())
            .map(|w| {
                let q = p.pos[w];
                let d: Vec<f64> = lines
                    .iter()
                    .map(|&(a, b)| (q - crate::geometry::closest_on_segment(q, a, b).0).norm())
                    .collect();
                let mut order: Vec<usize> = (0..d.len()).collect();
                order.sort_by(|&a, &b| d[a].total_cmp(&d[b]).then(a.cmp(&b)));
                match order[..] {
                    [a, b, ..] if d[b] - d[a] <= 1e-9 * (1.0 + d[a]) => [a, b],
                    [a, ..] => [a, a],
                    [] => [0, 0],
                }
            })
            .collect();
        Self { of_particle, segments }
    }

    /// Columns of `wall_forces.csv`: t_s, then pressure and viscous x and y force per segment.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["t_s".to_string()];
        for (k, s) in &self.segments {
            for c in ["pressure_fx", "pressure_fy", "viscous_fx", "viscous_fy"] {
                h.push(format!("wall{k}_seg{s}_{c}_n_m"));
            }
        }
        h
    }

    /// Sums a per-wall-particle force into the segments.
    fn gather(&self, per_particle: &[Vec2]) -> Vec<Vec2> {
        let mut f = vec![Vec2::zeros(); self.segments.len()];
        for (k, v) in per_particle.iter().enumerate() {
            let [a, b] = self.of_particle[k];
            f[a] += v * 0.5;
            f[b] += v * 0.5;
        }
        f
    }
}

/// The pressure force the fluid exerts on every wall particle [N per m of span], from the pair
/// terms of the step's pressure acceleration (Eq. 22; Hu & Adams 2006 for several phases) with
/// the neighbours `nb` the last projection used. A wall particle's row lists exactly its fluid
/// neighbours, with r_ji = -r_ij and the same (dW/dr)/r, so each wall sums its own pairs (in
/// parallel, each in its row's order).
pub fn wall_pressure_forces(p: &Particles, nb: &Neighbours) -> Vec<Vec2> {
    let nf = p.n_fluid;
    let multiphase = p.is_multiphase();
    (nf..p.len())
        .into_par_iter()
        .map(|j| {
            let (pj, rj, mj) = (p.pressure[j], p.density[j], p.mass[j]);
            let mut on_wall = Vec2::zeros();
            for q in nb.range(j) {
                let i = nb.j[q] as usize;
                let (pi, ri, mi) = (p.pressure[i], p.density[i], p.mass[i]);
                // minus the force on fluid particle i due to wall particle j
                let c = if multiphase {
                    let (vi, vj) = (mi / ri, mj / rj);
                    (vi * vi + vj * vj) * (rj * pi + ri * pj) / (ri + rj)
                } else {
                    mi * mj * (pi / (ri * ri) + pj / (rj * rj))
                };
                // grad_i W_ij = f r_ij = -f r_ji, and r_ji is what row j holds
                on_wall -= nb.rij[q] * (c * nb.f[q]);
            }
            on_wall
        })
        .collect()
}

/// The columns of a `wall_forces.csv` row after t_s: the pressure and viscous force on each
/// segment. `viscous_on_fluid` is the viscous force of each wall particle on the fluid
/// of the last step (`Simulation::viscous_wall_force`), empty for an inviscid scene.
pub fn wall_force_values(seg: &WallSegments, pressure_on_wall: &[Vec2], viscous_on_fluid: &[Vec2]) -> Vec<f64> {
    let fp = seg.gather(pressure_on_wall);
    let fv = if viscous_on_fluid.is_empty() {
        vec![Vec2::zeros(); seg.segments.len()]
    } else {
        seg.gather(viscous_on_fluid).into_iter().map(|f| -f).collect()
    };
    let mut row = Vec::with_capacity(4 * fp.len());
    for (a, b) in fp.iter().zip(&fv) {
        row.extend([a.x, a.y, b.x, b.y]);
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loads(step: u64, p: f64, f: f64) -> StepLoads {
        StepLoads {
            step,
            probes_pa: vec![p, 2.0 * p],
            wall_forces_n_m: vec![f],
        }
    }

    #[test]
    fn a_row_is_the_mean_with_the_step_just_before_and_only_that_one() {
        let m = loads(8, 10.0, 4.0).mean_with(Some(loads(7, 20.0, 6.0)));
        assert_eq!(m, loads(8, 15.0, 5.0));
        // loads from two steps back, or none (t = 0), leave the row its own step's loads
        assert_eq!(
            loads(8, 10.0, 4.0).mean_with(Some(loads(6, 20.0, 6.0))),
            loads(8, 10.0, 4.0)
        );
        assert_eq!(loads(0, 10.0, 4.0).mean_with(None), loads(0, 10.0, 4.0));
    }
}
