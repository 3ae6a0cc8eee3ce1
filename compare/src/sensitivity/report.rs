//! `sensitivity.csv`, the tornado figure and `sensitivity.md`, with the ISPH-VOF difference
//! expressed as the parameter change that would move ISPH as far.

use super::analysis::{surface_rms, Row, FRONT, RUNOUT, SURFACE_SHIFT, VOF_FRONT};
use super::{Options, Prepared};
use crate::front::{interpolate, read_front};
use crate::table::err;
use crate::CompareError;
use polars::prelude::*;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Writes `rows` as `sensitivity.csv`: parameter,factor,quantity,t_s,value,elasticity (empty
/// where undefined).
pub fn write_csv(rows: &[Row], path: &Path) -> Result<(), CompareError> {
    let mut df = df!(
        "parameter" => rows.iter().map(|r| r.parameter.as_str()).collect::<Vec<_>>(),
        "factor" => rows.iter().map(|r| r.factor).collect::<Vec<_>>(),
        "quantity" => rows.iter().map(|r| r.quantity).collect::<Vec<_>>(),
        "t_s" => rows.iter().map(|r| r.t_s).collect::<Vec<_>>(),
        "value" => rows.iter().map(|r| r.value).collect::<Vec<_>>(),
        "elasticity" => rows.iter().map(|r| r.elasticity).collect::<Vec<_>>(),
    )
    .map_err(err)?;
    crate::table::write_csv(&mut df, path)
}

/// The VOF base result the ISPH base run is compared with, at the last output time.
#[derive(Debug, Clone)]
pub struct Reference {
    /// "live", "committed", or why there is none.
    pub source: String,
    pub t_s: f64,
    pub isph_front_m: Option<f64>,
    pub vof_front_m: Option<f64>,
    /// RMS of eta_ISPH - eta_VOF [m].
    pub surface_rms_m: Option<f64>,
}

/// The ISPH base run against the VOF base: the live run, or the committed reference.
pub fn vof_reference(
    opts: &Options,
    p: &Prepared,
    runs: &Path,
    isph: &super::analysis::RunResult,
    times: &[f64],
) -> Reference {
    let t = *times.last().expect("a study has an end time");
    let dir: Result<(PathBuf, &str), String> = if p.vof_live {
        Ok((runs.join("vof").join("base"), "live"))
    } else {
        crate::vof::vof_result(&p.base, &opts.data, &p.out, crate::vof::VofMode::Committed, opts.np)
            .map(|r| (r.dir, "committed"))
            .map_err(|e| e.to_string())
    };
    match dir {
        Ok((dir, source)) => Reference {
            source: format!("{source} ({})", dir.display()),
            t_s: t,
            isph_front_m: isph.front_at(t),
            vof_front_m: read_front(&dir).ok().and_then(|f| interpolate(&f, t)),
            surface_rms_m: surface_rms(&isph.dir, &dir, t),
        },
        Err(why) => Reference {
            source: format!("none: {why}"),
            t_s: t,
            isph_front_m: isph.front_at(t),
            vof_front_m: None,
            surface_rms_m: None,
        },
    }
}

/// The base row's elasticity of `quantity` at `t` for `parameter`.
fn base_elasticity(rows: &[Row], parameter: &str, quantity: &str, t: Option<f64>) -> Option<f64> {
    rows.iter()
        .find(|r| r.parameter == parameter && r.quantity == quantity && r.factor == 1.0 && (t.is_none() || r.t_s == t))
        .and_then(|r| r.elasticity)
}

/// The tornado figure of the front elasticities at the last output time.
pub fn tornado(p: &Prepared, rows: &[Row], times: &[f64]) -> Result<Vec<PathBuf>, CompareError> {
    let t = times.last().copied();
    let bars: Vec<(String, f64)> = p
        .parameters
        .iter()
        .map(|(v, _)| {
            let e = base_elasticity(rows, &v.path, FRONT, t).unwrap_or(f64::NAN);
            (v.path.clone(), e)
        })
        .collect();
    crate::plot::tornado_chart(
        &p.out.join("tornado"),
        &format!(
            "{}: front elasticity d ln x_front / d ln p at t = {} s",
            p.base.name,
            t.unwrap_or(f64::NAN)
        ),
        "elasticity (central difference)",
        &bars,
    )
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// Below this |elasticity| a parameter is taken not to move the front (a front held by a wall,
/// or a parameter without effect): no equivalent change is stated.
const MIN_ELASTICITY: f64 = 1e-3;

/// The parameter change that by elasticity `e` moves ISPH's front from `isph` to `vof`:
/// exp(ln(vof / isph) / e) - 1.
pub fn equivalent_change(isph: f64, vof: f64, e: f64) -> Option<f64> {
    let c = ((vof / isph).ln() / e).exp() - 1.0;
    (c.is_finite() && isph > 0.0 && vof > 0.0 && e != 0.0).then_some(c)
}

/// The sentences comparing the ISPH-VOF difference with each parameter's spread.
fn comparison(p: &Prepared, rows: &[Row], r: &Reference) -> String {
    let mut s = String::new();
    let t = Some(r.t_s);
    let _ = writeln!(s, "VOF base: {}.\n", r.source);
    if let (Some(i), Some(v)) = (r.isph_front_m, r.vof_front_m) {
        let _ = writeln!(
            s,
            "At t = {} s the ISPH front is at {i:.4} m and the VOF's at {v:.4} m: ISPH - VOF = {:.1} mm \
             ({:+.2} % of the VOF's).\n",
            r.t_s,
            (i - v) * 1e3,
            (i / v - 1.0) * 100.0
        );
        for (vary, _) in &p.parameters {
            let Some(e) = base_elasticity(rows, &vary.path, FRONT, t) else {
                continue;
            };
            if e.abs() < MIN_ELASTICITY {
                let _ = writeln!(
                    s,
                    "- `{}` does not move the front (elasticity {e:.1e}): no change of it explains the difference",
                    vary.path
                );
            } else if let Some(c) = equivalent_change(i, v, e) {
                let _ = writeln!(
                    s,
                    "- the {:.1} mm front difference equals a {:+.1} % change of `{}` (front elasticity {e:.3}: \
                     moving the ISPH front to the VOF's takes `{}` x {:.3})",
                    (i - v).abs() * 1e3,
                    c * 100.0,
                    vary.path,
                    vary.path,
                    1.0 + c
                );
            }
        }
    } else {
        let _ = writeln!(s, "No front of both solvers at t = {} s to compare.", r.t_s);
    }
    if let Some(rms) = r.surface_rms_m {
        let _ = writeln!(
            s,
            "\nThe free surfaces at t = {} s differ by RMS {:.2} mm (ISPH base against the VOF base).\n",
            r.t_s,
            rms * 1e3
        );
        for (vary, _) in &p.parameters {
            let Some(rate) = base_elasticity(rows, &vary.path, SURFACE_SHIFT, t) else {
                continue;
            };
            let c = (rms / rate).exp() - 1.0;
            if c.is_finite() && rate > 0.0 {
                let _ = writeln!(
                    s,
                    "- an RMS shift of {:.2} mm is what a change of about {:.0} % of `{}` makes of the ISPH \
                     surface ({:.2} mm per unit ln factor; the sign is not given by an RMS)",
                    rms * 1e3,
                    c * 100.0,
                    vary.path,
                    rate * 1e3
                );
            }
        }
    } else {
        let _ = writeln!(s, "\nNo surface of both solvers at t = {} s to compare.", r.t_s);
    }
    s
}

/// The shear rates of a run's fluid particles at one output time (its fields/ VTU).
#[derive(Debug, Clone, PartialEq)]
pub struct ShearRates {
    pub t_s: f64,
    /// Median over the fluid particles [1/s].
    pub median_1_s: f64,
    /// 90th percentile [1/s].
    pub p90_1_s: f64,
    /// Fraction of the fluid particles above 1 1/s.
    pub above_one: f64,
}

/// The shear rates of the run in `dir` at each of `times` that has a field file with
/// `shear_rate_1_s`.
pub fn shear_rates(dir: &Path, times: &[f64]) -> Vec<ShearRates> {
    times
        .iter()
        .filter_map(|&t| {
            let f = crate::fields::read_particles(&dir.join("fields").join(format!("t_{t:.4}.vtu"))).ok()?;
            let mut g: Vec<f64> = f
                .scalars
                .get("shear_rate_1_s")?
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .collect();
            if g.is_empty() {
                return None;
            }
            g.sort_by(f64::total_cmp);
            let at = |q: f64| g[((g.len() - 1) as f64 * q).round() as usize];
            Some(ShearRates {
                t_s: t,
                median_1_s: at(0.5),
                p90_1_s: at(0.9),
                above_one: g.iter().filter(|&&x| x > 1.0).count() as f64 / g.len() as f64,
            })
        })
        .collect()
}

/// The section on the base run's shear rates, which set the sign of the index's elasticity.
fn shear_section(p: &Prepared, rates: &[ShearRates]) -> String {
    let mut s = String::new();
    if rates.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "
## Shear rates of the base run
"
    );
    let law = match p.base.fluid.rheology {
        isph::scene::Rheology::HerschelBulkley {
            yield_stress_pa,
            consistency_pa_sn,
            index,
            ..
        } => Some((yield_stress_pa, consistency_pa_sn, index)),
        _ => None,
    };
    if let Some((tau, k, n)) = law {
        let _ = writeln!(
            s,
            "Herschel-Bulkley tau = tau_B + K gamma_dot^n with tau_B = {tau} Pa, K = {k} Pa s^n, n = {n}: \
             d(K gamma_dot^n)/dn = K gamma_dot^n ln(gamma_dot), so a larger n stiffens the mud where \
             gamma_dot > 1 1/s (a shorter front: a negative elasticity) and softens it where gamma_dot < 1 1/s. \
             The fluid particles' shear rates (`shear_rate_1_s` of fields/):\n"
        );
    }
    let _ = writeln!(
        s,
        "| t [s] | median [1/s] | 90th percentile [1/s] | fraction > 1 1/s | K gamma_dot^n at the median [Pa] |"
    );
    let _ = writeln!(s, "|---:|---:|---:|---:|---:|");
    for r in rates {
        let viscous = law.map_or(f64::NAN, |(_, k, n)| k * r.median_1_s.powf(n));
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.2} | {:.4} |",
            r.t_s, r.median_1_s, r.p90_1_s, r.above_one, viscous
        );
    }
    s
}

