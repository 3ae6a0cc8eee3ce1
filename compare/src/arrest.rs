//! Runout at arrest (issue 21): where each solver's mud stopped at each spacing, the order and
//! grid convergence index of the runout per solver, the arrested free surfaces against each
//! other, and the shallow-layer arrested shape of Coussot, Proust & Ancey (1996) as a lower
//! bound.
//!
//! The levels are finished run directories (`isph run <scene> --dx ...`,
//! `openfoam_cases run <scene> --cell ...`), each with `summary.json` (`runout_m`,
//! `arrest_time_s`, written when the scene has `output.arrest`) and `surface/t_<t>.csv`; the
//! arrested surface of a level is its latest surface file (ISPH writes one where it stopped, the
//! VOF at its last output time).

use crate::gci::{richardson, Richardson};
use crate::plot::{xy_chart, Series, Style, BLACK_LINE, PALETTE};
use crate::profile::{height_difference, read_isolines};
use crate::CompareError;
use isph::rheology::Law;
use isph::scene::Region;
use isph::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The arrested shape of a yield-stress fluid in the shallow-layer limit, inertia neglected:
/// h dh/dx = -tau_B / (rho g) (Coussot, Proust & Ancey 1996, J. Non-Newt. Fluid Mech. 66, their
/// plane arrested profile), so h(x) = sqrt(2 k (x_f - x)) with k = tau_B / (rho g), from a back
/// wall at x_w; the volume V = (2/3) sqrt(2 k) (x_f - x_w)^(3/2) fixes the runout x_f.
/// Inertia carries a released mass further, so x_f is a lower bound of a dam break's runout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoussotShape {
    /// Back wall the mass leans on [m].
    pub back_wall_m: f64,
    /// tau_B / (rho g) [m].
    pub k_m: f64,
    /// Where the arrested layer ends [m].
    pub runout_m: f64,
}

impl CoussotShape {
    /// The shape of volume `volume_m2` [m^2 per m of span] against a back wall at `back_wall_m`.
    pub fn new(volume_m2: f64, yield_stress_pa: f64, density_kg_m3: f64, gravity_m_s2: f64, back_wall_m: f64) -> Self {
        let k_m = yield_stress_pa / (density_kg_m3 * gravity_m_s2);
        let length = (1.5 * volume_m2 / (2.0 * k_m).sqrt()).powf(2.0 / 3.0);
        CoussotShape {
            back_wall_m,
            k_m,
            runout_m: back_wall_m + length,
        }
    }

    /// The shape of a one-fluid scene's mud: its regions' area, its law's yield stress, |g|,
    /// and the regions' smallest x as the back wall.
    pub fn of_scene(scene: &Scene) -> Result<Self, CompareError> {
        let err = |m: String| CompareError::Table(format!("arrested shape of {}: {m}", scene.name));
        let tau_b = match scene.fluid.rheology.law() {
            Some(Law::HerschelBulkley { tau_b, .. }) if tau_b > 0.0 => tau_b,
            _ => return Err(err("the fluid has no yield stress".into())),
        };
        let (mut area, mut x_min) = (0.0, f64::INFINITY);
        for r in &scene.fluid.regions {
            let pts = match r {
                Region::Rectangle {
                    x_min_m,
                    x_max_m,
                    y_min_m,
                    y_max_m,
                } => vec![
                    [*x_min_m, *y_min_m],
                    [*x_max_m, *y_min_m],
                    [*x_max_m, *y_max_m],
                    [*x_min_m, *y_max_m],
                ],
                Region::Polygon { points_m } => points_m.clone(),
            };
            area += polygon_area(&pts);
            x_min = pts.iter().map(|p| p[0]).fold(x_min, f64::min);
        }
        let g = scene.gravity_m_s2[0].hypot(scene.gravity_m_s2[1]);
        if !(area > 0.0 && g > 0.0) {
            return Err(err(format!("regions of area {area} m^2 under gravity {g} m/s^2")));
        }
        Ok(CoussotShape::new(area, tau_b, scene.fluid.density_kg_m3, g, x_min))
    }

    /// h(x) [m]: 0 beyond the runout and behind the back wall.
    pub fn height_m(&self, x: f64) -> f64 {
        if x < self.back_wall_m || x >= self.runout_m {
            0.0
        } else {
            (2.0 * self.k_m * (self.runout_m - x)).sqrt()
        }
    }

