//! Free-surface profiles: the 0.5 isolines both solvers write (`surface/t_<t>.csv`, columns
//! `x_m, y_m, polyline`), reduced to the elevation of the uppermost surface eta(x), and the RMS
//! difference of two profiles.
//!
//! eta(x) is the largest y at which any isoline crosses the vertical line through x (linear along
//! each segment), so air pockets below the surface and droplets are ignored only if they lie under
//! it; a vertical line that meets no isoline has no eta.

use crate::CompareError;
use isph::Scene;
use std::path::Path;

/// Grid step of the profile comparison [m].
pub const PROFILE_STEP_M: f64 = 0.001;

/// The x range the walls span [m]: the tank a profile is compared over.
pub fn tank_x(scene: &Scene) -> (f64, f64) {
    let xs = scene.walls.iter().flat_map(|w| w.points_m.iter().map(|p| p[0]));
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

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
        let (x, y, id) = (num(0)?, num(1)?, num(2)?);
        // polylines are numbered 0, 1, ... in order; a new one starts with the next number
        if !(x.is_finite() && y.is_finite()) || id.fract() != 0.0 || id < 0.0 || id > lines.len() as f64 {
            return Err(err(format!(
                "row {rec:?}: expected finite x, y and polyline number {} or {}",
                lines.len().saturating_sub(1),
                lines.len()
            )));
        }
        let id = id as usize;
        if id == lines.len() {
            lines.push(Vec::new());
        }
        lines[id].push((x, y));
    }
    Ok(lines)
}

/// The isolines a result directory holds for time `t`: `<dir>/surface/t_<t>.csv`, the file
/// both `isph` and `openfoam_cases` write.
pub fn read_surface(dir: &Path, t: f64) -> Result<Vec<Vec<(f64, f64)>>, CompareError> {
    read_isolines(&dir.join("surface").join(format!("{}.csv", isph::output::time_label(t))))
}

/// eta(x) [m] of the uppermost crossing at x, or None.
pub fn elevation(lines: &[Vec<(f64, f64)>], x: f64) -> Option<f64> {
    let y = isph::surface::elevation_at(lines, x);
    y.is_finite().then_some(y)
}

/// Intervals of the grid x_min, x_min + step, ..., x_max; 0 for an empty or invalid range (a
/// step that is not a positive number gives no grid rather than an endless one).
fn grid_points(x_min: f64, x_max: f64, step: f64) -> usize {
    let n = (x_max - x_min) / step;
    if step > 0.0 && n.is_finite() && n >= 0.0 {
        (n.floor() as usize).min(10_000_000)
    } else {
        0
    }
}

/// eta on the grid x_min, x_min + step, ..., x_max; (x, NaN) where the surface is absent, so
/// that a plotted line breaks there.
pub fn profile(lines: &[Vec<(f64, f64)>], x_min: f64, x_max: f64, step: f64) -> Vec<(f64, f64)> {
    let n = grid_points(x_min, x_max, step);
    (0..=n)
        .map(|k| {
            let x = x_min + k as f64 * step;
            (x, elevation(lines, x).unwrap_or(f64::NAN))
        })
        .collect()
}

/// eta_a - eta_b over the grid points where both are defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeightDifference {
    /// RMS [m] (NaN without common points).
    pub rms_m: f64,
    /// Largest |eta_a - eta_b| [m].
    pub max_m: f64,
    /// Grid points where both have a surface.
    pub points: usize,
    /// Grid points where at least one has a surface.
    pub union_points: usize,
}