/// `sensitivity.md`.
pub fn markdown(
    opts: &Options,
    p: &Prepared,
    rows: &[Row],
    times: &[f64],
    reference: &Reference,
    shear: &[ShearRates],
    figures: &[PathBuf],
) -> String {
    let mut s = String::new();
    let b = &p.base;
    let _ = writeln!(s, "# Sensitivity of {}\n", b.name);
    let _ = writeln!(
        s,
        "Scene `{}` at dx = {} m to t = {} s, {} ISPH runs (the base and one per factor, each parameter \
         varied alone){}.\n",
        opts.scene.display(),
        b.numerics.dx_m,
        b.numerics.t_end_s,
        p.variants.len(),
        if p.vof_live {
            format!(
                " and as many interFoam runs at {} m cells",
                b.vof.as_ref().map_or(f64::NAN, |v| v.cell_m)
            )
        } else {
            String::new()
        }
    );
    if !p.vof_live {
        let _ = writeln!(
            s,
            "VOF variations: not available (`--vof {}`): only the committed base reference exists, so the \
             VOF enters as the base comparison below only. `--vof live` runs interFoam for every variant.\n",
            match opts.vof {
                crate::vof::VofMode::Committed => "committed",
                crate::vof::VofMode::Auto => "auto, interFoam not on PATH",
                crate::vof::VofMode::Live => "live",
            }
        );
    }
    let header: Vec<String> = times.iter().map(|t| format!("front at {t} s")).collect();
    let runout = b.output.arrest.is_some();
    let _ = writeln!(
        s,
        "Elasticities d ln q / d ln p (central difference over the factors nearest 1; one-sided against \
         the base when all factors are on one side), and the surface shift per unit ln factor [mm]:\n"
    );
    let _ = writeln!(
        s,
        "| parameter | base value | factors | {} |{} surface shift at {} s [mm] |",
        header.join(" | "),
        if runout { " runout |" } else { "" },
        times.last().copied().unwrap_or(f64::NAN)
    );
    let _ = writeln!(
        s,
        "|---|---:|---|{}{}---:|",
        "---:|".repeat(times.len()),
        if runout { "---:|" } else { "" }
    );
    for (v, base_value) in &p.parameters {
        let fronts: Vec<String> = times
            .iter()
            .map(|&t| num(base_elasticity(rows, &v.path, FRONT, Some(t)), 3))
            .collect();
        let factors: Vec<String> = v.factors.iter().map(|f| f.to_string()).collect();
        let shift = base_elasticity(rows, &v.path, SURFACE_SHIFT, times.last().copied()).map(|x| x * 1e3);
        let _ = writeln!(
            s,
            "| `{}` | {base_value} | {} | {} |{} {} |",
            v.path,
            factors.join(", "),
            fronts.join(" | "),
            if runout {
                format!(" {} |", num(base_elasticity(rows, &v.path, RUNOUT, None), 3))
            } else {
                String::new()
            },
            num(shift, 2)
        );
    }
    if p.vof_live {
        let _ = writeln!(s, "\nVOF front elasticities at the last output time:\n");
        for (v, _) in &p.parameters {
            let e = base_elasticity(rows, &v.path, VOF_FRONT, times.last().copied());
            let _ = writeln!(s, "- `{}`: {}", v.path, num(e, 3));
        }
    }
    let _ = writeln!(s, "\n## ISPH-VOF difference against the rheology's spread\n");
    s.push_str(&comparison(p, rows, reference));
    s.push_str(&shear_section(p, shear));
    let _ = writeln!(s, "\n## Figures\n");
    for f in figures.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let _ = writeln!(s, "![{name}]({name})");
    }
    let _ = writeln!(
        s,
        "\nEvery value, the varied rows' one-sided elasticities and the runout's arrest times are in \
         `sensitivity.csv` (columns parameter,factor,quantity,t_s,value,elasticity; `compare::sensitivity::analysis` \
         defines them)."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_equivalent_change_moves_the_front_by_the_difference() {
        // E = -0.2: a 2 % shorter front needs (0.98)^(1/-0.2) - 1 = +10.6 % of the parameter
        let c = equivalent_change(1.0, 0.98, -0.2).unwrap();
        assert!((c - (0.98f64.ln() / -0.2).exp_m1()).abs() < 1e-12);
        assert!(c > 0.10 && c < 0.11, "{c}");
        assert_eq!(equivalent_change(1.0, 0.98, 0.0), None);
        assert_eq!(equivalent_change(-1.0, 0.98, 0.3), None);
    }
}