    /// The shape as one isoline, from the back wall to the runout, in `n` steps.
    pub fn isoline(&self, n: usize) -> Vec<(f64, f64)> {
        (0..=n)
            .map(|k| {
                let x = self.back_wall_m + (self.runout_m - self.back_wall_m) * k as f64 / n as f64;
                (x, self.height_m(x))
            })
            .collect()
    }
}

/// Shoelace area of a simple polygon [m^2].
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1])
        .sum::<f64>()
        .abs()
        / 2.0
}

/// One finished run of a runout study.
#[derive(Debug, Clone)]
pub struct ArrestLevel {
    pub dir: PathBuf,
    /// "isph" or "interFoam".
    pub solver: String,
    /// Particle spacing or cell size [m].
    pub h_m: f64,
    /// [m]; None if the front did not stop.
    pub runout_m: Option<f64>,
    /// [s]
    pub arrest_time_s: Option<f64>,
    /// Time of the latest surface file [s].
    pub surface_time_s: f64,
    pub surface: Vec<Vec<(f64, f64)>>,
}

/// Reads a level from its run directory.
pub fn read_level(dir: &Path) -> Result<ArrestLevel, CompareError> {
    let path = dir.join("summary.json");
    let err = |m: String| CompareError::Read {
        path: path.display().to_string(),
        message: m,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| err(e.to_string()))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    let solver = v["solver"].as_str().unwrap_or("isph").to_string();
    let h_m = v["dx_m"]
        .as_f64()
        .or_else(|| v["cell_m"].as_f64())
        .ok_or_else(|| err("neither dx_m nor cell_m".into()))?;
    let (surface_time_s, file) = latest_surface(&dir.join("surface"))?;
    Ok(ArrestLevel {
        dir: dir.to_path_buf(),
        solver,
        h_m,
        runout_m: v["runout_m"].as_f64(),
        arrest_time_s: v["arrest_time_s"].as_f64(),
        surface_time_s,
        surface: read_isolines(&file)?,
    })
}

/// The latest `t_<t>.csv` of a surface directory: (t [s], path).
fn latest_surface(dir: &Path) -> Result<(f64, PathBuf), CompareError> {
    let err = |m: String| CompareError::Read {
        path: dir.display().to_string(),
        message: m,
    };
    let mut best: Option<(f64, PathBuf)> = None;
    for e in std::fs::read_dir(dir).map_err(|e| err(e.to_string()))? {
        let p = e.map_err(|e| err(e.to_string()))?.path();
        let t = p
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix("t_"))
            .and_then(|n| n.strip_suffix(".csv"))
            .and_then(|n| n.parse::<f64>().ok());
        if let Some(t) = t {
            if best.as_ref().is_none_or(|b| t > b.0) {
                best = Some((t, p));
            }
        }
    }
    best.ok_or_else(|| err("no surface file t_<t>.csv".into()))
}

/// One solver's levels, finest first, and what they say.
#[derive(Debug, Clone)]
pub struct SolverStudy {
    pub solver: String,
    pub levels: Vec<ArrestLevel>,
    /// Of the three finest levels that stopped (None with fewer than three).
    pub richardson: Option<Richardson>,
}

impl SolverStudy {
    fn new(mut levels: Vec<ArrestLevel>) -> Self {
        levels.sort_by(|a, b| a.h_m.total_cmp(&b.h_m));
        let stopped: Vec<&ArrestLevel> = levels.iter().filter(|l| l.runout_m.is_some()).collect();
        let richardson = (stopped.len() >= 3).then(|| {
            let h = [stopped[0].h_m, stopped[1].h_m, stopped[2].h_m];
            let phi = [0, 1, 2].map(|k| stopped[k].runout_m.unwrap_or(f64::NAN));
            richardson(h, phi)
        });
        SolverStudy {
            solver: levels.first().map(|l| l.solver.clone()).unwrap_or_default(),
            levels,
            richardson,
        }
    }

    /// The finest level that stopped.
    pub fn finest(&self) -> Option<&ArrestLevel> {
        self.levels.iter().find(|l| l.runout_m.is_some())
    }