/// RMS and max of eta_a - eta_b on the grid x_min, x_min + step, ..., x_max.
pub fn height_difference(
    a: &[Vec<(f64, f64)>],
    b: &[Vec<(f64, f64)>],
    x_min: f64,
    x_max: f64,
    step: f64,
) -> HeightDifference {
    let n = ((x_max - x_min) / step).floor() as usize;
    let (mut sum, mut max, mut count, mut union) = (0.0, 0.0f64, 0usize, 0usize);
    for k in 0..=n {
        let x = x_min + k as f64 * step;
        match (elevation(a, x), elevation(b, x)) {
            (Some(ya), Some(yb)) => {
                sum += (ya - yb).powi(2);
                max = max.max((ya - yb).abs());
                count += 1;
                union += 1;
            }
            (None, None) => {}
            _ => union += 1,
        }
    }
    HeightDifference {
        rms_m: if count == 0 {
            f64::NAN
        } else {
            (sum / count as f64).sqrt()
        },
        max_m: if count == 0 { f64::NAN } else { max },
        points: count,
        union_points: union,
    }
}

/// RMS(eta_a - eta_b) at every `surface/t_<t>.csv` both directories have, over the x range
/// their isolines span together: (t [s], RMS [m], grid points).
pub fn compare_dirs(a: &Path, b: &Path, step: f64) -> Result<Vec<(f64, f64, usize)>, CompareError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(CompareError::Read {
            path: "--step".into(),
            message: format!("{step}: give a grid step > 0 in metres"),
        });
    }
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
        let d = height_difference(&la, &lb, lo, hi, step);
        out.push((t, d.rms_m, d.points));
    }
    Ok(out)
}

/// The front by the isoline, one definition for any solver: the largest x of any isoline
/// point [m] (None without isolines). Both solvers' isolines stop half a spacing or half a cell
/// above the bed, so this is the tip of the surface at that height.
pub fn isoline_front(lines: &[Vec<(f64, f64)>]) -> Option<f64> {
    lines.iter().flatten().map(|p| p.0).reduce(f64::max)
}

