//! The pair mirror of Morris, Fox & Zhu (1997), J. Comput. Phys. 136, "Modeling low Reynolds
//! number incompressible flows using SPH": a no-slip wall particle shows each fluid neighbour
//! its own velocity extrapolated linearly through zero on the wall line.

use super::WallState;
use crate::geometry::Vec2;
use crate::neighbours::Neighbours;
use crate::particles::Particles;

/// The pair mirror of Morris, Fox & Zhu (1997): a no-slip wall particle w shows fluid particle
/// i the velocity v_w = -(d_w / d_i) v_i, with d_w the depth of w behind its wall and d_i the
/// distance of i from w's wall line (its tangent at w, at least `min_dist_m`), which
/// extrapolates v_i linearly through zero on the wall. Returns d_w / d_i for every pair of the
/// fluid rows of `nb` with a no-slip wall neighbour, NaN for every other pair.
pub fn pair_mirror_ratios(p: &Particles, nb: &Neighbours, walls: &WallState, min_dist_m: f64) -> Vec<f64> {
    let nf = p.n_fluid;
    let mut out = vec![f64::NAN; nb.start[nf]];
    nb.for_each_pair(&mut out, nf, |_, q, ratio| {
        let j = nb.j[q] as usize;
        if j < nf || walls.free_slip[j - nf] {
            return;
        }
        let w = j - nf;
        // r_ij . n is the height of i above w; minus w's depth, i's distance from the line
        let d_i = (nb.rij[q].dot(&walls.normal[w]) - walls.depth_m[w]).max(min_dist_m);
        *ratio = walls.depth_m[w].max(0.0) / d_i;
    });
    out
}

/// Velocity of neighbour j (pair q) of fluid particle i as the viscous term sees it: `v[j]`, or
/// for a pair-mirrored wall pair (`ratios[q]` not NaN, see `pair_mirror_ratios`) -ratios[q] v_i.
#[inline]
pub fn neighbour_velocity(v: &[Vec2], i: usize, j: usize, q: usize, ratios: &[f64]) -> Vec2 {
    match ratios.get(q) {
        Some(r) if !r.is_nan() => -v[i] * *r,
        _ => v[j],
    }
}
