//! Mud under a gate, the paper's case 4b: the free surface of ISPH and VOF at 0.12 and 0.19 s
//! overlaid (paper Figs. 8 and 9) with their RMS difference, and the Eq. (28) density error
//! against time (Fig. 16).

use crate::data::Dataset;
use crate::fields::read_particles;
use crate::plot::{particle_chart, vector_chart, xy_chart, Series, Style, PALETTE};
use crate::profile::{height_difference, isoline_front, polyline_distance, profile, read_surface};
use crate::vof::VofResult;
use crate::CompareError;
use isph::run::Summary;
use isph::Scene;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The times of the paper's Figs. 8 and 9 [s].
pub const PROFILE_TIMES: [f64; 2] = [0.12, 0.19];
pub use crate::profile::PROFILE_STEP_M;

/// Differences of the ISPH and VOF surfaces at one time.
#[derive(Debug, Clone)]
pub struct ProfileDifference {
    pub scene: String,
    pub t_s: f64,
    /// RMS of eta_ISPH - eta_VOF [m].
    pub rms_m: f64,
    /// Largest |eta_ISPH - eta_VOF| [m].
    pub max_m: f64,
    /// Grid points of the eta comparison (where both have a surface).
    pub points: usize,
    /// Grid points where at least one of the two has a surface.
    pub union_points: usize,
    /// Mean symmetric distance of the whole isolines [m] (meaningful where eta is not).
    pub mean_distance_m: f64,
    /// Hausdorff distance of the whole isolines [m].
    pub hausdorff_m: f64,
    /// The reference depth the relative norms divide by: the deepest initial fluid [m].
    pub depth_m: f64,
    /// Front of each solver by the tip of its 0.5 isoline [m] (NaN without isolines).
    pub isph_front_m: f64,
    pub reference_front_m: f64,
}

/// Depth of the deepest initial fluid above the lowest wall point [m].
pub fn initial_depth(scene: &Scene) -> f64 {
    let bed = scene
        .walls
        .iter()
        .flat_map(|w| w.points_m.iter().map(|p| p[1]))
        .fold(f64::INFINITY, f64::min);
    let top = scene
        .fluid
        .regions
        .iter()
        .map(|r| match r {
            isph::scene::Region::Rectangle { y_max_m, .. } => *y_max_m,
            isph::scene::Region::Polygon { points_m } => {
                points_m.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max)
            }
        })
        .fold(f64::NEG_INFINITY, f64::max);
    top - bed
}

/// All differences of two surface files' isolines, eta on [x0, x1]; `depth_m` is the
/// reference depth of the relative norms.
pub fn difference(
    scene: &str,
    t: f64,
    a: &[Vec<(f64, f64)>],
    b: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    depth_m: f64,
) -> ProfileDifference {
    let h = height_difference(a, b, x0, x1, PROFILE_STEP_M);
    let d = polyline_distance(a, b, PROFILE_STEP_M);
    ProfileDifference {
        scene: scene.to_string(),
        t_s: t,
        rms_m: h.rms_m,
        max_m: h.max_m,
        points: h.points,
        union_points: h.union_points,
        mean_distance_m: d.map_or(f64::NAN, |d| d.mean_symmetric_m),
        hausdorff_m: d.map_or(f64::NAN, |d| d.hausdorff_m),
        depth_m,
        isph_front_m: isoline_front(a).unwrap_or(f64::NAN),
        reference_front_m: isoline_front(b).unwrap_or(f64::NAN),
    }
}

pub struct GateReport {
    pub figures: Vec<PathBuf>,
    pub markdown: String,
    pub differences: Vec<ProfileDifference>,
    /// The horizontal force on the gate plate, ISPH against VOF over `FORCE_WINDOW_S`, when both
    /// wrote wall forces.
    pub force: Option<crate::loads::ForceComparison>,
}

/// The window over which the force on the gate is compared [s] (issue 22): after the start-up
/// transient of the opening, to the end of the run.
pub const FORCE_WINDOW_S: (f64, f64) = (0.05, 0.2);

pub use crate::profile::tank_x;

