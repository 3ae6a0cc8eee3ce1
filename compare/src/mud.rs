//! The mud dam break of the paper (case 4a): front against time with the inviscid Ritter bound
//! (Fig. 3), Eq. (28) density error against time (Fig. 7), and the particles coloured by speed,
//! pressure and the turbulence parameter at the end (Figs. 4-6).
//!
//! The experiment of Fig. 3 (Komatina & Jovanovic 1997) is not available in digitised form; a
//! user who has it (or any other front record) puts it in
//! `data/experiments/dambreak_mud_front*.csv` (columns `t_s`, `x_front_m`, `#` provenance lines
//! first) and every such file is drawn and compared.

use crate::data::Dataset;
use crate::errors::ErrorRow;
use crate::front::{interpolate, read_front};
use crate::plot::{xy_chart, Series, Style, PALETTE};
use crate::quantity::{self, FrontAt};
use crate::vof::VofResult;
use crate::CompareError;
use isph::run::Summary;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The experiment files the harness picks up: every `data/experiments/dambreak_mud_front*.csv`.
pub const EXPERIMENT_FILE: &str = "dambreak_mud_front.csv";
const EXPERIMENT_PREFIX: &str = "dambreak_mud_front";

/// A front record: (file name, (t [s], x_front [m]) points).
type FrontFile = (String, Vec<(f64, f64)>);

