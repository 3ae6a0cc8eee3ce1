//! The reference's own uncertainty: the discretisation uncertainty of the finest of three VOF
//! levels, station by station along the free surface, and the ISPH-VOF difference read against
//! it per region of the flow (issue 18, item 4). Pure functions of the surfaces, no I/O.
//!
//! At every station x (every `STATION_STEP_M` where all three levels have a surface) the
//! elevations eta_1..3 of the levels h1 < h2 < h3 give a local observed order (Celik et al.
//! 2008, `crate::gci::observed_order`) where the change is monotone. Local orders scatter
//! wildly where e21 is near zero, so, as Celik et al. (2008, "the average apparent order")
//! do for profiles, one order serves a whole region: here the median of the region's local
//! orders, capped at 2, the formal order of interFoam's schemes (a larger observed order would
//! only shrink the band; Roache 1998 caps so), and the cap itself where no station changes
//! monotonically (the narrowest band the levels' changes allow). The band at x is then the fine-level GCI on the
//! absolute change, U(x) = 1.25 |eta_2 - eta_1| / (r21^p - 1), and the region's band is its RMS.
//! An ISPH result is inside the reference's uncertainty in a region when the RMS of
//! eta_ISPH - eta_1 there is at most that band.

use crate::gci::{observed_order, GCI_SAFETY};
use crate::profile::{elevation, read_surface};
use isph::boundary::SolidSide;
use isph::scene::Region;
use isph::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Station spacing of the band [m]: the profile step of every surface comparison.
pub const STATION_STEP_M: f64 = crate::profile::PROFILE_STEP_M;

/// Cap of the region's order: the formal order of interFoam's spatial schemes.
pub const MAX_ORDER: f64 = 2.0;

/// Length of the jump region downstream of a gate, and of the front region behind a front [m]:
/// the gates' jump and the mud's tongue lie within it over the compared times
/// (docs/convergence.md).
pub const NEAR_FIELD_M: f64 = 0.1;

/// A part of the flow the difference is read in.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowRegion {
    pub name: &'static str,
    /// [m]
    pub x_min_m: f64,
    /// [m]
    pub x_max_m: f64,
}

/// The regions of a scene's flow at one time. With an internal wall (a two-sided wall: the gate
/// plate): the reservoir upstream of it, the jump over `NEAR_FIELD_M` downstream of it, and the
/// rest downstream. Otherwise (a dam break): the reservoir over the first fluid region's
/// initial length, the front over `NEAR_FIELD_M` behind the reference front `front_m`, and
/// the flow between. Empty regions are left out.
pub fn regions(scene: &Scene, front_m: Option<f64>) -> Vec<FlowRegion> {
    let (x0, x1) = crate::profile::tank_x(scene);
    let plate = scene.walls.iter().find(|w| w.solid_side == SolidSide::Both);
    let mut out = match plate {
        Some(w) => {
            let half = w.thickness_m.unwrap_or(0.0) / 2.0;
            let xs = w.points_m.iter().map(|p| p[0]);
            let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
            let (up, down) = (lo - half, hi + half);
            vec![
                FlowRegion {
                    name: "reservoir",
                    x_min_m: x0,
                    x_max_m: up,
                },
                FlowRegion {
                    name: "jump",
                    x_min_m: down,
                    x_max_m: (down + NEAR_FIELD_M).min(x1),
                },
                FlowRegion {
                    name: "downstream",
                    x_min_m: down + NEAR_FIELD_M,
                    x_max_m: x1,
                },
            ]
        }
        None => {
            let column = match &scene.fluid.regions[0] {
                Region::Rectangle { x_max_m, .. } => *x_max_m,
                Region::Polygon { points_m } => points_m.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
            };
            let front = front_m.unwrap_or(x1).min(x1);
            let tip = (front - NEAR_FIELD_M).max(column);
            vec![
                FlowRegion {
                    name: "reservoir",
                    x_min_m: x0,
                    x_max_m: column.min(front),
                },
                FlowRegion {
                    name: "flow",
                    x_min_m: column,
                    x_max_m: tip,
                },
                FlowRegion {
                    name: "front",
                    x_min_m: tip,
                    x_max_m: front,
                },
            ]
        }
    };
    out.retain(|r| r.x_max_m > r.x_min_m + STATION_STEP_M);
    out
}