/// The ISPH and VOF free surfaces of `scene` at `times` overlaid in one figure
/// (`surface_<name>`), with the scene's plates drawn, and their differences.
pub fn surface_overlay(
    scene: &Scene,
    isph_dir: &Path,
    vof: &VofResult,
    times: &[f64],
    figs: &Path,
    title: &str,
) -> Result<(Vec<PathBuf>, Vec<ProfileDifference>), CompareError> {
    let name = &scene.name;
    let (x0, x1) = tank_x(scene);
    let depth = initial_depth(scene);
    let mut series = Vec::new();
    let mut differences = Vec::new();
    for (k, &t) in times.iter().enumerate() {
        let a = read_surface(isph_dir, t)?;
        let b = read_surface(&vof.dir, t)?;
        differences.push(difference(name, t, &a, &b, (x0, x1), depth));
        series.push(Series {
            label: format!("ISPH, t = {t} s"),
            points: profile(&a, x0, x1, PROFILE_STEP_M),
            style: Style::Line,
            color: PALETTE[(2 * k) % PALETTE.len()],
        });
        series.push(Series {
            label: format!("VOF ({}), t = {t} s", vof.source),
            points: profile(&b, x0, x1, PROFILE_STEP_M),
            style: Style::Line,
            color: PALETTE[(2 * k + 1) % PALETTE.len()],
        });
    }
    for w in scene
        .walls
        .iter()
        .filter(|w| w.solid_side == isph::scene::SolidSide::Both)
    {
        let half = 0.5 * w.thickness_m.unwrap_or(0.0);
        let x = w.points_m[0][0];
        let y0 = w.points_m.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min) - half;
        let y1 = w.points_m.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
        series.push(Series {
            label: "gate".into(),
            points: vec![(x - half, y1), (x - half, y0), (x + half, y0), (x + half, y1)],
            style: Style::Line,
            color: plotters::style::RGBColor(0, 0, 0),
        });
    }
    let figures = xy_chart(
        &figs.join(format!("surface_{name}")),
        title,
        "x [m]",
        "free-surface elevation [m]",
        &series,
    )?;
    Ok((figures, differences))
}

/// Markdown table of surface differences, with the definitions under it.
pub fn difference_table(differences: &[ProfileDifference]) -> String {
    let mut md = String::from(
        "| t [s] | RMS(eta ISPH - eta VOF) [mm] | RMS / initial depth | max [mm] | grid points | mean distance of the isolines [mm] | Hausdorff [mm] |\n|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for d in differences {
        writeln!(
            md,
            "| {:.2} | {:.2} | {:.2} % | {:.1} | {} | {:.2} | {:.1} |",
            d.t_s,
            1e3 * d.rms_m,
            100.0 * d.rms_m / d.depth_m,
            1e3 * d.max_m,
            d.points,
            1e3 * d.mean_distance_m,
            1e3 * d.hausdorff_m
        )
        .unwrap();
    }
    writeln!(
        md,
        "\neta is the elevation of the uppermost surface on a {PROFILE_STEP_M} m grid; the distances compare the whole isolines, which also see overturning parts and the contact with walls.\n"
    )
    .unwrap();
    md
}

