//! The rows of `sensitivity.csv`, from the finished run directories, and the elasticities.
//!
//! Elasticity of a quantity q to a parameter p: E = d ln q / d ln p. A varied row (factor f)
//! holds the one-sided secant (ln q_f - ln q_1) / ln f against the base run; the base row
//! (factor 1) holds the study's estimate, the central difference (ln q_hi - ln q_lo) /
//! (ln f_hi - ln f_lo) over the factors nearest 1 below (f_lo) and above (f_hi), or the
//! one-sided secant of the factor nearest 1 if every factor is on one side. Empty where q is
//! not positive or not defined (no front, no arrest).
//!
//! The free-surface shift: the RMS of eta_f - eta_1 (the varied run's surface elevation minus
//! the base run's, on a 1 mm grid over the x both cover, `profile::height_difference`) [m].
//! Its "elasticity" is the shift per unit ln factor [m]: RMS_f / |ln f| on a varied row, and
//! (RMS_lo + RMS_hi) / (ln f_hi - ln f_lo) on the base row (for a surface that moves in
//! proportion to ln f, both give its rate).

use crate::front::{interpolate, read_front};
use crate::profile::{height_difference, read_surface};
use std::path::{Path, PathBuf};

/// The quantities, in the order of the table.
pub const FRONT: &str = "front_m";
pub const RUNOUT: &str = "runout_m";
pub const SURFACE_SHIFT: &str = "surface_rms_shift_m";
pub const VOF_FRONT: &str = "vof_front_m";
pub const VOF_SURFACE_SHIFT: &str = "vof_surface_rms_shift_m";

/// One row of `sensitivity.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub parameter: String,
    pub factor: f64,
    pub quantity: &'static str,
    /// The time of the value [s]: an output time; for the runout, the run's arrest time.
    pub t_s: Option<f64>,
    pub value: Option<f64>,
    pub elasticity: Option<f64>,
}

/// What one finished run gives.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub dir: PathBuf,
    /// front.csv: (t [s], x_front [m]).
    pub front: Vec<(f64, f64)>,
    pub runout_m: Option<f64>,
    pub arrest_time_s: Option<f64>,
}

impl RunResult {
    /// The run in `dir` (front.csv and summary.json); with `made_for`, an isph run must have
    /// been made at that scene's spacing and end time (a gathered directory of another study
    /// is refused, not compared).
    pub fn read(dir: &Path, made_for: Option<&isph::Scene>) -> Result<RunResult, crate::CompareError> {
        let summary = crate::jobs::finished_summary(dir)?;
        if let Some(scene) = made_for {
            let n = &scene.numerics;
            let same = |key: &str, want: f64| summary[key].as_f64().is_some_and(|v| (v - want).abs() <= 1e-9 * want);
            if !same("dx_m", n.dx_m) || !same("t_end_s", n.t_end_s) {
                return Err(crate::CompareError::BadInput(format!(
                    "--gather: the run in {} was made at dx = {} m to t = {} s, the study asks dx = {} m to {} s",
                    dir.display(),
                    summary["dx_m"],
                    summary["t_end_s"],
                    n.dx_m,
                    n.t_end_s
                )));
            }
        }
        Ok(RunResult {
            dir: dir.to_path_buf(),
            front: read_front(dir)?,
            runout_m: summary["runout_m"].as_f64(),
            arrest_time_s: summary["arrest_time_s"].as_f64(),
        })
    }

    /// The front at `t` [m]: front.csv interpolated; after a run that stopped at arrest, its
    /// last front.
    pub fn front_at(&self, t: f64) -> Option<f64> {
        interpolate(&self.front, t).or_else(|| {
            let last = self.front.last()?;
            (self.arrest_time_s.is_some() && t > last.0).then_some(last.1)
        })
    }
}

/// RMS of the surface elevation of run `a` minus run `b` at `t` [m] (None without both
/// surfaces or without common points).
pub fn surface_rms(a: &Path, b: &Path, t: f64) -> Option<f64> {
    let la = read_surface(a, t).ok()?;
    let lb = read_surface(b, t).ok()?;
    let xs = la.iter().chain(&lb).flatten().map(|p| p.0);
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
    let d = height_difference(&la, &lb, lo, hi, crate::gate::PROFILE_STEP_M);
    d.rms_m.is_finite().then_some(d.rms_m)
}

/// The factors nearest 1 below and above, of an ascending list without 1.
fn nearest(factors: &[f64]) -> (Option<usize>, Option<usize>) {
    (
        factors.iter().rposition(|&f| f < 1.0),
        factors.iter().position(|&f| f > 1.0),
    )
}

fn ln_ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite() => Some((a / b).ln()),
        _ => None,
    }
}

/// Elasticities of a quantity with base value `base` and values `q[k]` at `factors[k]`
/// (ascending, no 1): the base row's (central or one-sided) and each varied row's secant.
pub fn elasticities(factors: &[f64], base: Option<f64>, q: &[Option<f64>]) -> (Option<f64>, Vec<Option<f64>>) {
    let secant: Vec<Option<f64>> = factors
        .iter()
        .zip(q)
        .map(|(f, &v)| ln_ratio(v, base).map(|l| l / f.ln()))
        .collect();
    let central = match nearest(factors) {
        (Some(lo), Some(hi)) => ln_ratio(q[hi], q[lo]).map(|l| l / (factors[hi] / factors[lo]).ln()),
        (Some(k), None) | (None, Some(k)) => secant[k],
        (None, None) => None,
    };
    (central, secant)
}

