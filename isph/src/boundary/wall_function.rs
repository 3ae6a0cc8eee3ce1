//! The log-law wall function (Launder & Spalding 1974) for the turbulent friction of no-slip
//! walls, and the friction of the two side walls of a narrow channel, which a 2-D scene does not
//! have (scene table `[wall_function]`).
//!
//! At the Reynolds numbers of a laboratory dam break (sqrt(g H) H / nu of about 5e5) the bed's
//! boundary layer is turbulent and thinner than a particle spacing, so the resolved laminar shear
//! of a no-slip wall gives a bed stress of a fraction of a pascal where the real bed has several
//! (docs/validation.md, Lobovsky). The log law
//!
//!   U_t / u_* = (1/kappa) ln(E y u_* / nu),   kappa = 0.41, E = 9.8            (Launder & Spalding 1974)
//!
//! gives the friction velocity u_* from a fluid particle's tangential velocity U_t and its
//! distance y from the wall, and the wall shear stress rho u_*^2. It applies where
//! y+ = y u_* / nu exceeds 11.53, where the log law meets the viscous sublayer's u+ = y+
//! (OpenFOAM's yPlusLam); below, the wall stays laminar. Where it is turbulent, the tangential
//! part of a fluid-wall pair's Morris term (taken along the wall particle's normal) is replaced
//! by the pair's share of the stress, -rho u_*^2 t (2 V_i V_j |grad_i W_ij . n|) with t the
//! direction of U_t: the shares of a wall's pairs sum to its length (the kernel's flux through
//! the wall line, half of it on the fluid side), so the wall carries rho u_*^2 per metre (a
//! particle form of the boundary integrals of Ferrand et al. 2013). u_* and y are the pair's (y the
//! fluid particle's distance from j's wall face, at least dx/2). The normal stress keeps the
//! molecular viscosity. Explicit, from the velocities at the step's start, and only with the
//! explicit viscous step (an implicit one would hold the replaced terms implicitly); the
//! effective wall viscosity rho u_*^2 y / U_t enters its viscous limit.
//!
//! Side walls (`side_walls_width_m = W`): the flow of a 2-D scene stands for the mean over a
//! channel W wide, whose two side walls each take rho u_*^2 from it. With the log law integrated
//! over a boundary layer filling the half-width delta = W/2 (fully developed across the channel,
//! the smallest stress a log-law layer of that width gives),
//!
//!   U / u_* = (1/kappa) (ln(E delta u_* / nu) - 1),
//!
//! and laminar flow (a Poiseuille profile across the width, wall stress 3 mu U / delta) where
//! that is larger, the side walls decelerate every fluid particle by 2 u_*^2 / W along its
//! velocity U.

use super::WallState;
use crate::config::{in_range, invalid, SceneError};
use crate::geometry::Vec2;
use crate::material::Material;
use crate::neighbours::Neighbours;
use crate::particles::Particles;
use crate::rheology::Law;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The von Karman constant kappa [-].
pub const KAPPA: f64 = 0.41;
/// The log law's smooth-wall constant E [-] (u+ = ln(E y+) / kappa, B = ln(E) / kappa = 5.57).
pub const E: f64 = 9.8;
/// y+ where the log law meets u+ = y+: y+ = ln(E y+) / kappa (OpenFOAM's yPlusLam) [-].
pub const Y_PLUS_LAM: f64 = 11.5301;

/// `[wall_function]`: the log law on every no-slip wall, and optionally the side walls.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallFunction {
    /// Width W of the channel across the simulated plane [m], whose two side walls rub on the
    /// flow; absent: no side walls (a plane flow).
    #[serde(default)]
    pub side_walls_width_m: Option<f64>,
}

