//! A liquid's viscosity in transportProperties, in one of two ways (`vof.viscosity_model`):
//!
//! - `table` (the default): the scene's own regularised law, `isph::rheology::Law`, as a table
//!   nu(strain rate) = mu(gamma_dot) / rho through OpenFOAM's `strainRateFunction` model, so that
//!   both solvers see one law (Papanastasiou, bi-viscosity or cap; power law);
//! - `openfoam_cap`: OpenFOAM's own `HerschelBulkley` (nu = min(nu0, (tau0 + k S^n) / S)) or
//!   `powerLaw` (nu = max(nuMin, min(nuMax, k S^(n-1)))), capped at the law's rest viscosity: the
//!   usual OpenFOAM set-up, kept for comparison.
//!
//! Strain rate: OpenFOAM's `viscosityModel::strainRate()` is sqrt(2) mag(symm(grad(U))), and mag
//! of a tensor is sqrt(T && T) (viscosityModel.C, OpenFOAM 1912), so S = sqrt(2 D:D) with
//! D = symm(grad U): the shear rate gamma_dot = sqrt(2 S:S) of Eq. (26) that
//! `isph::viscosity::shear_rate` gives the law. The table's abscissa is the law's own argument.
//!
//! The table: nu at S = 0, then 25 log-spaced points a decade from 1e-6 to 1e6 1/s, each
//! interval bisected (in log S) until linear interpolation in S, which is what OpenFOAM's
//! `table` Function1 does (TableBase::value, `interpolationScheme linear`), is within 0.25 % of
//! the law at nine points inside it; refinement only adds points at kinks (the critical shear
//! rate of bi-viscosity and cap), a smooth law needs none. Linear interpolation of
//! tau_B / S between S and r S errs by at most sqrt(r) + 1/sqrt(r) - 2 (at their geometric mean),
//! 0.21 % for r = 10^(1/25). Above 1e6 1/s OpenFOAM clamps to the last value (`outOfBounds
//! clamp`); strain rates are >= 0, so the first point at 0 leaves nothing below the table.

use isph::rheology::{Law, Regularisation};
use std::fmt::Write as _;

/// Smallest and largest positive strain rate of the table [1/s].
pub const TABLE_MIN_STRAIN_RATE_1_S: f64 = 1e-6;
pub const TABLE_MAX_STRAIN_RATE_1_S: f64 = 1e6;
/// Log-spaced points per decade before refinement.
pub const TABLE_POINTS_PER_DECADE: u32 = 25;
/// Largest relative error of the interpolated table at the checks inside an interval.
pub const TABLE_REFINE_TOLERANCE: f64 = 2.5e-3;
/// The range over which the table is promised (and tested) to follow the law within 1 % [1/s].
pub const TABLE_CHECKED_RANGE_1_S: (f64, f64) = (1e-3, 1e3);

/// Kinematic viscosity of `law` in a liquid of density `rho` [kg/m^3] at strain rate `sr` [1/s]
/// [m^2/s].
pub fn kinematic(law: &Law, rho: f64, sr: f64) -> f64 {
    law.apparent_viscosity(sr) / rho
}

/// The table (strain rate [1/s], nu [m^2/s]) of `law` for density `rho`, strain rates increasing.
pub fn law_table(law: &Law, rho: f64) -> Vec<(f64, f64)> {
    let decades = (TABLE_MAX_STRAIN_RATE_1_S / TABLE_MIN_STRAIN_RATE_1_S).log10().round() as u32;
    let n = decades * TABLE_POINTS_PER_DECADE;
    let lo = TABLE_MIN_STRAIN_RATE_1_S.log10();
    let base: Vec<f64> = (0..=n)
        .map(|k| match k {
            0 => TABLE_MIN_STRAIN_RATE_1_S,
            k if k == n => TABLE_MAX_STRAIN_RATE_1_S,
            k => 10f64.powf(lo + k as f64 / TABLE_POINTS_PER_DECADE as f64),
        })
        .collect();
    let nu = |s: f64| kinematic(law, rho, s);
    let mut out = vec![(0.0, nu(0.0))];
    for w in base.windows(2) {
        refine(&nu, w[0], w[1], 0, &mut out);
    }
    out.push((TABLE_MAX_STRAIN_RATE_1_S, nu(TABLE_MAX_STRAIN_RATE_1_S)));
    out
}