/// Three reference levels, fine to coarse.
pub struct ReferenceLevels<'a> {
    /// Cell sizes h1 < h2 < h3 [m].
    pub h_m: [f64; 3],
    /// Their free-surface isolines.
    pub lines: [&'a [Vec<(f64, f64)>]; 3],
}

/// The difference of one result from the finest reference level in one region, against the
/// reference's band there.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub region: &'static str,
    /// [m]
    pub x_min_m: f64,
    /// [m]
    pub x_max_m: f64,
    /// Stations where all three levels and the result have a surface.
    pub stations: usize,
    /// Stations with a monotone change over the three levels (those with a local order).
    pub monotone: usize,
    /// The region's order: median of the local orders, at most `MAX_ORDER` (`MAX_ORDER` without
    /// any; NaN without stations).
    pub order: f64,
    /// RMS over the stations of the fine-level band U(x) [m] (NaN without an order).
    pub band_rms_m: f64,
    /// RMS over the stations of eta_result - eta_1 [m].
    pub difference_rms_m: f64,
    /// Fraction of stations where |eta_result - eta_1| <= U(x).
    pub inside_fraction: f64,
}

impl Band {
    /// Whether the result's difference is within the reference's own uncertainty.
    pub fn inside(&self) -> bool {
        self.difference_rms_m <= self.band_rms_m
    }

    pub fn verdict(&self) -> &'static str {
        if !self.band_rms_m.is_finite() || self.stations == 0 {
            "no band"
        } else if self.inside() {
            "inside"
        } else {
            "outside"
        }
    }
}

/// The band of `reference` and the difference of `result` from its finest level in `region`.
pub fn band(reference: &ReferenceLevels, result: &[Vec<(f64, f64)>], region: &FlowRegion) -> Band {
    let h = reference.h_m;
    let mut rows: Vec<(f64, f64)> = Vec::new(); // (eta_2 - eta_1, eta_result - eta_1)
    let mut orders: Vec<f64> = Vec::new();
    let n = ((region.x_max_m - region.x_min_m) / STATION_STEP_M).floor() as usize;
    for k in 0..=n {
        let x = region.x_min_m + k as f64 * STATION_STEP_M;
        let eta = reference.lines.map(|l| elevation(l, x));
        let (Some(e1), Some(e2), Some(e3), Some(r)) = (eta[0], eta[1], eta[2], elevation(result, x)) else {
            continue;
        };
        if (e2 - e1) * (e3 - e2) > 0.0 {
            if let Some(p) = observed_order(h, [e1, e2, e3]) {
                orders.push(p);
            }
        }
        rows.push((e2 - e1, r - e1));
    }
    // no monotone station (levels that agree, or oscillate): the cap, the narrowest band the
    // levels' changes allow, so that a result is never called inside on an assumed wide band
    let order = if rows.is_empty() {
        f64::NAN
    } else {
        median(&mut orders).map_or(MAX_ORDER, |p| p.min(MAX_ORDER))
    };
    let r21 = h[1] / h[0];
    let u = |e21: f64| GCI_SAFETY * e21.abs() / (r21.powf(order) - 1.0);
    let rms = |f: &dyn Fn(&(f64, f64)) -> f64| {
        if rows.is_empty() {
            f64::NAN
        } else {
            (rows.iter().map(|r| f(r).powi(2)).sum::<f64>() / rows.len() as f64).sqrt()
        }
    };
    let inside = rows.iter().filter(|(e21, d)| d.abs() <= u(*e21)).count();
    Band {
        region: region.name,
        x_min_m: region.x_min_m,
        x_max_m: region.x_max_m,
        stations: rows.len(),
        monotone: orders.len(),
        order,
        band_rms_m: if order.is_finite() { rms(&|r| u(r.0)) } else { f64::NAN },
        difference_rms_m: rms(&|r| r.1),
        inside_fraction: if rows.is_empty() {
            f64::NAN
        } else {
            inside as f64 / rows.len() as f64
        },
    }
}

