//! The wall treatment of Adami, Hu & Adams (2012), J. Comput. Phys. 231, "A generalized wall
//! boundary condition for smoothed particle hydrodynamics":
//!
//! - pressure: each wall particle takes the Shepard mean of its fluid neighbours' pressure plus
//!   the extension along r_wf with the gradient the momentum equation prescribes (their Eq. 27),
//!   in the affine form the Poisson assembly substitutes (`WallPressure`);
//! - velocity for the viscous term: minus the Shepard mean of the fluid's (no-slip) or its copy
//!   (free slip), their Eq. 22 for walls at rest, or with its normal part copied
//!   (`viscous_velocities`).

use crate::geometry::Vec2;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use rayon::prelude::*;

/// Affine wall pressure P_w = sum_f omega_wf P_f + kappa_w, omega_wf = W_wf / sum_f W_wf.
///
/// kappa_w extends the pressure from each fluid neighbour f to the wall particle along
/// r_wf = r_w - r_f with the gradient the momentum equation prescribes there (Adami, Hu & Adams
/// 2012, Eq. 27): normal to the wall, the projection's Neumann condition
/// dP/dn = rho (V*.n) / dt, which makes V_{t+1}.n = 0 at a wall at rest; along the wall, the
/// hydrostatic rho g.t of a fluid that does not accelerate there. For a fluid at rest both give
/// rho g . r_wf, so a tank at rest has exactly linear wall pressures:
///
///   kappa_w = sum_f omega_wf rho_f [ (V*_f/dt . n)(n . r_wf) + (g . t)(t . r_wf) ].
///
/// A wall particle above the free surface would get a negative, suction pressure from that
/// extension, which pulls the fluid up the wall; walls see air there, so wall pressure is clipped
/// at 0: a wall particle whose extrapolated pressure was negative at the previous step (`dry`)
/// is held at P = 0 in the system, and negative values are clipped after the solve.
#[derive(Debug, Clone, Default)]
pub struct WallPressure {
    /// 1 / sum_f W_wf per wall particle (0 for a wall with no fluid neighbour: P_w = 0).
    pub inv_wsum: Vec<f64>,
    /// kappa_w [Pa].
    pub kappa: Vec<f64>,
}

impl WallPressure {
    /// `accel[f]` = V*_f / dt of every fluid particle, `normal[k]` the unit normal of wall
    /// particle n_fluid + k, pointing into the fluid.
    pub fn new(p: &Particles, nb: &Neighbours, accel: &[Vec2], normal: &[Vec2], g: Vec2, dry: &[bool]) -> Self {
        let nf = p.n_fluid;
        let (inv_wsum, kappa) = (p.n_fluid..p.len())
            .into_par_iter()
            .map(|w| {
                let n = normal[w - nf];
                let t = Vec2::new(-n.y, n.x);
                let mut ws = 0.0;
                let mut k = 0.0;
                for q in nb.range(w) {
                    let f = nb.j[q] as usize;
                    ws += nb.w[q];
                    let r = nb.rij[q];
                    k += nb.w[q] * p.density[f] * (accel[f].dot(&n) * n.dot(&r) + g.dot(&t) * t.dot(&r));
                }
                if ws > 0.0 && !dry[w - nf] {
                    (1.0 / ws, k / ws)
                } else {
                    (0.0, 0.0)
                }
            })
            .unzip();
        Self { inv_wsum, kappa }
    }

    /// Shepard mean of a fluid vector field at every wall particle.
    pub fn wall_mean(&self, p: &Particles, nb: &Neighbours, v: &[Vec2]) -> Vec<Vec2> {
        (p.n_fluid..p.len())
            .into_par_iter()
            .map(|w| {
                let mut s = Vec2::zeros();
                for q in nb.range(w) {
                    s += v[nb.j[q] as usize] * nb.w[q];
                }
                s * self.inv_wsum[w - p.n_fluid]
            })
            .collect()
    }

    /// Fills the pressure of every wall particle from the fluid pressures, clipped at 0, and
    /// marks in `dry` the wall particles whose extrapolation was negative. With `clip` false (a
    /// closed domain, where pressure is relative) nothing is clipped and no wall is dry.
    pub fn apply(&self, p: &mut Particles, nb: &Neighbours, dry: &mut [bool], clip: bool) {
        let nf = p.n_fluid;
        let (fluid, wall) = p.pressure.split_at_mut(nf);
        wall.par_iter_mut()
            .zip(dry.par_iter_mut())
            .enumerate()
            .for_each(|(k, (pw, d))| {
                let w = nf + k;
                let mut s = 0.0;
                for q in nb.range(w) {
                    s += nb.w[q] * fluid[nb.j[q] as usize];
                }
                let raw = s * self.inv_wsum[k] + self.kappa[k];
                if clip {
                    // Only a negative extrapolation holds the wall for the next step. A wall
                    // particle with no fluid neighbour reads 0 here but is not held: the fluid
                    // may reach it within the step, and a hold would lag the bed's wetting at a
                    // front by a step (measured on the mud dam break when the lists lost their
                    // Verlet skin, whose zero pairs had kept such rows non-empty: KE -0.6 % at
                    // 0.2 s, front -1.4 % at 0.6 s). Probes see it dry (`Simulation::probe_dry`).
                    *d = raw < 0.0;
                    *pw = raw.max(0.0);
                } else {
                    *d = false;
                    *pw = raw;
                }
            });
    }
}

/// Velocity of every particle as the viscous term sees it: the fluid's own, and at walls the
/// Shepard mean ū of the fluid's, mirrored at a no-slip wall and copied at a free-slip one
/// (their Eq. 22 for walls at rest). With `copy_normal` = Some((normals, body_dv)) only the
/// tangential part is mirrored and the normal part is copied, plus the normal part of `body_dv`
/// [m/s], the g dt the implicit predictor starts from:
///
///   v_w = -(t.ū) t + (n.ū + n.body_dv) n   (no slip),   v_w = ū + (n.body_dv) n   (free slip).
///
/// At an impermeable no-slip wall du_n/dn = -du_t/dt = 0, so the normal viscous stress is zero
/// there and impermeability is the projection's Neumann condition; the full mirror held back the
/// predictor's g dt at a bed with the mud's rest viscosity (`WallVelocity::ShepardTangential`).
/// `free_slip[k]` and the normals refer to wall particle `n_fluid + k`.
pub fn viscous_velocities(
    p: &Particles,
    nb: &Neighbours,
    free_slip: &[bool],
    copy_normal: Option<(&[Vec2], Vec2)>,
) -> Vec<Vec2> {
    let nf = p.n_fluid;
    let mut v = p.vel.clone();
    v[nf..].par_iter_mut().enumerate().for_each(|(k, vw)| {
        let w = nf + k;
        let mut s = Vec2::zeros();
        let mut ws = 0.0;
        for q in nb.range(w) {
            s += p.vel[nb.j[q] as usize] * nb.w[q];
            ws += nb.w[q];
        }
        *vw = if ws > 0.0 {
            let mean = s / ws;
            match (copy_normal, free_slip[k]) {
                (None, true) => mean,
                (None, false) => -mean,
                (Some((normal, body_dv)), slip) => {
                    let n = normal[k];
                    let tangential = mean - n * n.dot(&mean);
                    let normal_part = n * n.dot(&(mean + body_dv));
                    if slip {
                        tangential + normal_part
                    } else {
                        normal_part - tangential
                    }
                }
            }
        } else {
            Vec2::zeros()
        };
    });
    v
}