/// Pushes (a, nu(a)) and the points that [a, b) needs for linear interpolation to stay within
/// `TABLE_REFINE_TOLERANCE` of nu (checked at nine log-spaced points inside).
fn refine(nu: &impl Fn(f64) -> f64, a: f64, b: f64, depth: u32, out: &mut Vec<(f64, f64)>) {
    let (fa, fb) = (nu(a), nu(b));
    let off = (1..10).any(|i| {
        let x = a * (b / a).powf(i as f64 / 10.0);
        let exact = nu(x);
        let linear = fa + (fb - fa) * (x - a) / (b - a);
        (linear - exact).abs() > TABLE_REFINE_TOLERANCE * exact.abs()
    });
    // 40 halvings of a 1/25 decade reach a relative width of 1e-13: any kink is resolved by then
    if off && depth < 40 {
        let m = (a * b).sqrt();
        refine(nu, a, m, depth + 1, out);
        refine(nu, m, b, depth + 1, out);
    } else {
        out.push((a, fa));
    }
}

/// OpenFOAM's `table` Function1 at `x`: linear interpolation between the points, the first or
/// last value outside them (`outOfBounds clamp`), as Foam::Function1Types::TableBase::value
/// with linearInterpolationWeights.
pub fn interpolate(table: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (table[0], table[table.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    // the last point below x (findLower), then its right neighbour
    let i = table.partition_point(|p| p.0 < x) - 1;
    let (a, b) = (table[i], table[i + 1]);
    let t = (x - a.0) / (b.0 - a.0);
    (1.0 - t) * a.1 + t * b.1
}

/// A number as OpenFOAM reads it back exactly (Rust's shortest round-trip form).
fn number(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:e}")
    }
}

/// The `strainRateFunction` entries of a liquid's dictionary for `table`.
pub fn strain_rate_function(table: &[(f64, f64)]) -> String {
    let mut s = String::from(
        "    // the scene's law, nu(S) = mu(S) / rho [m^2/s] at strain rate S = sqrt(2) |symm(grad U)| [1/s],\n    \
         // isph's shear rate of Eq. (26); interpolated linearly, clamped above the last point\n    \
         transportModel strainRateFunction;\n    strainRateFunctionCoeffs\n    {\n        outOfBounds clamp;\n        \
         interpolationScheme linear;\n        function table\n        (\n",
    );
    for &(x, y) in table {
        let _ = writeln!(s, "            ({} {})", number(x), number(y));
    }
    s.push_str("        );\n    }\n");
    s
}

