//! Mud under a gate, the paper's case 4b: the free surface of ISPH and VOF at 0.12 and 0.19 s
//! overlaid (paper Figs. 8 and 9) with their RMS difference, and the Eq. (28) density error
//! against time (Fig. 16).

use crate::data::Dataset;
use crate::plot::{xy_chart, Series, Style, PALETTE};
use crate::profile::{height_difference, polyline_distance, profile, read_isolines};
use crate::vof::VofResult;
use crate::CompareError;
use isph::run::Summary;
use isph::Scene;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The times of the paper's Figs. 8 and 9 [s].
pub const PROFILE_TIMES: [f64; 2] = [0.12, 0.19];
/// Grid step of the profile comparison [m].
pub const PROFILE_STEP_M: f64 = 0.001;

/// Differences of the ISPH and VOF surfaces at one time.
#[derive(Debug, Clone)]
pub struct ProfileDifference {
    pub scene: String,
    pub t_s: f64,
    /// RMS of eta_ISPH - eta_VOF [m].
    pub rms_m: f64,
    /// Largest |eta_ISPH - eta_VOF| [m].
    pub max_m: f64,
    /// Grid points of the eta comparison.
    pub points: usize,
    /// Mean symmetric distance of the whole isolines [m] (meaningful where eta is not).
    pub mean_distance_m: f64,
    /// Hausdorff distance of the whole isolines [m].
    pub hausdorff_m: f64,
}

/// All differences of two surface files' isolines, eta on [x0, x1].
pub fn difference(
    scene: &str,
    t: f64,
    a: &[Vec<(f64, f64)>],
    b: &[Vec<(f64, f64)>],
    x0: f64,
    x1: f64,
) -> ProfileDifference {
    let h = height_difference(a, b, x0, x1, PROFILE_STEP_M);
    let d = polyline_distance(a, b, PROFILE_STEP_M);
    ProfileDifference {
        scene: scene.to_string(),
        t_s: t,
        rms_m: h.rms_m,
        max_m: h.max_m,
        points: h.points,
        mean_distance_m: d.map_or(f64::NAN, |d| d.mean_symmetric_m),
        hausdorff_m: d.map_or(f64::NAN, |d| d.hausdorff_m),
    }
}

pub struct GateReport {
    pub figures: Vec<PathBuf>,
    pub markdown: String,
    pub differences: Vec<ProfileDifference>,
}

fn surface_file(dir: &Path, t: f64) -> PathBuf {
    dir.join("surface").join(format!("{}.csv", isph::output::time_label(t)))
}

/// The x range the walls span [m].
pub fn tank_x(scene: &Scene) -> (f64, f64) {
    let xs = scene.walls.iter().flat_map(|w| w.points_m.iter().map(|p| p[0]));
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

/// Overlays, RMS differences and the density-error figure of one gate scene.
pub fn report(
    scene: &Scene,
    isph_dir: &Path,
    vof: &VofResult,
    figs: &Path,
    s: &Summary,
) -> Result<GateReport, CompareError> {
    let name = &scene.name;
    let (x0, x1) = tank_x(scene);
    let mut series = Vec::new();
    let mut differences = Vec::new();
    for (k, &t) in PROFILE_TIMES.iter().enumerate() {
        let a = read_isolines(&surface_file(isph_dir, t))?;
        let b = read_isolines(&surface_file(&vof.dir, t))?;
        differences.push(difference(name, t, &a, &b, x0, x1));
        series.push(Series {
            label: format!("ISPH, t = {t} s"),
            points: profile(&a, x0, x1, PROFILE_STEP_M),
            style: Style::Line,
            color: PALETTE[2 * k],
        });
        series.push(Series {
            label: format!("VOF ({}), t = {t} s", vof.source),
            points: profile(&b, x0, x1, PROFILE_STEP_M),
            style: Style::Line,
            color: PALETTE[2 * k + 1],
        });
    }
    // the gate, for orientation
    for w in scene
        .walls
        .iter()
        .filter(|w| w.solid_side == isph::scene::SolidSide::Both)
    {
        let half = 0.5 * w.thickness_m.unwrap_or(0.0);
        let x = w.points_m[0][0];
        let y0 = w.points_m.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min) - half;
        series.push(Series {
            label: "gate".into(),
            points: vec![(x - half, 0.2), (x - half, y0), (x + half, y0), (x + half, 0.2)],
            style: Style::Line,
            color: plotters::style::RGBColor(0, 0, 0),
        });
    }
    let stem = figs.join(format!("surface_{name}"));
    let mut figures = xy_chart(
        &stem,
        &format!("{name}: free surface, ISPH against VOF (paper Figs. 8, 9)"),
        "x [m]",
        "free-surface elevation [m]",
        &series,
    )?;
    let mut md = String::new();
    writeln!(md, "## {} (`{name}.toml`)\n", scene.description).unwrap();
    writeln!(
        md,
        "ISPH: {} fluid particles, dx = {:.4} m, {} steps, {:.1} s wall, viscous step {}. VOF ({}): {} cells of {:.4} m, interFoam {:.1} s.\n",
        s.fluid_particles, s.dx_m, s.steps, s.wall_time_s, s.viscous_step, vof.source, vof.cells, vof.cell_m, vof.execution_time_s
    )
    .unwrap();
    writeln!(md, "![surface](figures/surface_{name}.png)\n").unwrap();
    writeln!(
        md,
        "| t [s] | RMS(eta ISPH - eta VOF) [mm] | grid points |\n|---:|---:|---:|"
    )
    .unwrap();
    for d in &differences {
        writeln!(md, "| {:.2} | {:.2} | {} |", d.t_s, 1e3 * d.rms_m, d.points).unwrap();
    }
    let derr = Dataset::read(&isph_dir.join("density_error.csv"))?;
    let ed: Vec<(f64, f64)> = derr.rows.iter().map(|r| (r[0], 100.0 * r[1])).collect();
    figures.extend(xy_chart(
        &figs.join(format!("density_error_{name}")),
        &format!("{name}: density error of Eq. (28) (paper Fig. 16)"),
        "t [s]",
        "Ed [%]",
        &[Series {
            label: "ISPH, interior particles".into(),
            points: ed,
            style: Style::Line,
            color: PALETTE[0],
        }],
    )?);
    writeln!(
        md,
        "\n![density error](figures/density_error_{name}.png)\n\nEd at the end {:.3} % (the paper reports about 0.15 %), largest {:.3} %; mass drift {:.1e}.\n",
        100.0 * s.final_density_error,
        100.0 * s.max_density_error,
        s.mass_drift
    )
    .unwrap();
    Ok(GateReport {
        figures,
        markdown: md,
        differences,
    })
}
