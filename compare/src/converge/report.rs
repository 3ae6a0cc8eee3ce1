//! The markdown and figures of a convergence study, rendered from its plain results.

use super::{BandRow, DtRule, ErrorRow, Level, Options, OrderRow, SlopeRow};
use crate::plot::{self, Series, Style, PALETTE};
use crate::quantity::{ETA_HALF_M, ETA_QUARTER_M, ETA_THREE_QUARTERS_M, FRONT_M};
use crate::CompareError;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Error against h (log-log, with slopes 1 and 2) and error against wall time (both solvers).
pub fn figures(
    opts: &Options,
    levels: &[Level],
    errors: &[ErrorRow],
    times: &[f64],
) -> Result<Vec<PathBuf>, CompareError> {
    let name = &opts.scene.name;
    let dir = opts.out.join("figures");
    let mut out = Vec::new();
    let mut series = Vec::new();
    let mut anchor: Option<(f64, f64)> = None;
    for (k, &t) in times.iter().enumerate() {
        for (solver, marker) in [("isph", "ISPH"), ("vof", "VOF")] {
            let pts: Vec<(f64, f64)> = errors
                .iter()
                .filter(|e| e.solver == solver && e.t_s == t && e.rms_vs_vof_finest_m.is_finite())
                .map(|e| (e.h_m * 1e3, e.rms_vs_vof_finest_m * 1e3))
                .collect();
            if pts.is_empty() {
                continue;
            }
            if solver == "isph" && anchor.is_none() {
                anchor = pts.iter().cloned().reduce(|a, b| if a.0 > b.0 { a } else { b });
            }
            series.push(Series {
                label: format!("{marker}, t = {t} s"),
                points: pts,
                style: if solver == "isph" { Style::Line } else { Style::Markers },
                color: PALETTE[(2 * k + (solver == "vof") as usize) % PALETTE.len()],
            });
        }
    }
    let h_min = levels.iter().map(|l| l.h_m * 1e3).fold(f64::INFINITY, f64::min);
    if let Some((h0, e0)) = anchor {
        for (p, c) in [(1.0, plot::GREY), (2.0, plot::BLACK_LINE)] {
            series.push(Series {
                label: format!("slope {p}"),
                points: vec![(h0, e0), (h_min, e0 * (h_min / h0).powf(p))],
                style: Style::Line,
                color: c,
            });
        }
    }
    if !series.is_empty() {
        out.extend(plot::loglog_chart(
            &dir.join(format!("{name}_error_vs_h")),
            &format!("{name}: free-surface RMS against the finest VOF"),
            "particle spacing or cell size [mm]",
            "RMS of eta - eta_VOF,finest [mm]",
            &series,
        )?);
    }
    // cost-accuracy: the error at the last time against wall time
    if let Some(&t) = times.last() {
        let mut series = Vec::new();
        for (k, (solver, lab)) in [("isph", "ISPH"), ("vof", "VOF (interFoam)")].iter().enumerate() {
            let pts: Vec<(f64, f64)> = errors
                .iter()
                .filter(|e| e.solver == *solver && e.t_s == t && e.rms_vs_vof_finest_m.is_finite() && e.wall_s > 0.0)
                .map(|e| (e.wall_s, e.rms_vs_vof_finest_m * 1e3))
                .collect();
            if !pts.is_empty() {
                series.push(Series {
                    label: lab.to_string(),
                    points: pts,
                    style: Style::Line,
                    color: PALETTE[k],
                });
            }
        }
        if !series.is_empty() {
            out.extend(plot::loglog_chart(
                &dir.join(format!("{name}_error_vs_time")),
                &format!("{name}: error against cost at t = {t} s (2 cores)"),
                "wall time [s]",
                "RMS of eta - eta_VOF,finest [mm]",
                &series,
            )?);
        }
    }
    Ok(out)
}