/// The shift per unit ln factor of the surface RMS shifts `rms[k]` at `factors[k]`: the base
/// row's and each varied row's (module doc).
pub fn shift_rates(factors: &[f64], rms: &[Option<f64>]) -> (Option<f64>, Vec<Option<f64>>) {
    let per: Vec<Option<f64>> = factors
        .iter()
        .zip(rms)
        .map(|(f, r)| r.map(|r| r / f.ln().abs()))
        .collect();
    let base = match nearest(factors) {
        (Some(lo), Some(hi)) => match (rms[lo], rms[hi]) {
            (Some(a), Some(b)) => Some((a + b) / (factors[hi] / factors[lo]).ln()),
            _ => None,
        },
        (Some(k), None) | (None, Some(k)) => per[k],
        (None, None) => None,
    };
    (base, per)
}

/// The base row's and the varied rows' elasticities.
type Rates = (Option<f64>, Vec<Option<f64>>);

/// The rows of one parameter and one solver's runs: `base` and `runs[k]` at `factors[k]`, at
/// the output `times`; `vof` names the quantities of the VOF's runs; `runout` with
/// `output.arrest`.
pub fn parameter_rows(
    parameter: &str,
    factors: &[f64],
    base: &RunResult,
    runs: &[&RunResult],
    times: &[f64],
    vof: bool,
    runout: bool,
) -> Vec<Row> {
    let mut rows = Vec::new();
    let push = |rows: &mut Vec<Row>, quantity, t: Option<f64>, base_value, values: &[Option<f64>], rates: Rates| {
        let mut all: Vec<(f64, Option<f64>, Option<f64>)> = factors
            .iter()
            .enumerate()
            .map(|(k, &f)| (f, values[k], rates.1[k]))
            .collect();
        all.push((1.0, base_value, rates.0));
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (factor, value, elasticity) in all {
            rows.push(Row {
                parameter: parameter.to_string(),
                factor,
                quantity,
                t_s: t,
                value,
                elasticity,
            });
        }
    };
    let (front_q, shift_q) = if vof {
        (VOF_FRONT, VOF_SURFACE_SHIFT)
    } else {
        (FRONT, SURFACE_SHIFT)
    };
    for &t in times {
        let q: Vec<Option<f64>> = runs.iter().map(|r| r.front_at(t)).collect();
        let b = base.front_at(t);
        push(&mut rows, front_q, Some(t), b, &q, elasticities(factors, b, &q));
    }
    if runout && !vof {
        // the time column of a runout is each run's arrest time; the base's on the base row
        let q: Vec<Option<f64>> = runs.iter().map(|r| r.runout_m).collect();
        let e = elasticities(factors, base.runout_m, &q);
        let mut all: Vec<(f64, &RunResult, Option<f64>)> = factors
            .iter()
            .zip(runs)
            .zip(&e.1)
            .map(|((&f, r), &x)| (f, *r, x))
            .collect();
        all.push((1.0, base, e.0));
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (factor, r, elasticity) in all {
            rows.push(Row {
                parameter: parameter.to_string(),
                factor,
                quantity: RUNOUT,
                t_s: r.arrest_time_s,
                value: r.runout_m,
                elasticity,
            });
        }
    }
    for &t in times {
        let rms: Vec<Option<f64>> = runs.iter().map(|r| surface_rms(&r.dir, &base.dir, t)).collect();
        let b = read_surface(&base.dir, t).ok().map(|_| 0.0);
        push(&mut rows, shift_q, Some(t), b, &rms, shift_rates(factors, &rms));
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elasticity_of_a_power_law_is_its_exponent() {
        // q = 2 p^-0.7 at p = 0.8, 1, 1.25: every estimate is -0.7
        let q = |f: f64| Some(2.0 * f.powf(-0.7));
        let factors = [0.8, 1.25];
        let (central, secant) = elasticities(&factors, q(1.0), &[q(0.8), q(1.25)]);
        assert!((central.unwrap() + 0.7).abs() < 1e-12, "{central:?}");
        assert!(secant.iter().all(|s| (s.unwrap() + 0.7).abs() < 1e-12), "{secant:?}");
        // a curved q: the central difference is the secant across the two nearest factors
        let c = |f: f64| Some(f * f + f);
        let (central, _) = elasticities(&[0.5, 0.9, 1.1, 2.0], c(1.0), &[c(0.5), c(0.9), c(1.1), c(2.0)]);
        let want = (c(1.1).unwrap() / c(0.9).unwrap()).ln() / (1.1f64 / 0.9).ln();
        assert!((central.unwrap() - want).abs() < 1e-12);
        // one side only: the nearest factor's secant against the base
        let (one, secant) = elasticities(&[1.1, 1.5], c(1.0), &[c(1.1), c(1.5)]);
        assert_eq!(one, secant[0]);
        assert!((one.unwrap() - (2.31f64 / 2.0).ln() / 1.1f64.ln()).abs() < 1e-12);
        // no value, no elasticity
        let (none, secant) = elasticities(&factors, None, &[q(0.8), None]);
        assert_eq!((none, secant), (None, vec![None, None]));
    }

    #[test]
    fn the_surface_shift_rate_is_per_unit_ln_factor() {
        // a surface that moves 10 mm per unit ln f
        let factors = [0.8, 1.25];
        let rms: Vec<Option<f64>> = factors.iter().map(|f: &f64| Some(0.01 * f.ln().abs())).collect();
        let (base, per) = shift_rates(&factors, &rms);
        assert!((base.unwrap() - 0.01).abs() < 1e-15);
        assert!(per.iter().all(|p| (p.unwrap() - 0.01).abs() < 1e-15));
        let (one, _) = shift_rates(&[0.5], &[Some(0.02)]);
        assert!((one.unwrap() - 0.02 / 2f64.ln()).abs() < 1e-15);
    }
}
