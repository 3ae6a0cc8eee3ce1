//! Observed order of convergence, Richardson extrapolation and Roache's grid convergence index:
//! pure functions of the level sizes h and the values phi, no I/O.
//!
//! Order and GCI follow Celik et al. (2008), "Procedure for estimation and reporting of
//! uncertainty due to discretization in CFD applications", J. Fluids Eng. 130, 078001: for three
//! levels h1 < h2 < h3 with r21 = h2/h1, r32 = h3/h2, e21 = phi2 - phi1, e32 = phi3 - phi2,
//!   p = |ln|e32/e21| + q(p)| / ln r21,  q(p) = ln((r21^p - s) / (r32^p - s)),  s = sign(e32/e21),
//!   phi_ext = (r21^p phi1 - phi2) / (r21^p - 1),  GCI21 = 1.25 |e21 / phi1| / (r21^p - 1),
//! and the three are in the asymptotic range when (|e32| / (r32^p - 1)) / (r21^p |e21| / (r21^p - 1))
//! (Roache's GCI32 / (r21^p GCI21) on absolute errors) is within 10 % of 1.

/// Safety factor of the GCI for three or more levels (Roache 1998).
pub const GCI_SAFETY: f64 = 1.25;

/// Observed order of three levels (fine to coarse h1 < h2 < h3, values phi1..3), by the
/// fixed-point iteration of Celik et al. (2008). None when the changes vanish or the iteration
/// does not settle.
pub fn observed_order(h: [f64; 3], phi: [f64; 3]) -> Option<f64> {
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    let (e21, e32) = (phi[1] - phi[0], phi[2] - phi[1]);
    if e21 == 0.0 || e32 == 0.0 || !(r21 > 1.0 && r32 > 1.0) {
        return None;
    }
    let s = (e32 / e21).signum();
    let mut p = ((e32 / e21).abs().ln() / r21.ln()).abs();
    for _ in 0..200 {
        let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
        let next = (((e32 / e21).abs().ln() + q) / r21.ln()).abs();
        if !next.is_finite() {
            return None;
        }
        if (next - p).abs() < 1e-10 * p.max(1.0) {
            return Some(next);
        }
        p = next;
    }
    None
}

/// What three levels say about one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Richardson {
    /// Observed order (NaN when it cannot be computed).
    pub order: f64,
    /// Richardson-extrapolated value (NaN outside the asymptotic range).
    pub extrapolated: f64,
    /// GCI of the finest level, relative.
    pub gci_fine: f64,
    /// Roache's GCI32 / (r21^p GCI21) on absolute errors: 1 in the asymptotic range.
    pub asymptotic_ratio: f64,
    /// Plain statement of what the numbers mean.
    pub verdict: String,
}