/// The committed VOF levels of one scene: its reference directory (`data/reference/<scene>/`)
/// and those of its subdirectories with a `summary.json`, as (cell size [m], directory), finest
/// first.
pub fn committed_levels(reference: &Path) -> Vec<(f64, PathBuf)> {
    let mut levels: Vec<(f64, PathBuf)> = crate::vof::result_dirs(reference)
        .into_iter()
        .filter_map(|d| {
            let r = crate::vof::read_result(d.clone(), "committed").ok()?;
            r.cell_m.is_finite().then_some((r.cell_m, d))
        })
        .collect();
    levels.sort_by(|a, b| a.0.total_cmp(&b.0));
    levels
}

/// `result_dir`'s surfaces at `times` against the band of the three finest `levels` (cell size,
/// directory), per region: (t [s], band); empty with fewer than three levels. A time a level or
/// the result has no surface for is left out.
pub fn bands_at(scene: &Scene, levels: &[(f64, PathBuf)], result_dir: &Path, times: &[f64]) -> Vec<(f64, Band)> {
    if levels.len() < 3 {
        return Vec::new();
    }
    let mut out = Vec::new();
    for &t in times {
        let Ok(reference) = levels[..3]
            .iter()
            .map(|l| read_surface(&l.1, t))
            .collect::<Result<Vec<_>, _>>()
        else {
            continue;
        };
        let Ok(result) = read_surface(result_dir, t) else {
            continue;
        };
        let levels3 = ReferenceLevels {
            h_m: [levels[0].0, levels[1].0, levels[2].0],
            lines: [&reference[0], &reference[1], &reference[2]],
        };
        for region in regions(scene, crate::profile::isoline_front(&reference[0])) {
            out.push((t, band(&levels3, &result, &region)));
        }
    }
    out
}

/// Markdown table of `bands_at`'s rows (empty for none).
pub fn band_markdown(rows: &[(f64, Band)], cells_m: [f64; 3]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut md = format!(
        "ISPH against the finest VOF level ({:.2} mm), read against its own discretisation uncertainty \
         over the {:.2} / {:.2} / {:.2} mm levels (fine-level GCI of the elevation at every station, the \
         region's median local order capped at 2; docs/convergence.md, \"The reference's own uncertainty\"):\n\n\
         | t [s] | region | x [m] | VOF order | VOF band RMS [mm] | ISPH - VOF RMS [mm] | stations inside | verdict |\n\
         |---:|---|---|---:|---:|---:|---:|---|\n",
        cells_m[0] * 1e3,
        cells_m[0] * 1e3,
        cells_m[1] * 1e3,
        cells_m[2] * 1e3
    );
    for (t, b) in rows {
        writeln!(md, "| {t} | {} |", band_cells(b, false)).unwrap();
    }
    md.push('\n');
    md
}