/// Points along polylines at most `step` apart (every vertex kept) [m].
fn resample(lines: &[Vec<(f64, f64)>], step: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for l in lines {
        if let Some(&first) = l.first() {
            out.push(first);
        }
        for s in l.windows(2) {
            let ((x0, y0), (x1, y1)) = (s[0], s[1]);
            let n = ((x1 - x0).hypot(y1 - y0) / step).ceil().max(1.0) as usize;
            out.extend((1..=n).map(|k| {
                let t = k as f64 / n as f64;
                (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
            }));
        }
    }
    out
}

/// Distance from a point to the nearest segment (or lone point) of `lines` [m].
fn distance_to(lines: &[Vec<(f64, f64)>], p: (f64, f64)) -> f64 {
    let mut best = f64::INFINITY;
    for l in lines {
        if l.len() == 1 {
            best = best.min((p.0 - l[0].0).hypot(p.1 - l[0].1));
        }
        for s in l.windows(2) {
            let ((x0, y0), (x1, y1)) = (s[0], s[1]);
            let (dx, dy) = (x1 - x0, y1 - y0);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((p.0 - x0) * dx + (p.1 - y0) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            best = best.min((p.0 - x0 - t * dx).hypot(p.1 - y0 - t * dy));
        }
    }
    best
}

/// Distances between two sets of whole polylines, which stay meaningful where a surface
/// overturns (the roller of a jump) and eta(x) is not a function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolylineDistance {
    /// (mean over A of d(a, B) + mean over B of d(b, A)) / 2 [m].
    pub mean_symmetric_m: f64,
    /// max(max over A of d(a, B), max over B of d(b, A)) [m].
    pub hausdorff_m: f64,
}

/// Mean symmetric and Hausdorff distances, both polylines sampled every `step` [m] along their
/// length; None if either is empty.
pub fn polyline_distance(a: &[Vec<(f64, f64)>], b: &[Vec<(f64, f64)>], step: f64) -> Option<PolylineDistance> {
    let (pa, pb) = (resample(a, step), resample(b, step));
    if pa.is_empty() || pb.is_empty() {
        return None;
    }
    let da: Vec<f64> = pa.iter().map(|&p| distance_to(b, p)).collect();
    let db: Vec<f64> = pb.iter().map(|&p| distance_to(a, p)).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    Some(PolylineDistance {
        mean_symmetric_m: 0.5 * (mean(&da) + mean(&db)),
        hausdorff_m: max(&da).max(max(&db)),
    })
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
    fn a_sloped_line_and_its_shifted_copy() {
        // y = 0.1 + 0.5 x and the same line 3 mm higher: eta differs by 3 mm everywhere; the
        // perpendicular distance is 3 mm cos(atan 0.5) = 2.683 mm, except near the ends, where
        // the shorter overhang adds up to the 3 mm vertical offset
        let a = vec![vec![(0.0, 0.1), (1.0, 0.6)]];
        let b = vec![vec![(0.0, 0.103), (1.0, 0.603)]];
        let h = height_difference(&a, &b, 0.0, 1.0, 0.01);
        assert!((h.rms_m - 0.003).abs() < 1e-12 && (h.max_m - 0.003).abs() < 1e-12);
        let d = polyline_distance(&a, &b, 0.001).unwrap();
        let perp = 0.003 / (1.0f64 + 0.25).sqrt();
        assert!((d.mean_symmetric_m - perp).abs() < 0.01 * perp, "{d:?}");
        assert!(d.hausdorff_m >= perp && d.hausdorff_m <= 0.003 + 1e-12, "{d:?}");
    }

    #[test]
    fn an_overturning_curve() {
        // a circle of radius 0.1 (a roller) against the same circle 2 mm larger: eta sees only
        // the top, the polyline distances see the whole curve, 2 mm everywhere
        let circle = |r: f64| -> Vec<Vec<(f64, f64)>> {
            vec![(0..=720)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::PI / 360.0;
                    (0.5 + r * a.cos(), 0.2 + r * a.sin())
                })
                .collect()]
        };
        let (a, b) = (circle(0.1), circle(0.102));
        let d = polyline_distance(&a, &b, 0.0005).unwrap();
        // chords of a 720-gon sit 0.1 (1 - cos(pi/720)) = 1e-6 m inside the circle
        assert!((d.mean_symmetric_m - 0.002).abs() < 2e-6, "{d:?}");
        assert!((d.hausdorff_m - 0.002).abs() < 2e-6, "{d:?}");
        // eta: the top of both circles, 2 mm apart at x = 0.5
        assert!((elevation(&b, 0.5).unwrap() - elevation(&a, 0.5).unwrap() - 0.002).abs() < 1e-6);
        assert!(polyline_distance(&a, &[], 0.001).is_none());
    }

    #[test]
    fn bad_surface_files_are_errors() {
        let dir = std::env::temp_dir().join(format!("profile_bad_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.csv");
        for body in [
            "0.1,0.2,1e18\n",
            "0.1,0.2,-1\n",
            "0.1,0.2,0.5\n",
            "0.1,nan,0\n",
            "0.1,0.2\n",
        ] {
            std::fs::write(&f, format!("x_m,y_m,polyline\n{body}")).unwrap();
            assert!(read_isolines(&f).is_err(), "{body}");
        }
        std::fs::write(&f, "x_m,y_m,polyline\n0,0,0\n1,0,0\n0,1,1\n").unwrap();
        assert_eq!(read_isolines(&f).unwrap().len(), 2);
        assert!(compare_dirs(&dir, &dir, 0.0).is_err());
        assert_eq!(grid_points(0.0, 1.0, 0.0), 0);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_isoline_front_is_the_largest_x() {
        let lines = vec![
            vec![(0.0, 0.1), (0.3, 0.05), (0.42, 0.002)],
            vec![(0.1, 0.01), (0.2, 0.02)],
        ];
        assert_eq!(isoline_front(&lines), Some(0.42));
        assert_eq!(isoline_front(&[]), None);
    }

    #[test]
    fn rms_of_a_shifted_profile_is_the_shift() {
        let a = vec![vec![(0.0, 0.1), (1.0, 0.2)]];
        let b = vec![vec![(0.0, 0.103), (1.0, 0.203)]];
        let h = height_difference(&a, &b, 0.0, 1.0, 0.01);
        assert_eq!(h.points, 101);
        assert!((h.rms_m - 0.003).abs() < 1e-12);
    }
}