/// Order, extrapolation, GCI and the verdict of three levels (fine to coarse h, values phi).
pub fn richardson(h: [f64; 3], phi: [f64; 3]) -> Richardson {
    let mut row = Richardson {
        order: f64::NAN,
        extrapolated: f64::NAN,
        gci_fine: f64::NAN,
        asymptotic_ratio: f64::NAN,
        verdict: String::new(),
    };
    let (e21, e32) = (phi[1] - phi[0], phi[2] - phi[1]);
    if !phi.iter().all(|v| v.is_finite()) {
        row.verdict = "a level has no value".into();
        return row;
    }
    if e21 * e32 < 0.0 {
        row.verdict = format!(
            "oscillatory: the value moves by {e32:+.3e} then {e21:+.3e}, so no order; the spread {:.3e} bounds the discretisation error",
            phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - phi.iter().cloned().fold(f64::INFINITY, f64::min)
        );
        return row;
    }
    let Some(p) = observed_order(h, phi) else {
        row.verdict = "no order: the changes between levels vanish or the iteration does not settle".into();
        return row;
    };
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    row.order = p;
    let gci21 = GCI_SAFETY * (e21 / phi[0]).abs() / (r21.powf(p) - 1.0);
    row.gci_fine = gci21;
    // Roache's check on the absolute error bands: |e32| / (r32^p - 1) = r21^p |e21| / (r21^p - 1)
    // when phi = phi_ext + C h^p exactly
    row.asymptotic_ratio = (e32.abs() / (r32.powf(p) - 1.0)) / (r21.powf(p) * e21.abs() / (r21.powf(p) - 1.0));
    if (row.asymptotic_ratio - 1.0).abs() <= 0.1 && p > 0.3 {
        row.extrapolated = (r21.powf(p) * phi[0] - phi[1]) / (r21.powf(p) - 1.0);
        row.verdict = format!(
            "asymptotic: order {p:.2}, extrapolated {:.4e}, fine-level uncertainty {:.2} %",
            row.extrapolated,
            100.0 * gci21
        );
    } else if (e21 / e32).abs() < 1.0 {
        row.verdict = format!(
            "converging but not in the asymptotic range (GCI ratio {:.2}, order {p:.2}): no extrapolation",
            row.asymptotic_ratio
        );
    } else {
        row.verdict = format!(
            "not converging: the change grows as h falls ({:.3e} then {:.3e})",
            e32, e21
        );
    }
    row
}

/// Observed order of an error norm over any number of levels: the least-squares slope of ln(y)
/// against ln(x) over the finite positive points (NaN for fewer than two).
pub fn log_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    crate::line_fit(&pts).0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_order_of_a_known_power_law_is_recovered() {
        // phi = 1 + 0.5 h^2 on h = 1, 2, 4 (and a non-constant ratio 1, 1.5, 3)
        for h in [[1.0, 2.0, 4.0], [1.0, 1.5, 3.0]] {
            let phi = h.map(|x: f64| 1.0 + 0.5 * x * x);
            let p = observed_order(h, phi).unwrap();
            assert!((p - 2.0).abs() < 1e-8, "{p}");
            let r = richardson(h, phi);
            assert!((r.extrapolated - 1.0).abs() < 1e-8, "{r:?}");
            assert!((r.asymptotic_ratio - 1.0).abs() < 1e-8, "{r:?}");
            // GCI21 = 1.25 |e21 / phi1| / (r21^p - 1)
            let gci = GCI_SAFETY * ((phi[1] - phi[0]) / phi[0]).abs() / ((h[1] / h[0]).powi(2) - 1.0);
            assert!((r.gci_fine - gci).abs() < 1e-8 * gci, "{r:?}");
        }
        // first order with a non-constant ratio
        let h = [0.003, 0.0045, 0.006];
        let p = observed_order(h, h.map(|x| 2.0 + 3.0 * x)).unwrap();
        assert!((p - 1.0).abs() < 1e-8, "{p}");
    }

    #[test]
    fn oscillating_and_diverging_levels_are_called_so() {
        let r = richardson([1.0, 2.0, 4.0], [1.0, 1.2, 1.1]);
        assert!(r.verdict.starts_with("oscillatory") && r.order.is_nan(), "{r:?}");
        let r = richardson([1.0, 2.0, 4.0], [1.0, 1.5, 1.6]);
        assert!(
            r.verdict.starts_with("not converging") || r.verdict.contains("not in the asymptotic"),
            "{r:?}"
        );
        assert!(r.extrapolated.is_nan());
        let r = richardson([1.0, 2.0, 4.0], [1.0, f64::NAN, 1.6]);
        assert_eq!(r.verdict, "a level has no value");
    }

    #[test]
    fn log_slope_is_the_power() {
        let pts: Vec<(f64, f64)> = [1.0f64, 2.0, 4.0, 8.0]
            .iter()
            .map(|&h| (h, 3.0 * h.powf(1.5)))
            .collect();
        assert!((log_slope(&pts) - 1.5).abs() < 1e-12);
        assert!(log_slope(&[(1.0, 1.0), (2.0, f64::NAN)]).is_nan());
    }
}