    /// The runout of the finest level that stopped [m] (NaN if none did).
    pub fn finest_runout_m(&self) -> f64 {
        self.finest().and_then(|l| l.runout_m).unwrap_or(f64::NAN)
    }

    /// Absolute GCI band of the finest level [m]: NaN without three levels in the asymptotic
    /// range (outside it a GCI says nothing, Celik et al. 2008).
    pub fn gci_band_m(&self) -> f64 {
        match self.richardson.as_ref() {
            Some(r) if r.extrapolated.is_finite() => r.gci_fine * self.finest_runout_m(),
            _ => f64::NAN,
        }
    }
}

/// The runout study of one scene.
#[derive(Debug, Clone)]
pub struct ArrestReport {
    pub scene: String,
    pub shape: CoussotShape,
    pub isph: SolverStudy,
    pub vof: SolverStudy,
    /// (finest VOF - finest ISPH) / finest VOF.
    pub finest_difference: f64,
    /// RMS [m] of the finest levels' arrested surfaces against each other, and each against the
    /// Coussot shape, over the x range of the shape.
    pub surface_rms_m: [f64; 3],
}

impl ArrestReport {
    /// The shorter of the two finest runouts [m].
    pub fn finest_common_m(&self) -> f64 {
        self.isph.finest_runout_m().min(self.vof.finest_runout_m())
    }
}