/// What a law is, for summary.json: its model, parameters and regularisation.
pub fn describe(law: &Law) -> String {
    let reg = |r: Regularisation| match r {
        Regularisation::Papanastasiou { m_s } => format!("papanastasiou m = {m_s} s"),
        Regularisation::BiViscosity { ratio } => format!("bi_viscosity ratio = {ratio}"),
        Regularisation::Cap { max_viscosity_pa_s } => format!("cap {max_viscosity_pa_s} Pa s"),
    };
    match *law {
        Law::Newtonian { mu_pa_s } => format!("newtonian mu = {mu_pa_s} Pa s"),
        Law::PowerLaw { k, n, reg: r } => format!("power_law K = {k} Pa s^n, n = {n}, {}", reg(r)),
        Law::HerschelBulkley {
            tau_b,
            k,
            n: 1.0,
            reg: r,
        } => format!("bingham tau_B = {tau_b} Pa, mu_B = {k} Pa s, {}", reg(r)),
        Law::HerschelBulkley { tau_b, k, n, reg: r } => {
            format!(
                "herschel_bulkley tau_B = {tau_b} Pa, K = {k} Pa s^n, n = {n}, {}",
                reg(r)
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The (S, nu) pairs of a written `function table (...)`, parsed back from the text.
    fn parse(text: &str) -> Vec<(f64, f64)> {
        let from = text.find("function table").unwrap();
        text[from..]
            .lines()
            .skip(2)
            .take_while(|l| l.trim() != ");")
            .map(|l| {
                let v: Vec<f64> = l
                    .trim()
                    .trim_matches(|c| c == '(' || c == ')')
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect();
                (v[0], v[1])
            })
            .collect()
    }

    /// The largest relative error of the written table of `law` against the law over the checked
    /// range, on 20,000 log-spaced strain rates and the `extra` ones; and the table's length.
    fn worst(law: Law, rho: f64, extra: &[f64]) -> (f64, usize) {
        let table = parse(&strain_rate_function(&law_table(&law, rho)));
        assert_eq!(table, law_table(&law, rho), "the text holds the table exactly");
        assert!(table.windows(2).all(|w| w[1].0 > w[0].0), "strictly increasing");
        let (lo, hi) = TABLE_CHECKED_RANGE_1_S;
        let n = 20_000;
        let rates = (0..=n)
            .map(|k| lo * (hi / lo).powf(k as f64 / n as f64))
            .chain(extra.iter().copied());
        let mut e = 0.0f64;
        for s in rates {
            let exact = kinematic(&law, rho, s);
            e = e.max((interpolate(&table, s) - exact).abs() / exact);
        }
        (e, table.len())
    }

    const RHO: f64 = 1200.0;

    #[test]
    fn the_table_follows_papanastasiou_herschel_bulkley_within_1_percent() {
        // the paper's mud (Table 1) with the shipped m = 100 s, and a sharper m = 1e4 s
        for m_s in [100.0, 1e4] {
            let law = Law::HerschelBulkley {
                tau_b: 25.0,
                k: 0.07,
                n: 0.5,
                reg: Regularisation::Papanastasiou { m_s },
            };
            let (e, points) = worst(law, RHO, &[]);
            eprintln!(
                "Papanastasiou HB m = {m_s} s: {points} points, max error {:.4} %",
                100.0 * e
            );
            assert!(e < 0.01, "m = {m_s} s: {e}");
            assert!(e < TABLE_REFINE_TOLERANCE * 1.5, "m = {m_s} s: {e}");
        }
    }

    #[test]
    fn the_table_follows_bingham_and_its_kinks_within_1_percent() {
        // kinks mid-way between table points (0.125 and 0.02 1/s) as well as near one (0.1 1/s)
        for reg in [
            Regularisation::Papanastasiou { m_s: 100.0 },
            Regularisation::BiViscosity { ratio: 800.0 },
            Regularisation::BiViscosity { ratio: 1000.0 },
            Regularisation::Cap {
                max_viscosity_pa_s: 500.0,
            },
        ] {
            let law = Law::HerschelBulkley {
                tau_b: 10.0,
                k: 0.1,
                n: 1.0,
                reg,
            };
            // the critical shear rate where the branches meet: tau_B / (mu_r - mu_B)
            let kink = match reg {
                Regularisation::BiViscosity { ratio } => 10.0 / (ratio * 0.1 - 0.1),
                Regularisation::Cap { max_viscosity_pa_s } => 10.0 / (max_viscosity_pa_s - 0.1),
                Regularisation::Papanastasiou { .. } => 1.0,
            };
            let (e, points) = worst(law, RHO, &[kink, kink * (1.0 + 1e-9), kink * (1.0 - 1e-9)]);
            eprintln!("Bingham {reg:?}: {points} points, max error {:.4} %", 100.0 * e);
            assert!(e < 0.01, "{reg:?}: {e}");
        }
    }

    #[test]
    fn the_table_follows_power_laws_within_1_percent() {
        for (n, reg) in [
            (0.5, Regularisation::Papanastasiou { m_s: 100.0 }),
            (
                0.3,
                Regularisation::Cap {
                    max_viscosity_pa_s: 5.0,
                },
            ),
            (0.3, Regularisation::BiViscosity { ratio: 1e3 }),
            // shear-thickening: nu(0) = 0, which the table holds and OpenFOAM's powerLaw cannot
            (1.5, Regularisation::Papanastasiou { m_s: 100.0 }),
        ] {
            let law = Law::PowerLaw { k: 0.07, n, reg };
            let (e, points) = worst(law, 1000.0, &[]);
            eprintln!(
                "power law n = {n} {reg:?}: {points} points, max error {:.4} %",
                100.0 * e
            );
            assert!(e < 0.01, "n = {n} {reg:?}: {e}");
        }
    }

    #[test]
    fn the_table_is_the_law_at_rest_and_clamped_above() {
        let law = Law::HerschelBulkley {
            tau_b: 25.0,
            k: 0.07,
            n: 0.5,
            reg: Regularisation::Papanastasiou { m_s: 100.0 },
        };
        let t = law_table(&law, RHO);
        // at rest: the Papanastasiou plateau (tau_B m + K m^(1-n)) / rho = 2.0839 m^2/s
        assert_eq!(t[0], (0.0, (2500.0 + 0.7) / RHO));
        assert_eq!(interpolate(&t, 0.0), t[0].1);
        assert_eq!(t[1].0, TABLE_MIN_STRAIN_RATE_1_S);
        assert_eq!(t.last().unwrap().0, TABLE_MAX_STRAIN_RATE_1_S);
        assert_eq!(interpolate(&t, 1e9), t.last().unwrap().1);
        // a smooth law needs no refinement: 12 decades of 25 points, their end and 0
        assert_eq!(t.len(), 12 * 25 + 2);
        let text = strain_rate_function(&t);
        assert!(text.contains("transportModel strainRateFunction;"));
        assert!(text.contains("outOfBounds clamp;") && text.contains("interpolationScheme linear;"));
        assert!(text.contains("(0 2.0839166666666666e0)"), "{}", &text[..600]);
        assert_eq!(
            describe(&law),
            "herschel_bulkley tau_B = 25 Pa, K = 0.07 Pa s^n, n = 0.5, papanastasiou m = 100 s"
        );
    }
}