/// Every front file a user has put in `data/experiments/` for this scene.
fn experiment_files(data: &Path) -> Result<Vec<FrontFile>, CompareError> {
    let dir = data.join("experiments");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .filter(|n| n.starts_with(EXPERIMENT_PREFIX) && n.ends_with(".csv"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let mut out = Vec::new();
    for name in names {
        let path = dir.join(&name);
        let d = Dataset::read(&path)?;
        let col = |c: &str| {
            d.columns.iter().position(|n| n == c).ok_or_else(|| CompareError::Read {
                path: path.display().to_string(),
                message: format!("no column '{c}' (a front file has columns t_s and x_front_m)"),
            })
        };
        let (ct, cx) = (col("t_s")?, col("x_front_m")?);
        out.push((name, d.rows.iter().map(|r| (r[ct], r[cx])).collect()));
    }
    Ok(out)
}
/// Ed of Eq. (28) the paper reports at the end of the run (Fig. 7 text).
pub const PAPER_DENSITY_ERROR: f64 = 0.00065;
/// Reservoir length and depth of case 4a [m].
const L0: f64 = 0.5;
const H0: f64 = 0.11;

/// Inviscid Ritter front x_f = L0 + 2 sqrt(g H0) t [m], an upper bound while the negative wave
/// has not reached the back wall (t < L0 / sqrt(g H0) = 0.48 s).
pub fn ritter_front(t: f64) -> f64 {
    L0 + 2.0 * (9.81 * H0).sqrt() * t
}

pub struct MudReport {
    pub figures: Vec<PathBuf>,
    pub markdown: String,
    /// Front against the Ritter bound (margin, while valid) and against VOF (error of the
    /// distance travelled).
    pub errors: Vec<ErrorRow>,
    /// ISPH against VOF free surfaces at 0.2, 0.4 and 0.6 s.
    pub surface_differences: Vec<crate::gate::ProfileDifference>,
}

/// The section of case 4a in the report: figures, markdown, error rows and the surface
/// differences against `vof` (with `scene`, for the overlay).
pub fn report(
    data: &Path,
    run_dir: &Path,
    figs: &Path,
    s: &Summary,
    vof: Option<&VofResult>,
    scene: Option<&isph::Scene>,
) -> Result<MudReport, CompareError> {
    let mut surface_differences = Vec::new();
    let mut isoline_rows = Vec::new();
    let front = read_front(run_dir)?;
    let vof_front = vof.map(|v| read_front(&v.dir)).transpose()?;
    let mut md = String::new();
    writeln!(md, "## Mud dam break, paper case 4a (`dambreak_mud.toml`)\n").unwrap();
    writeln!(
        md,
        "Herschel-Bulkley mud of Table 1, {} fluid particles, dx = {:.4} m, {} steps of {} s, viscous step {}, {:.1} s wall (paper: 3,851 particles, 600 steps, 4,995 s CPU in 2012).\n",
        s.fluid_particles, s.dx_m, s.steps, s.max_dt_s, s.viscous_step, s.wall_time_s
    )
    .unwrap();
    if let Some(v) = vof {
        writeln!(
            md,
            "VOF reference ({}): interFoam, {} cells of {:.4} m, {:.0} s.\n",
            v.source, v.cells, v.cell_m, v.execution_time_s
        )
        .unwrap();
    }
    // the output times of the paper's Figs. 2 and 4-6 the run reached
    let times: Vec<f64> = [0.2, 0.4, 0.6]
        .into_iter()
        .filter(|&t| t <= s.t_reached_s + 1e-9)
        .collect();
    let mut figures = Vec::new();
    if let (Some(v), Some(scene)) = (vof, scene) {
        let (overlay, diffs) = crate::gate::surface_overlay(
            scene,
            run_dir,
            v,
            &times,
            figs,
            "Mud dam break: free surface, ISPH against VOF (paper Fig. 2)",
        )?;
        figures = overlay;
        md.push_str(&overlay_markdown(&diffs));
        let levels = crate::uncertainty::committed_levels(&data.join("reference").join(SCENE));
        md.push_str(&levels_front_table(&front, &levels, &times)?);
        if levels.len() >= 3 {
            let bands = crate::uncertainty::bands_at(scene, &levels, run_dir, &times);
            md.push('\n');
            md.push_str(&crate::uncertainty::band_markdown(
                &bands,
                [levels[0].0, levels[1].0, levels[2].0],
            ));
        }
        let reference = format!("VOF interFoam ({})", v.source);
        isoline_rows = diffs
            .iter()
            .filter(|d| d.isph_front_m.is_finite() && d.reference_front_m.is_finite())
            .map(|d| ErrorRow::of(SCENE, &reference, d.t_s, &quantity::ISOLINE_FRONT_ERROR, d))
            .collect();
        surface_differences = diffs;
    }
    let experiments = experiment_files(data)?;
    figures.extend(front_figure(figs, &front, vof.zip(vof_front.as_ref()), &experiments)?);
    let mut errors = Vec::new();
    md.push_str(&front_table(&front, vof.zip(vof_front.as_ref()), s.dx_m, &mut errors));
    md.push_str(&experiment_tables(&front, &experiments, &mut errors));
    let (density, density_md) = density_error(run_dir, figs, s)?;
    figures.extend(density);
    md.push_str(&density_md);
    // particles at the output times (paper Figs. 4-6): velocity vectors, pressure, T.P
    let x_hi = front.last().map_or(1.0, |p| p.1) + 0.05;
    let (panels, panel_md) = crate::gate::field_panels(SCENE, run_dir, &times, ((0.0, x_hi), (0.0, 0.13)), figs)?;
    figures.extend(panels);
    md.push_str(&panel_md);
    errors.extend(isoline_rows);
    // the bed and end-wall probes (issue 22), ISPH against VOF when both wrote them
    if let Some(sc) = scene.filter(|sc| !sc.output.pressure_probes_m.is_empty()) {
        let vof_dir = vof
            .map(|v| v.dir.as_path())
            .filter(|d| d.join("pressure_probes.csv").is_file());
        let probes = crate::loads::report(
            SCENE,
            &sc.output.pressure_probes_m,
            run_dir,
            vof_dir,
            None,
            H0,
            sc.fluid.density_kg_m3,
            -sc.gravity_m_s2[1],
            figs,
        )?;
        figures.extend(probes.figures);
        for p in &probes.probes {
            writeln!(
                md,
                "![pressure at probe {k}](figures/pressure_{SCENE}_p{k}.png)\n",
                k = p.probe
            )
            .unwrap();
        }
        md.push_str(&probes.markdown);
    }
    Ok(MudReport {
        figures,
        markdown: md,
        errors,
        surface_differences,
    })
}

/// The scene's name in the error table.
const SCENE: &str = "dambreak_mud";

/// Latest time at which the Ritter front bounds the front: the negative wave reaches the back
/// wall at t = L0 / sqrt(g H0) [s].
fn ritter_valid_until() -> f64 {
    L0 / (9.81 * H0).sqrt()
}

/// The ISPH front against the front of every committed VOF level at `times` (finest first):
/// the floor of issue 18 reads the distance to the finest, and the levels' own spread is the
/// reference's uncertainty on it.
fn levels_front_table(front: &[(f64, f64)], levels: &[(f64, PathBuf)], times: &[f64]) -> Result<String, CompareError> {
    if levels.len() < 2 {
        return Ok(String::new());
    }
    let fronts = levels
        .iter()
        .map(|(_, d)| read_front(d))
        .collect::<Result<Vec<_>, _>>()?;
    let mut md = String::from(
        "\nThe front against each committed VOF level (ISPH - VOF, % of the VOF's):\n\n| t [s] | ISPH [m] |",
    );
    let mut rule = String::from("|---:|---:|");
    for (cell, _) in levels {
        let _ = write!(md, " VOF {:.2} mm [m] | ISPH - VOF |", 1e3 * cell);
        rule.push_str("---:|---:|");
    }
    let _ = writeln!(md, "\n{rule}");
    for &t in times {
        let Some(x) = interpolate(front, t) else { continue };
        let _ = write!(md, "| {t:.1} | {x:.4} |");
        for f in &fronts {
            match interpolate(f, t) {
                Some(xv) => {
                    let _ = write!(md, " {xv:.4} | {:+.2} % |", 100.0 * (x - xv) / xv);
                }
                None => md.push_str(" | |"),
            }
        }
        md.push('\n');
    }
    Ok(md)
}

/// The overlay's markdown: the figure, the difference table and the fronts by the isoline tips.
fn overlay_markdown(diffs: &[crate::gate::ProfileDifference]) -> String {
    let mut md = String::new();
    writeln!(md, "![surface](figures/surface_dambreak_mud.png)\n").unwrap();
    md.push_str(&crate::gate::difference_table(diffs));
    // the front by one definition for both solvers: the tip of the 0.5 isoline
    writeln!(
        md,
        "Front by the tip of the 0.5 isoline, the same definition for both solvers:\n\n| t [s] | ISPH [m] | VOF [m] | difference [m] |\n|---:|---:|---:|---:|"
    )
    .unwrap();
    for d in diffs {
        let (xa, xb) = (d.isph_front_m, d.reference_front_m);
        if xa.is_finite() && xb.is_finite() {
            writeln!(md, "| {:.1} | {xa:.3} | {xb:.3} | {:+.3} |", d.t_s, xa - xb).unwrap();
        }
    }
    writeln!(md).unwrap();
    md
}

/// The front figure (paper Fig. 3): ISPH, the Ritter bound, VOF and every experiment.
fn front_figure(
    figs: &Path,
    front: &[(f64, f64)],
    vof: Option<(&VofResult, &Vec<(f64, f64)>)>,
    experiments: &[FrontFile],
) -> Result<Vec<PathBuf>, CompareError> {
    let mut series = vec![
        Series {
            label: "ISPH".into(),
            points: front.to_vec(),
            style: Style::Line,
            color: PALETTE[0],
        },
        Series {
            label: "Ritter (inviscid) bound, t < 0.48 s".into(),
            points: (0..=48)
                .map(|k| (k as f64 * 0.01, ritter_front(k as f64 * 0.01)))
                .collect(),
            style: Style::Line,
            color: PALETTE[1],
        },
    ];
    if let Some((v, f)) = vof {
        series.push(Series {
            label: format!("VOF interFoam ({}, {} mm cells)", v.source, 1e3 * v.cell_m),
            points: f.clone(),
            style: Style::Markers,
            color: PALETTE[3],
        });
    }
    for (k, (name, pts)) in experiments.iter().enumerate() {
        series.push(Series {
            label: format!("experiment ({name})"),
            points: pts.clone(),
            style: Style::Markers,
            color: PALETTE[(2 + k) % PALETTE.len()],
        });
    }
    xy_chart(
        &figs.join("front_dambreak_mud"),
        "Mud dam break: front position (paper Fig. 3)",
        "t [s]",
        "x_front [m]",
        &series,
    )
}

/// The front table against the Ritter bound and VOF at 0.1-0.6 s, with its error rows.
fn front_table(
    front: &[(f64, f64)],
    vof: Option<(&VofResult, &Vec<(f64, f64)>)>,
    dx_m: f64,
    errors: &mut Vec<ErrorRow>,
) -> String {
    let t_valid = ritter_valid_until();
    let mut md = String::new();
    writeln!(md, "![front](figures/front_dambreak_mud.png)\n").unwrap();
    writeln!(
        md,
        "| t [s] | x_front ISPH [m] | x_front VOF [m] | Ritter bound [m] | below the bound |\n|---:|---:|---:|---:|---|"
    )
    .unwrap();
    for t in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6] {
        let Some(x) = interpolate(front, t) else { continue };
        if t < t_valid {
            let bound = FrontAt {
                x_m: x,
                reference_m: ritter_front(t),
                reference_start_m: f64::NAN,
            };
            errors.push(ErrorRow::of(
                SCENE,
                "Ritter bound",
                t,
                &quantity::BOUND_MINUS_FRONT,
                &bound,
            ));
        }
        if let Some((v, f)) = vof {
            if let (Some(xv), Some(&(_, x0))) = (interpolate(f, t), f.first()) {
                let reference = format!("VOF interFoam ({})", v.source);
                let at = FrontAt {
                    x_m: x,
                    reference_m: xv,
                    reference_start_m: x0,
                };
                for q in [quantity::FRONT_ERROR, quantity::FRONT_ERROR_OF_TRAVEL] {
                    errors.push(ErrorRow::of(SCENE, &reference, t, &q, &at));
                }
            }
        }
        let bound = if t < t_valid {
            format!("{:.3}", ritter_front(t))
        } else {
            "(not valid)".into()
        };
        let ok = if t < t_valid {
            if x <= ritter_front(t) + 0.5 * dx_m {
                "yes"
            } else {
                "NO"
            }
        } else {
            ""
        };
        let xv = vof
            .and_then(|(_, f)| interpolate(f, t))
            .map_or("-".to_string(), |x| format!("{x:.3}"));
        writeln!(md, "| {t:.1} | {x:.3} | {xv} | {bound} | {ok} |").unwrap();
    }
    md
}

/// A table per experiment file, with its error rows; the note on the missing experiment when
/// there is none.
fn experiment_tables(front: &[(f64, f64)], experiments: &[FrontFile], errors: &mut Vec<ErrorRow>) -> String {
    let mut md = String::new();
    for (name, pts) in experiments {
        writeln!(md, "\nAgainst the experiment in `data/experiments/{name}`:\n").unwrap();
        writeln!(
            md,
            "| t [s] | experiment [m] | ISPH [m] | error |\n|---:|---:|---:|---:|"
        )
        .unwrap();
        for &(t, x) in pts {
            if let Some(xs) = interpolate(front, t) {
                writeln!(md, "| {t:.3} | {x:.3} | {xs:.3} | {:+.1} % |", 100.0 * (xs - x) / x).unwrap();
                let at = FrontAt {
                    x_m: xs,
                    reference_m: x,
                    reference_start_m: f64::NAN,
                };
                errors.push(ErrorRow::of(
                    SCENE,
                    &format!("experiment ({name})"),
                    t,
                    &quantity::FRONT_ERROR,
                    &at,
                ));
            }
        }
    }
    if experiments.is_empty() {
        writeln!(md, "\nThe experiment of the paper's Fig. 3 (Komatina & Jovanovic 1997) is not available in digitised form; put it in `data/experiments/{EXPERIMENT_FILE}` (columns `t_s`, `x_front_m`, `#` provenance lines first; any `{EXPERIMENT_PREFIX}*.csv` is picked up) and this report compares with it.").unwrap();
    }
    md
}

/// The density-error figure (paper Fig. 7) and its paragraph.
fn density_error(run_dir: &Path, figs: &Path, s: &Summary) -> Result<(Vec<PathBuf>, String), CompareError> {
    let derr = Dataset::read(&run_dir.join("density_error.csv"))?;
    let ed: Vec<(f64, f64)> = derr.rows.iter().map(|r| (r[0], 100.0 * r[1])).collect();
    let figures = xy_chart(
        &figs.join("density_error_dambreak_mud"),
        "Mud dam break: density error of Eq. (28) (paper Fig. 7)",
        "t [s]",
        "Ed [%]",
        &[
            Series {
                label: "ISPH, interior particles".into(),
                points: ed,
                style: Style::Line,
                color: PALETTE[0],
            },
            Series {
                label: "paper's final value 0.065 %".into(),
                points: vec![
                    (0.0, 100.0 * PAPER_DENSITY_ERROR),
                    (s.t_reached_s, 100.0 * PAPER_DENSITY_ERROR),
                ],
                style: Style::Line,
                color: PALETTE[1],
            },
        ],
    )?;
    let md = format!(
        "\n![density error](figures/density_error_dambreak_mud.png)\n\nEd at the end: {:.3} % (paper 0.065 %); largest {:.3} %. Mass drift {:.1e}. Largest viscosity {:.0} Pa s: an explicit viscous step would need dt <= {:.2e} s.\n\n",
        100.0 * s.final_density_error,
        100.0 * s.max_density_error,
        s.mass_drift,
        s.max_viscosity_pa_s,
        s.explicit_viscous_dt_limit_s.unwrap_or(f64::NAN)
    );
    Ok((figures, md))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_front_file_a_user_adds_is_picked_up() {
        let data = std::env::temp_dir().join(format!("mud_exp_{}", std::process::id()));
        let dir = data.join("experiments");
        std::fs::create_dir_all(&dir).unwrap();
        for name in [
            "dambreak_mud_front.csv",
            "dambreak_mud_front_run2.csv",
            "other_front.csv",
        ] {
            std::fs::write(
                dir.join(name),
                "# digitised by a user\nt_s,x_front_m\n0.1,0.55\n0.2,0.65\n",
            )
            .unwrap();
        }
        let found = super::experiment_files(&data).unwrap();
        let names: Vec<&str> = found.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(names, ["dambreak_mud_front.csv", "dambreak_mud_front_run2.csv"]);
        assert_eq!(found[0].1, vec![(0.1, 0.55), (0.2, 0.65)]);
        // columns by name, in any order; a file without them is an error
        std::fs::write(dir.join("dambreak_mud_front_run2.csv"), "x_front_m,t_s\n0.7,0.3\n").unwrap();
        assert_eq!(super::experiment_files(&data).unwrap()[1].1, vec![(0.3, 0.7)]);
        std::fs::write(dir.join("dambreak_mud_front_run2.csv"), "time,x\n0.3,0.7\n").unwrap();
        assert!(super::experiment_files(&data).is_err());
        std::fs::remove_dir_all(&data).ok();
    }
}