/// Velocity vectors, pressure and (with LES) the turbulence parameter of the ISPH particles at
/// each time, from `fields/t_<t>.vtu`, over `extent`; with their Markdown.
pub fn field_panels(
    name: &str,
    isph_dir: &Path,
    times: &[f64],
    extent: ((f64, f64), (f64, f64)),
    figs: &Path,
) -> Result<(Vec<PathBuf>, String), CompareError> {
    let mut figures = Vec::new();
    let mut md = String::new();
    let ((ex0, ex1), (ey0, ey1)) = extent;
    let inside = |p: &(f64, f64)| p.0 >= ex0 && p.0 <= ex1 && p.1 >= ey0 && p.1 <= ey1;
    for &t in times {
        let f = read_particles(
            &isph_dir
                .join("fields")
                .join(format!("{}.vtu", isph::output::time_label(t))),
        )?;
        // no dot in a figure name: the extension is set on the stem
        let label = format!("t{:04.0}ms", 1e3 * t);
        // about 900 arrows: one particle in k
        let k = (f.pos.iter().filter(|p| inside(p)).count() / 900).max(1);
        let arrows: Vec<(f64, f64, f64, f64)> = f
            .pos
            .iter()
            .zip(&f.vel)
            .filter(|(p, _)| inside(p))
            .step_by(k)
            .map(|(p, v)| (p.0, p.1, v.0, v.1))
            .collect();
        let stem = figs.join(format!("velocity_{name}_{label}"));
        figures.push(vector_chart(
            &stem,
            &format!("{name} at t = {t} s: velocity (paper Figs. 10, 11)"),
            &arrows,
            0.02,
            extent,
        )?);
        writeln!(md, "![velocity {t}](figures/velocity_{name}_{label}.png)\n").unwrap();
        for (key, field, caption) in [
            ("pressure", "pressure", "pressure [Pa] (paper Figs. 12, 13)"),
            (
                "turbulence",
                "turbulence_parameter",
                "turbulence parameter mu_t / mu (Eq. 8, paper Figs. 14, 15)",
            ),
        ] {
            let Some(values) = f.scalars.get(field) else { continue };
            let pts: Vec<(f64, f64, f64)> = f
                .pos
                .iter()
                .zip(values)
                .filter(|(p, _)| inside(p))
                .map(|(p, &v)| (p.0, p.1, v))
                .collect();
            let lo = pts.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
            let stem = figs.join(format!("{key}_{name}_{label}"));
            figures.push(particle_chart(
                &stem,
                &format!("{name} at t = {t} s: {caption}"),
                &pts,
                (lo, hi),
                extent,
                &[],
            )?);
            writeln!(md, "![{key} {t}](figures/{key}_{name}_{label}.png)\n").unwrap();
        }
    }
    Ok((figures, md))
}

/// Overlays, differences, particle fields and the density-error figure of one gate scene.
pub fn report(
    scene: &Scene,
    isph_dir: &Path,
    vof: &VofResult,
    reference_levels: &[(f64, PathBuf)],
    figs: &Path,
    s: &Summary,
) -> Result<GateReport, CompareError> {
    let name = &scene.name;
    let (mut figures, differences) = surface_overlay(
        scene,
        isph_dir,
        vof,
        &PROFILE_TIMES,
        figs,
        &format!("{name}: free surface, ISPH against VOF (paper Figs. 8, 9)"),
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
    md.push_str(&difference_table(&differences));
    let bands = crate::uncertainty::bands_at(scene, reference_levels, isph_dir, &PROFILE_TIMES);
    if reference_levels.len() >= 3 {
        let cells = [reference_levels[0].0, reference_levels[1].0, reference_levels[2].0];
        md.push('\n');
        md.push_str(&crate::uncertainty::band_markdown(&bands, cells));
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
    let plate = scene
        .walls
        .iter()
        .position(|w| w.solid_side == isph::boundary::SolidSide::Both);
    let force = match plate {
        Some(k) if scene.output.wall_forces && vof.dir.join("wall_forces.csv").is_file() => {
            let window = (FORCE_WINDOW_S.0, FORCE_WINDOW_S.1.min(scene.numerics.t_end_s));
            let (c, f) = crate::loads::force_comparison(name, isph_dir, &vof.dir, k, 0, window, figs)?;
            figures.extend(f);
            writeln!(
                md,
                "![force on the gate](figures/force_{name}.png)\n\nHorizontal force on the gate plate over {:.2}-{:.2} s: ISPH mean {:.2} N/m, VOF {:.2} N/m; RMS difference {:.2} N/m, {:.1} % of the VOF's mean.\n",
                window.0,
                window.1,
                c.isph_mean_fx_n_m,
                c.vof_mean_fx_n_m,
                c.rms_fx_n_m,
                100.0 * c.relative_rms()
            )
            .unwrap();
            Some(c)
        }
        Some(_) if scene.output.wall_forces => {
            md.push_str("The VOF reference has no wall_forces.csv: the force on the gate is not compared.\n\n");
            None
        }
        _ => None,
    };
    let (x0, x1) = tank_x(scene);
    let (panels, panel_md) = field_panels(name, isph_dir, &PROFILE_TIMES, ((x0, x1.min(0.45)), (0.0, 0.16)), figs)?;
    figures.extend(panels);
    md.push_str(&panel_md);
    Ok(GateReport {
        figures,
        markdown: md,
        differences,
        force,
    })
}
