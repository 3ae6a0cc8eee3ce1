//! Free-surface profiles: the 0.5 isolines both solvers write (`surface/t_<t>.csv`, columns
//! `x_m, y_m, polyline`), reduced to the elevation of the uppermost surface eta(x), and the RMS
//! difference of two profiles.
//!
//! eta(x) is the largest y at which any isoline crosses the vertical line through x (linear along
//! each segment), so air pockets below the surface and droplets are ignored only if they lie under
//! it; a vertical line that meets no isoline has no eta.

use crate::CompareError;
use std::path::Path;

/// Isolines of one surface file, each a list of (x, y) [m].
pub fn read_isolines(path: &Path) -> Result<Vec<Vec<(f64, f64)>>, CompareError> {
    let err = |message: String| CompareError::Read {
        path: path.display().to_string(),
        message,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| err(e.to_string()))?;
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| err(e.to_string()))?;
        let num = |k: usize| -> Result<f64, CompareError> {
            rec.get(k)
                .and_then(|v| v.trim().parse().ok())
                .ok_or_else(|| err(format!("row {:?}: column {k} is not a number", rec)))
        };
        let (x, y, id) = (num(0)?, num(1)?, num(2)? as usize);
        if lines.len() <= id {
            lines.resize(id + 1, Vec::new());
        }
        lines[id].push((x, y));
    }
    Ok(lines)
}

/// eta(x) [m] of the uppermost crossing at x, or None.
pub fn elevation(lines: &[Vec<(f64, f64)>], x: f64) -> Option<f64> {
    let mut top: Option<f64> = None;
    for l in lines {
        for s in l.windows(2) {
            let ((x0, y0), (x1, y1)) = (s[0], s[1]);
            if (x0 - x) * (x1 - x) > 0.0 || x0 == x1 {
                continue;
            }
            let y = y0 + (x - x0) / (x1 - x0) * (y1 - y0);
            top = Some(top.map_or(y, |t: f64| t.max(y)));
        }
    }
    top
}

/// eta on the grid x_min, x_min + step, ..., x_max; (x, NaN) where the surface is absent, so
/// that a plotted line breaks there.
pub fn profile(lines: &[Vec<(f64, f64)>], x_min: f64, x_max: f64, step: f64) -> Vec<(f64, f64)> {
    let n = ((x_max - x_min) / step).floor() as usize;
    (0..=n)
        .map(|k| {
            let x = x_min + k as f64 * step;
            (x, elevation(lines, x).unwrap_or(f64::NAN))
        })
        .collect()
}

/// RMS of eta_a - eta_b over the grid points where both are defined [m], and their number.
pub fn rms_difference(a: &[Vec<(f64, f64)>], b: &[Vec<(f64, f64)>], x_min: f64, x_max: f64, step: f64) -> (f64, usize) {
    let n = ((x_max - x_min) / step).floor() as usize;
    let (mut sum, mut count) = (0.0, 0usize);
    for k in 0..=n {
        let x = x_min + k as f64 * step;
        if let (Some(ya), Some(yb)) = (elevation(a, x), elevation(b, x)) {
            sum += (ya - yb).powi(2);
            count += 1;
        }
    }
    if count == 0 {
        (f64::NAN, 0)
    } else {
        ((sum / count as f64).sqrt(), count)
    }
}

/// RMS(eta_a - eta_b) at every `surface/t_<t>.csv` both directories have, over the x range
/// their isolines span together: (t [s], RMS [m], grid points).
pub fn compare_dirs(a: &Path, b: &Path, step: f64) -> Result<Vec<(f64, f64, usize)>, CompareError> {
    let dir = a.join("surface");
    let entries = std::fs::read_dir(&dir).map_err(|e| CompareError::Read {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut times: Vec<(f64, std::path::PathBuf)> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            let t: f64 = name.strip_prefix("t_")?.strip_suffix(".csv")?.parse().ok()?;
            Some((t, e.file_name().into()))
        })
        .filter(|(_, name)| b.join("surface").join(name).is_file())
        .collect();
    times.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    for (t, name) in times {
        let la = read_isolines(&a.join("surface").join(&name))?;
        let lb = read_isolines(&b.join("surface").join(&name))?;
        let xs = la.iter().chain(&lb).flatten().map(|p| p.0);
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
        let (rms, n) = rms_difference(&la, &lb, lo, hi, step);
        out.push((t, rms, n));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elevation_takes_the_upper_crossing() {
        // a surface at 0.1 and a bubble outline below it
        let lines = vec![
            vec![(0.0, 0.1), (1.0, 0.1)],
            vec![(0.4, 0.05), (0.5, 0.06), (0.6, 0.05), (0.5, 0.04), (0.4, 0.05)],
        ];
        assert_eq!(elevation(&lines, 0.5), Some(0.1));
        assert_eq!(elevation(&lines, 1.5), None);
    }

    #[test]
    fn rms_of_a_shifted_profile_is_the_shift() {
        let a = vec![vec![(0.0, 0.1), (1.0, 0.2)]];
        let b = vec![vec![(0.0, 0.103), (1.0, 0.203)]];
        let (rms, n) = rms_difference(&a, &b, 0.0, 1.0, 0.01);
        assert_eq!(n, 101);
        assert!((rms - 0.003).abs() < 1e-12);
    }
}
