//! Front-position histories and their errors against references.

use crate::data::Dataset;
use crate::CompareError;
use std::path::Path;

/// A front history (t [s], x_front [m]) from a run directory's `front.csv`.
pub fn read_front(run_dir: &Path) -> Result<Vec<(f64, f64)>, CompareError> {
    let d = Dataset::read(&run_dir.join("front.csv"))?;
    Ok(d.rows.iter().map(|r| (r[0], r[1])).collect())
}

/// Linear interpolation in a series sorted by its first value; None outside its range.
pub fn interpolate(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = series.iter().position(|&(x, _)| x >= t)?;
    if k == 0 {
        return (series[0].0 == t).then_some(series[0].1);
    }
    let (x0, y0) = series[k - 1];
    let (x1, y1) = series[k];
    Some(y0 + (y1 - y0) * (t - x0) / (x1 - x0))
}

/// One comparison point: the reference value at T and the simulated one.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FrontError {
    pub reference: String,
    /// Dimensionless time of the reference point.
    pub t_nondim: f64,
    pub z_reference: f64,
    pub z_simulated: f64,
    /// (z_simulated - z_reference) / z_reference.
    pub relative_error: f64,
}

/// Compares a dimensionless front history Z(T) with reference points in a window of T.
pub fn compare_points(
    name: &str,
    sim: &[(f64, f64)],
    reference: &[(f64, f64)],
    t_window: (f64, f64),
) -> Vec<FrontError> {
    reference
        .iter()
        .filter(|(t, _)| *t >= t_window.0 && *t <= t_window.1)
        .filter_map(|&(t, z)| {
            interpolate(sim, t).map(|zs| FrontError {
                reference: name.to_string(),
                t_nondim: t,
                z_reference: z,
                z_simulated: zs,
                relative_error: (zs - z) / z,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_errors_on_a_known_line() {
        // Z = 1 + T against a reference shifted up by 10 %
        let sim: Vec<(f64, f64)> = (0..=10).map(|k| (k as f64 * 0.3, 1.0 + k as f64 * 0.3)).collect();
        assert!((interpolate(&sim, 0.45).unwrap() - 1.45).abs() < 1e-12);
        assert_eq!(interpolate(&sim, 4.0), None);
        let reference = vec![(0.5, 1.65), (1.0, 2.2), (5.0, 6.6)];
        let e = compare_points("ref", &sim, &reference, (0.0, 3.0));
        assert_eq!(e.len(), 2);
        for p in e {
            assert!((p.relative_error + 0.1 / 1.1).abs() < 1e-12, "{p:?}");
        }
    }
}