impl WallFunction {
    /// Checks the table against the scene's materials and spacing `dx_m` [m].
    pub fn validate(&self, materials: &[Material], dx_m: f64) -> Result<(), SceneError> {
        if let Some(w) = self.side_walls_width_m {
            in_range("wall_function.side_walls_width_m", w, 2.0 * dx_m, 1e4)?;
        }
        for (k, m) in materials.iter().enumerate() {
            match m.rheology.law() {
                Some(Law::Newtonian { mu_pa_s }) if mu_pa_s > 0.0 => {}
                _ => {
                    let field = if k == 0 {
                        "fluid.rheology".to_string()
                    } else {
                        format!("phases[{}].rheology", k - 1)
                    };
                    return Err(invalid(
                        &field,
                        "not newtonian",
                        "a Newtonian viscosity > 0 with [wall_function] (the log law is a Newtonian \
                         fluid's turbulent boundary layer)",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The friction velocity u_* [m/s] of the log law at tangential speed `u` [m/s] and wall
/// distance `y` [m] for kinematic viscosity `nu` [m^2/s]; None where the wall is laminar
/// (sqrt(u y / nu), the laminar y+, below `Y_PLUS_LAM`).
pub fn friction_velocity(u: f64, y: f64, nu: f64) -> Option<f64> {
    if !(u > 0.0 && y > 0.0 && nu > 0.0) || (u * y / nu).sqrt() < Y_PLUS_LAM {
        return None;
    }
    // u_* = kappa U / ln(E y u_* / nu): a contraction (its derivative is 1 / ln(E y+) < 0.2
    // here), from the laminar value, which is the larger
    Some(fixed_point((u * nu / y).sqrt(), |s| KAPPA * u / (E * y * s / nu).ln()))
}

/// The friction velocity [m/s] of the log law integrated over a layer `delta` [m] thick whose
/// mean speed is `u` [m/s]: U / u_* = (ln(E delta u_* / nu) - 1) / kappa, or the laminar
/// Poiseuille value u_*^2 = 3 nu U / delta where that is larger.
pub fn mean_friction_velocity(u: f64, delta: f64, nu: f64) -> f64 {
    if !(u > 0.0 && delta > 0.0 && nu > 0.0) {
        return 0.0;
    }
    let laminar = (3.0 * nu * u / delta).sqrt();
    if delta * laminar / nu < Y_PLUS_LAM {
        return laminar;
    }
    let log = fixed_point(laminar, |s| KAPPA * u / ((E * delta * s / nu).ln() - 1.0).max(1.0));
    log.max(laminar)
}

/// Iterates `f` from `x` to a relative change below 1e-13 (at most 60 times).
fn fixed_point(mut x: f64, f: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..60 {
        let next = f(x);
        let done = (next - x).abs() <= 1e-13 * next.abs();
        x = next;
        if done {
            break;
        }
    }
    x
}

/// What the wall function adds to a step.
pub struct WallFriction {
    /// Acceleration of every fluid particle [m/s^2].
    pub accel: Vec<Vec2>,
    /// The force of every wall particle on the fluid [N per m of span] (the log law's stress
    /// less the tangential Morris term it replaces), when asked for; else empty.
    pub wall_force: Vec<Vec2>,
    /// Largest effective wall viscosity rho u_*^2 y / U_t over the pairs [Pa s] (0 if none is
    /// turbulent).
    pub max_wall_viscosity: f64,
}

/// The inputs of `friction` besides the particles and their lists.
pub struct FrictionInputs<'a> {
    /// Velocities the viscous term sees (walls mirrored) [m/s].
    pub v: &'a [Vec2],
    /// Pair-mirror ratios (`boundary::morris1997`), empty for the Shepard mirror.
    pub ratios: &'a [f64],
    /// Viscosity of every fluid-row pair, as the Morris operator takes it [Pa s].
    pub pair_mu: &'a [f64],
    /// Molecular viscosity of every fluid particle [Pa s].
    pub mu: &'a [f64],
    /// eta of the Morris operator [m].
    pub eta_m: f64,
    /// Smallest wall distance a pair takes [m] (dx/2, the first lattice row).
    pub min_wall_distance_m: f64,
    pub wall_forces: bool,
}

/// The log law's wall stress in place of the tangential Morris term on every turbulent no-slip
/// wall pair, and the side walls' drag (see the module comment), at the step-start velocities.
pub fn friction(
    model: &WallFunction,
    p: &Particles,
    nb: &Neighbours,
    ws: &WallState,
    inp: &FrictionInputs,
) -> WallFriction {
    let nf = p.n_fluid;
    // per fluid particle: its acceleration, the largest wall viscosity of its pairs and, when
    // the wall forces are asked for, each turbulent pair's force on it (wall particle, m_i a)
    type Row = (Vec2, f64, Vec<(u32, Vec2)>);
    let rows: Vec<Row> = (0..nf)
        .into_par_iter()
        .map(|i| {
            let (mut a, mut mu_max, mut forces) = (Vec2::zeros(), 0.0f64, Vec::new());
            for q in nb.range(i) {
                if let Some((da, mu_w)) = pair_term(p, nb, ws, inp, i, q) {
                    a += da;
                    mu_max = mu_max.max(mu_w);
                    if inp.wall_forces {
                        forces.push((nb.j[q] - nf as u32, da * p.mass[i]));
                    }
                }
            }
            if let Some(w) = model.side_walls_width_m {
                let u = inp.v[i].norm();
                let us = mean_friction_velocity(u, 0.5 * w, inp.mu[i] / p.density[i]);
                if u > 0.0 {
                    a -= inp.v[i] * (2.0 * us * us / (w * u));
                }
            }
            (a, mu_max, forces)
        })
        .collect();
    let max_wall_viscosity = rows.iter().map(|r| r.1).fold(0.0, f64::max);
    // the in-plane walls' share, per wall particle, summed in row order (the side walls' drag
    // is no in-plane wall's)
    let mut wall_force = if inp.wall_forces {
        vec![Vec2::zeros(); p.n_wall()]
    } else {
        Vec::new()
    };
    let accel = rows
        .into_iter()
        .map(|(a, _, forces)| {
            for (k, f) in forces {
                wall_force[k as usize] += f;
            }
            a
        })
        .collect();
    WallFriction {
        accel,
        wall_force,
        max_wall_viscosity,
    }
}

/// Pair q of fluid particle i: the acceleration that turns the pair's tangential Morris term
/// into its share of the log law's wall stress, and the wall viscosity rho u_*^2 y / U_t; None
/// unless j is a no-slip wall particle and i's y+ at it is turbulent.
fn pair_term(
    p: &Particles,
    nb: &Neighbours,
    ws: &WallState,
    inp: &FrictionInputs,
    i: usize,
    q: usize,
) -> Option<(Vec2, f64)> {
    let nf = p.n_fluid;
    let j = nb.j[q] as usize;
    if j < nf || ws.free_slip[j - nf] || nb.f[q] == 0.0 {
        return None;
    }
    let (k, v) = (j - nf, inp.v);
    let (rho_i, rho_j) = (p.density[i], p.density[j]);
    let n = ws.normal[k];
    let normal_distance = nb.rij[q].dot(&n);
    if normal_distance <= 0.0 {
        return None;
    }
    let y = (normal_distance - ws.depth_m[k]).max(inp.min_wall_distance_m);
    let u_t = v[i] - n * v[i].dot(&n);
    let u = u_t.norm();
    let us = friction_velocity(u, y, inp.mu[i] / rho_i)?;
    let tau = rho_i * us * us;
    // the pair's share of the wall: -2 V_i V_j grad_i W_ij . n [m], which sums over the fluid
    // to the wall's length (the kernel's flux through the wall line, half of it in the fluid)
    let share = -2.0 * (p.mass[i] / rho_i) * (p.mass[j] / rho_j) * nb.f[q] * normal_distance;
    let stress = u_t * (-tau * share / (u * p.mass[i]));
    // the tangential part of the pair's Morris term (Eq. 29), which the stress replaces
    let dv = v[i] - super::morris1997::neighbour_velocity(v, i, j, q, inp.ratios);
    let dv_t = dv - n * dv.dot(&n);
    let r2 = nb.rij[q].norm_squared();
    let eta2 = inp.eta_m * inp.eta_m;
    let morris = dv_t * (p.mass[j] * 2.0 * inp.pair_mu[q] / (rho_i * rho_j) * nb.f[q] * r2 / (r2 + eta2));
    Some((stress - morris, tau * y / u))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn y_plus_lam_is_where_the_log_law_meets_the_sublayer() {
        // y+ = ln(E y+) / kappa
        assert_relative_eq!(Y_PLUS_LAM, (E * Y_PLUS_LAM).ln() / KAPPA, max_relative = 1e-5);
    }

    #[test]
    fn the_friction_velocity_solves_the_log_law() {
        let nu = 1e-6;
        for (u, y) in [(0.5, 0.003), (2.0, 0.003), (3.0, 0.001), (1.0, 0.05)] {
            let us = friction_velocity(u, y, nu).unwrap();
            assert_relative_eq!(u / us, (E * y * us / nu).ln() / KAPPA, max_relative = 1e-12);
            assert!(y * us / nu > Y_PLUS_LAM);
        }
        // 2 m/s at 3 mm in water: u_* = 0.101 m/s, a bed stress of 10.2 Pa
        let us = friction_velocity(2.0, 0.003, 8.9e-4 / 997.0).unwrap();
        assert!((us - 0.1011).abs() < 1e-4, "{us}");
        // laminar below y+ = 11.53 (1 mm/s at 3 mm), and nothing for a fluid at rest
        assert!(friction_velocity(1e-3, 0.003, nu).is_none());
        assert!(friction_velocity(0.0, 0.003, nu).is_none());
    }

    #[test]
    fn the_mean_friction_velocity_solves_the_integrated_law_or_is_laminar() {
        let nu = 1e-6;
        let (u, delta) = (2.0, 0.075);
        let us = mean_friction_velocity(u, delta, nu);
        assert_relative_eq!(u / us, ((E * delta * us / nu).ln() - 1.0) / KAPPA, max_relative = 1e-12);
        // a slow flow is laminar: the Poiseuille wall stress 3 mu U / delta
        let slow = mean_friction_velocity(1e-5, delta, nu);
        assert_relative_eq!(slow * slow, 3.0 * nu * 1e-5 / delta, max_relative = 1e-12);
        assert_eq!(mean_friction_velocity(0.0, delta, nu), 0.0);
        // and never below the laminar stress
        for k in 0..200 {
            let u = 1e-6 * 1.1f64.powi(k);
            let s = mean_friction_velocity(u, delta, nu);
            assert!(s * s >= 3.0 * nu * u / delta * (1.0 - 1e-12), "{u}");
        }
    }
}