/// `converge.md`: the levels, the errors, the slopes of the norms and the Richardson orders.
pub fn markdown(
    opts: &Options,
    levels: &[Level],
    errors: &[ErrorRow],
    orders: &[OrderRow],
    slopes: &[SlopeRow],
    bands: &[BandRow],
    figures: &[PathBuf],
) -> String {
    let mut md = format!("# Convergence study: {}\n\n", opts.scene.name);
    md.push_str(match opts.dt_rule {
        DtRule::Scaled => {
            "Time step proportional to h (`--dt-rule scaled`): ISPH's the scene's step times dx / dx_scene, \
             interFoam's maxDeltaT through the finest VOF level's (its Courant limit maxCo h / |U| scales \
             with h too). With a first-order time scheme the measured order is then min(p_space, 1).\n\n"
        }
        DtRule::Fixed => {
            "Time step fixed (`--dt-rule fixed`): the scene's at every ISPH level, vof.max_dt_s at every VOF \
             level (`--fine-max-dt` below the scene's cell); the time error does not fall with h.\n\n"
        }
    });
    md.push_str(
        "| solver | h [mm] | particles or cells | dt [ms] | steps | wall [s] | source |\n|---|---:|---:|---:|---:|---:|---|\n",
    );
    for l in levels {
        writeln!(
            md,
            "| {} | {:.3} | {} | {:.4} | {} | {:.1} | {} |",
            l.solver,
            l.h_m * 1e3,
            l.size,
            l.dt_s * 1e3,
            l.steps,
            l.wall_s,
            l.source
        )
        .unwrap();
    }
    md.push_str(
        "\nFree-surface RMS differences (mm) against the finest VOF level and the solver's own finest level:\n\n",
    );
    let (x0, x1) = crate::gate::tank_x(&opts.scene);
    let st = |f: f64| (x0 + f * (x1 - x0)) * 1e3;
    writeln!(
        md,
        "| solver | h [mm] | t [s] | vs finest VOF | vs own finest | front [m] | eta({:.0} mm) | eta({:.0} mm) | eta({:.0} mm) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        st(0.25),
        st(0.5),
        st(0.75)
    )
    .unwrap();
    for e in errors {
        writeln!(
            md,
            "| {} | {:.3} | {} | {:.2} | {:.2} | {:.4} | {:.2} | {:.2} | {:.2} |",
            e.solver,
            e.h_m * 1e3,
            e.t_s,
            e.rms_vs_vof_finest_m * 1e3,
            e.rms_vs_own_finest_m * 1e3,
            e.functional(&FRONT_M),
            e.functional(&ETA_QUARTER_M) * 1e3,
            e.functional(&ETA_HALF_M) * 1e3,
            e.functional(&ETA_THREE_QUARTERS_M) * 1e3
        )
        .unwrap();
    }
    md.push_str("\nObserved order of the error norms (least-squares slope of ln RMS against ln h):\n\n| solver | norm | t [s] | levels | slope |\n|---|---|---:|---:|---:|\n");
    for s in slopes {
        writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} |",
            s.solver, s.norm, s.t_s, s.levels, s.slope
        )
        .unwrap();
    }
    md.push_str("\nRichardson order and GCI (three finest levels; Celik et al. 2008, safety factor 1.25):\n\n| solver | quantity | t [s] | phi1 | phi2 | phi3 | order | GCI fine | ratio | verdict |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for o in orders {
        writeln!(
            md,
            "| {} | {} | {} | {:.5} | {:.5} | {:.5} | {:.2} | {:.2} % | {:.2} | {} |",
            o.solver,
            o.quantity,
            o.t_s,
            o.phi1,
            o.phi2,
            o.phi3,
            o.order,
            100.0 * o.gci_fine,
            o.asymptotic_ratio,
            o.verdict
        )
        .unwrap();
    }
    md.push_str(&band_table(bands));
    md.push_str("\nFigures:\n\n");
    for f in figures.iter().filter(|f| f.extension().is_some_and(|e| e == "png")) {
        let rel = f.strip_prefix(&opts.out).unwrap_or(f);
        writeln!(md, "![{}]({})", rel.display(), rel.display()).unwrap();
    }
    md
}

/// The ISPH levels against the finest VOF level's own uncertainty, per region (`crate::uncertainty`).
fn band_table(bands: &[BandRow]) -> String {
    if bands.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "\nISPH against the finest VOF level, read against that level's own discretisation uncertainty \
         (fine-level GCI of the surface elevation at every station over the three finest VOF levels, \
         with the region's median local order capped at 2; `crate::uncertainty`). Inside: the RMS \
         difference is at most the band's RMS.\n\n\
         | t [s] | ISPH dx [mm] | region | x [m] | stations (monotone) | VOF order | VOF band RMS [mm] | ISPH - VOF RMS [mm] | stations inside | verdict |\n\
         |---:|---:|---|---|---:|---:|---:|---:|---:|---|\n",
    );
    for r in bands {
        writeln!(
            md,
            "| {} | {:.3} | {} |",
            r.t_s,
            r.isph_h_m * 1e3,
            crate::uncertainty::band_cells(&r.band, true)
        )
        .unwrap();
    }
    md
}