/// The cells of one band row after its time (and spacing): region, x range, [stations
/// (monotone),] order, band, difference, stations inside, verdict.
pub fn band_cells(b: &Band, with_stations: bool) -> String {
    let stations = if with_stations {
        format!(" {} ({}) |", b.stations, b.monotone)
    } else {
        String::new()
    };
    format!(
        "{} | {:.3}-{:.3} |{stations} {:.2} | {:.2} | {:.2} | {:.0} % | {}",
        b.region,
        b.x_min_m,
        b.x_max_m,
        b.order,
        b.band_rms_m * 1e3,
        b.difference_rms_m * 1e3,
        100.0 * b.inside_fraction,
        b.verdict()
    )
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat line at height y over [0, 1] m.
    fn flat(y: f64) -> Vec<Vec<(f64, f64)>> {
        vec![vec![(0.0, y), (1.0, y)]]
    }

    #[test]
    fn a_second_order_reference_gives_the_gci_band() {
        // eta = 0.1 + c h^2 at h = 1, 2, 4 mm: order 2, e21 = 3c (1 mm)^2, band 1.25 e21 / 3
        let c = 50.0;
        let h = [0.001, 0.002, 0.004];
        let lines = h.map(|x: f64| flat(0.1 + c * x * x));
        let reference = ReferenceLevels {
            h_m: h,
            lines: [&lines[0], &lines[1], &lines[2]],
        };
        let region = FlowRegion {
            name: "all",
            x_min_m: 0.1,
            x_max_m: 0.9,
        };
        let e21 = c * (h[1] * h[1] - h[0] * h[0]);
        let want = GCI_SAFETY * e21 / 3.0;
        // a result at the extrapolated value is 1.25^-1 of the band away: inside
        let exact = flat(0.1);
        let b = band(&reference, &exact, &region);
        assert!((b.order - 2.0).abs() < 1e-6, "{b:?}");
        assert!((b.band_rms_m - want).abs() < 1e-9 * want, "{b:?}");
        assert!((b.difference_rms_m - c * h[0] * h[0]).abs() < 1e-12, "{b:?}");
        assert_eq!(b.verdict(), "inside");
        assert_eq!(b.inside_fraction, 1.0);
        // a result twice the band away is outside
        let off = flat(0.1 + c * h[0] * h[0] + 2.0 * want);
        let b = band(&reference, &off, &region);
        assert_eq!(b.verdict(), "outside");
        assert_eq!(b.inside_fraction, 0.0);
    }

    #[test]
    fn a_high_observed_order_is_capped_and_oscillation_gives_no_order() {
        // eta = c h^4: observed order 4 is capped at 2, which widens the band
        let h = [0.001, 0.002, 0.004];
        let lines = h.map(|x: f64| flat(0.1 + 1e6 * x.powi(4)));
        let reference = ReferenceLevels {
            h_m: h,
            lines: [&lines[0], &lines[1], &lines[2]],
        };
        let region = FlowRegion {
            name: "all",
            x_min_m: 0.0,
            x_max_m: 1.0,
        };
        let b = band(&reference, &flat(0.1), &region);
        assert_eq!(b.order, MAX_ORDER);
        // oscillating levels: no monotone station, the cap's band 1.25 |e21| / 3
        let osc = [flat(0.10), flat(0.11), flat(0.105)];
        let reference = ReferenceLevels {
            h_m: h,
            lines: [&osc[0], &osc[1], &osc[2]],
        };
        let b = band(&reference, &flat(0.1), &region);
        assert_eq!((b.monotone, b.order), (0, MAX_ORDER));
        assert!((b.band_rms_m - GCI_SAFETY * 0.01 / 3.0).abs() < 1e-12, "{b:?}");
        // no result surface in the region: no band
        let away = FlowRegion {
            name: "beyond",
            x_min_m: 2.0,
            x_max_m: 3.0,
        };
        assert_eq!(band(&reference, &flat(0.1), &away).verdict(), "no band");
    }

    #[test]
    fn the_gates_regions_sit_on_the_plate_and_the_dam_breaks_on_the_front() {
        let g = crate::testdata::scene("gate_submerged");
        let r = regions(&g, None);
        let names: Vec<&str> = r.iter().map(|r| r.name).collect();
        assert_eq!(names, ["reservoir", "jump", "downstream"]);
        // the plate's faces: 0.153 -+ 0.003 m
        assert!(
            (r[0].x_max_m - 0.150).abs() < 1e-12 && (r[1].x_min_m - 0.156).abs() < 1e-12,
            "{r:?}"
        );
        assert!(
            (r[1].x_max_m - 0.256).abs() < 1e-12 && (r[2].x_max_m - 0.7).abs() < 1e-12,
            "{r:?}"
        );
        let m = crate::testdata::scene("dambreak_mud");
        let r = regions(&m, Some(1.2));
        let names: Vec<&str> = r.iter().map(|r| r.name).collect();
        assert_eq!(names, ["reservoir", "flow", "front"]);
        assert!(
            (r[2].x_min_m - 1.1).abs() < 1e-12 && (r[2].x_max_m - 1.2).abs() < 1e-12,
            "{r:?}"
        );
    }
}