/// Reads the levels, writes `<out>/runout.csv`, `<out>/arrest.md` and the figures
/// `<out>/arrest_surfaces.{png,svg}` and `<out>/runout_convergence.{png,svg}`.
pub fn report(
    scene: &Scene,
    isph_dirs: &[PathBuf],
    vof_dirs: &[PathBuf],
    out: &Path,
) -> Result<ArrestReport, CompareError> {
    let read = |dirs: &[PathBuf]| dirs.iter().map(|d| read_level(d)).collect::<Result<Vec<_>, _>>();
    let shape = CoussotShape::of_scene(scene)?;
    let (isph, vof) = (SolverStudy::new(read(isph_dirs)?), SolverStudy::new(read(vof_dirs)?));
    let (fi, fv) = (isph.finest_runout_m(), vof.finest_runout_m());
    let finest_difference = (fv - fi) / fv;
    let coussot = vec![shape.isoline(400)];
    let surf = |s: &SolverStudy| s.finest().map(|l| l.surface.clone()).unwrap_or_default();
    // over the x range both surfaces of a pair cover (the tongues end where the runouts do)
    let rms = |a: &[Vec<(f64, f64)>], b: &[Vec<(f64, f64)>], x_max: f64| {
        height_difference(a, b, shape.back_wall_m, x_max, 0.005).rms_m
    };
    let common = fi.min(fv);
    let surface_rms_m = [
        rms(&surf(&isph), &surf(&vof), common),
        rms(&surf(&isph), &coussot, shape.runout_m),
        rms(&surf(&vof), &coussot, shape.runout_m),
    ];
    let rep = ArrestReport {
        scene: scene.name.clone(),
        shape,
        isph,
        vof,
        finest_difference,
        surface_rms_m,
    };
    std::fs::create_dir_all(out).map_err(|e| CompareError::Read {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;
    write_csv(&rep, &out.join("runout.csv"))?;
    draw(&rep, out)?;
    isph::output::write_atomic(&out.join("arrest.md"), markdown(&rep).as_bytes())?;
    Ok(rep)
}

fn write_csv(rep: &ArrestReport, path: &Path) -> Result<(), CompareError> {
    let mut s = String::from("solver,h_m,runout_m,arrest_time_s,surface_time_s\n");
    for l in rep.isph.levels.iter().chain(&rep.vof.levels) {
        let opt = |v: Option<f64>| v.map(|v| format!("{v:.6}")).unwrap_or_default();
        let _ = writeln!(
            s,
            "{},{:.6},{},{},{:.4}",
            l.solver,
            l.h_m,
            opt(l.runout_m),
            opt(l.arrest_time_s),
            l.surface_time_s
        );
    }
    Ok(isph::output::write_atomic(path, s.as_bytes())?)
}

fn draw(rep: &ArrestReport, out: &Path) -> Result<(), CompareError> {
    let mut series = vec![Series {
        label: format!("Coussot et al. (1996), runout {:.3} m", rep.shape.runout_m),
        points: rep.shape.isoline(400),
        style: Style::Line,
        color: BLACK_LINE,
    }];
    for (k, s) in [&rep.isph, &rep.vof].into_iter().enumerate() {
        if let Some(l) = s.finest() {
            for (j, line) in l.surface.iter().enumerate() {
                series.push(Series {
                    label: if j == 0 {
                        format!("{} h = {:.1} mm, t = {:.2} s", l.solver, l.h_m * 1e3, l.surface_time_s)
                    } else {
                        String::new()
                    },
                    points: line.clone(),
                    style: Style::Line,
                    color: PALETTE[k],
                });
            }
        }
    }
    xy_chart(
        &out.join("arrest_surfaces"),
        &format!("{}: arrested free surface", rep.scene),
        "x [m]",
        "y [m]",
        &series,
    )?;
    let mut conv = Vec::new();
    for (k, s) in [&rep.isph, &rep.vof].into_iter().enumerate() {
        conv.push(Series {
            label: s.solver.clone(),
            points: s
                .levels
                .iter()
                .filter_map(|l| l.runout_m.map(|x| (l.h_m * 1e3, x)))
                .collect(),
            style: Style::Markers,
            color: PALETTE[k],
        });
    }
    let hs: Vec<f64> = rep
        .isph
        .levels
        .iter()
        .chain(&rep.vof.levels)
        .map(|l| l.h_m * 1e3)
        .collect();
    let (lo, hi) = (
        hs.iter().cloned().fold(f64::INFINITY, f64::min),
        hs.iter().cloned().fold(0.0, f64::max),
    );
    conv.push(Series {
        label: "Coussot et al. (1996) lower bound".into(),
        points: vec![
            (0.0f64.max(lo - 1.0), rep.shape.runout_m),
            (hi + 1.0, rep.shape.runout_m),
        ],
        style: Style::Line,
        color: BLACK_LINE,
    });
    xy_chart(
        &out.join("runout_convergence"),
        &format!("{}: runout at arrest over spacing", rep.scene),
        "particle spacing or cell size [mm]",
        "runout [m]",
        &conv,
    )?;
    Ok(())
}

/// A length in mm with one decimal, or "none" where a solver gave no surface.
fn mm(v_m: f64) -> String {
    if v_m.is_finite() {
        format!("{:.1} mm", 1e3 * v_m)
    } else {
        "none".into()
    }
}

/// The report's markdown: levels, order and GCI per solver, the two solvers against each other
/// and against the lower bound, in plain sentences.
pub fn markdown(rep: &ArrestReport) -> String {
    let mut s = format!("# Runout at arrest: {}\n\n", rep.scene);
    let _ = writeln!(
        s,
        "Coussot, Proust & Ancey (1996) arrested shape, h dh/dx = -tau_B / (rho g), k = {:.3} mm: runout {:.3} m, a lower bound (inertia carries a released mass further).\n",
        rep.shape.k_m * 1e3,
        rep.shape.runout_m
    );
    s.push_str("| solver | h [mm] | runout [m] | arrest time [s] | surface at [s] |\n|---|---|---|---|---|\n");
    for l in rep.isph.levels.iter().chain(&rep.vof.levels) {
        let opt = |v: Option<f64>, p: usize| v.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "did not stop".into());
        let _ = writeln!(
            s,
            "| {} | {:.2} | {} | {} | {:.2} |",
            l.solver,
            l.h_m * 1e3,
            opt(l.runout_m, 3),
            opt(l.arrest_time_s, 2),
            l.surface_time_s
        );
    }
    s.push('\n');
    for st in [&rep.isph, &rep.vof].into_iter().filter(|st| !st.levels.is_empty()) {
        let verdict = match &st.richardson {
            Some(r) if r.extrapolated.is_finite() => format!(
                "{}: {} (GCI band of the finest level {:.1} mm)",
                st.solver,
                r.verdict,
                st.gci_band_m() * 1e3
            ),
            Some(r) => format!("{}: {}", st.solver, r.verdict),
            None => format!("{}: fewer than three levels stopped, no order", st.solver),
        };
        let _ = writeln!(s, "- {verdict}.");
        let below: Vec<String> = st
            .levels
            .iter()
            .filter(|l| l.runout_m.is_some_and(|x| x <= rep.shape.runout_m))
            .map(|l| format!("{:.1} mm", l.h_m * 1e3))
            .collect();
        let _ = writeln!(
            s,
            "- {}: {}.",
            st.solver,
            if below.is_empty() {
                "every level that stopped is beyond the lower bound".to_string()
            } else {
                format!("at or below the lower bound at {}", below.join(", "))
            }
        );
    }
    if rep.finest_difference.is_finite() {
        let _ = writeln!(
            s,
            "- Finest levels: the VOF's runout is {:+.1} % of its own value away from ISPH's (issue 21 asks for 3 %).",
            100.0 * rep.finest_difference
        );
    } else {
        s.push_str("- Finest levels: one of the solvers has no level that stopped, so no comparison.\n");
    }
    let (ei, ev) = (
        rep.isph.richardson.as_ref().map_or(f64::NAN, |r| r.extrapolated),
        rep.vof.richardson.as_ref().map_or(f64::NAN, |r| r.extrapolated),
    );
    if ei.is_finite() && ev.is_finite() {
        let band = rep.isph.gci_band_m() + rep.vof.gci_band_m();
        let _ = writeln!(
            s,
            "- Extrapolated runouts {ei:.3} m (ISPH) and {ev:.3} m (VOF): {:.1} mm apart, combined GCI band {:.1} mm, so they {} within it.",
            1e3 * (ev - ei).abs(),
            1e3 * band,
            if (ev - ei).abs() <= band { "agree" } else { "do not agree" }
        );
    } else {
        s.push_str("- No extrapolated runout for both solvers (a study outside the asymptotic range), so no combined GCI check.\n");
    }
    let _ = writeln!(
        s,
        "- Arrested surfaces of the finest levels, RMS: ISPH against VOF {} over x = {:.2}-{:.3} m (the shorter runout); against the Coussot shape over x = {:.2}-{:.3} m, ISPH {} and VOF {} (the shape is the steepest profile the yield stress can hold, so a mass that inertia spread further rests flatter).",
        mm(rep.surface_rms_m[0]),
        rep.shape.back_wall_m,
        rep.finest_common_m(),
        rep.shape.back_wall_m,
        rep.shape.runout_m,
        mm(rep.surface_rms_m[1]),
        mm(rep.surface_rms_m[2])
    );
    s.push_str("\n![arrested surfaces](arrest_surfaces.png)\n\n![runout over spacing](runout_convergence.png)\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coussot_shape_holds_its_volume_and_gives_the_paper_mud_1_17_m() {
        // the paper's mud: tau_B = 25 Pa, rho = 1200 kg/m^3, 0.5 m x 0.11 m against x = 0
        let s = CoussotShape::new(0.055, 25.0, 1200.0, 9.81, 0.0);
        assert!((s.k_m - 25.0 / (1200.0 * 9.81)).abs() < 1e-15);
        assert!((s.runout_m - 1.170).abs() < 5e-4, "runout {}", s.runout_m);
        // the trapezoidal integral of h(x) over the isoline is the volume (the square-root end
        // converges slowly: 4,000 steps leave 1e-4 of it)
        let line = s.isoline(4000);
        let v: f64 = line
            .windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
            .sum();
        assert!((v / 0.055 - 1.0).abs() < 2e-4, "volume {v}");
        // h dh/dx = -k at any point
        let (x, d) = (0.5, 1e-6);
        let slope = (s.height_m(x + d) - s.height_m(x - d)) / (2.0 * d);
        assert!((s.height_m(x) * slope + s.k_m).abs() < 1e-9);
        assert_eq!(s.height_m(s.runout_m + 0.1), 0.0);
        assert_eq!(s.height_m(-0.1), 0.0);
    }

    #[test]
    fn a_polygon_and_a_rectangle_of_the_same_area_give_the_same_runout() {
        assert!((polygon_area(&[[0.0, 0.0], [0.5, 0.0], [0.5, 0.11], [0.0, 0.11]]) - 0.055).abs() < 1e-15);
        assert!((polygon_area(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.11]]) - 0.055).abs() < 1e-15);
    }
}
