//! The markdown of `report.md`, rendered from the plain results of `compare reproduce`.

use super::bounds::{self, BoundRow};
use super::{HydrostaticCheck, WaterCase};
use isph::run::Summary;
use std::fmt::Write as _;

/// Everything the report shows.
pub struct Contents<'a> {
    /// `--quick` (coarse, short runs).
    pub quick: bool,
    /// The version of `isph` that made the results.
    pub version: &'a str,
    pub hydrostatic: &'a HydrostaticCheck,
    pub water: &'a [WaterCase],
    /// The finished sections of the mud dam break, the gates and the landslide, in order.
    pub sections: &'a [String],
    /// (scene, "live" or "committed") of every VOF reference used.
    pub vof_sources: &'a [(String, &'static str)],
    pub summaries: &'a [Summary],
    /// Rows of errors.csv.
    pub error_rows: usize,
    /// The stated bounds evaluated on errors.csv (bounds.csv).
    pub bounds: &'a [BoundRow],
}

/// The whole report.
pub fn markdown(c: &Contents) -> String {
    let mut md = String::new();
    writeln!(md, "# Validation report\n").unwrap();
    writeln!(
        md,
        "Produced by `compare reproduce`{}; ISPH results by `isph` {} (divergence-free projection, paper Sec. 3b).\n",
        if c.quick { " --quick (coarse, short runs)" } else { "" },
        c.version
    )
    .unwrap();
    writeln!(md, "Scope: the water cases of the ISPH core (tank at rest, two dam breaks), the mud dam break of the paper (case 4a), mud under a gate (case 4b) and the submarine landslide (the paper's third case), the last three against OpenFOAM VOF references (interFoam, multiphaseInterFoam for the landslide) generated from the same scene files.\n").unwrap();
    md.push_str(&hydrostatic(c.hydrostatic));
    for w in c.water {
        md.push_str(&water(w));
    }
    for s in c.sections {
        md.push_str(s);
    }
    writeln!(
        md,
        "VOF references used: {}.\n",
        c.vof_sources
            .iter()
            .map(|(n, s)| format!("{n} ({s})"))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();
    md.push_str(&stated_bounds(c.bounds, c.quick));
    md.push_str(&demand(c.summaries));
    writeln!(
        md,
        "\nAll error values: `errors.csv` ({} rows: scene, reference, quantity, time).",
        c.error_rows
    )
    .unwrap();
    md
}

/// The tank at rest.
fn hydrostatic(hydro: &HydrostaticCheck) -> String {
    let mut md = String::new();
    writeln!(md, "## Tank at rest (`hydrostatic.toml`)\n").unwrap();
    writeln!(md, "| quantity | value | criterion |\n|---|---:|---|").unwrap();
    writeln!(
        md,
        "| bottom pressure from a linear fit of P(y) | {:.1} Pa | rho g H = {:.1} Pa within 2 % |",
        hydro.bottom_pressure_pa, hydro.rho_g_h_pa
    )
    .unwrap();
    writeln!(md, "| its error | {:+.2} % | |", 100.0 * hydro.bottom_pressure_error).unwrap();
    writeln!(
        md,
        "| error of the fitted gradient -dP/dy against rho g | {:+.2} % | |",
        100.0 * hydro.gradient_error
    )
    .unwrap();
    writeln!(
        md,
        "| RMS deviation from the linear profile / rho g H | {:.2} % | |",
        100.0 * hydro.profile_nonlinearity
    )
    .unwrap();
    writeln!(
        md,
        "| largest speed / sqrt(g H) at t_end | {:.2} % | below 1 % |\n",
        100.0 * hydro.max_speed_m_s / hydro.sqrt_gh_m_s
    )
    .unwrap();
    md
}

/// One water dam break: its run, front figure and errors against every reference.
fn water(w: &WaterCase) -> String {
    let (s, name) = (&w.summary, &w.name);
    let mut md = String::new();
    writeln!(md, "## {} (`{}`)\n", w.title, w.scene_file).unwrap();
    writeln!(
        md,
        "{} fluid particles, dx = {:.5} m, {} steps, {:.1} s wall.\n",
        s.fluid_particles, s.dx_m, s.steps, s.wall_time_s
    )
    .unwrap();
    writeln!(md, "![front](figures/front_{name}.png)\n").unwrap();
    writeln!(
        md,
        "| reference | T | Z reference | Z ISPH | error |\n|---|---:|---:|---:|---:|"
    )
    .unwrap();
    for e in &w.errors {
        writeln!(
            md,
            "| {} | {:.3} | {:.3} | {:.3} | {:+.1} % |",
            e.reference,
            e.t_nondim,
            e.z_reference,
            e.z_simulated,
            100.0 * e.relative_error
        )
        .unwrap();
    }
    writeln!(md).unwrap();
    md
}

/// The bounds the README and docs state, against this run's errors.
fn stated_bounds(rows: &[BoundRow], quick: bool) -> String {
    let mut md = String::new();
    writeln!(md, "## Stated bounds\n").unwrap();
    writeln!(
        md,
        "The bounds the README and docs state for the full-scale landslide, gate and mud results (`data/{}`), evaluated on this run's `errors.csv`; also in `bounds.csv`. A benchmark, not a gate: a bound that no longer holds does not fail the run; it says which statement of the documents today's results no longer bear out.{}\n",
        bounds::FILE,
        if quick {
            " This is a --quick run (coarse, short): the bounds are stated for the full-scale runs and do not apply to it."
        } else {
            ""
        }
    )
    .unwrap();
    writeln!(
        md,
        "| scene | quantity | t | measured | stated bound | source | verdict |\n|---|---|---:|---:|---:|---|---|"
    )
    .unwrap();
    for r in rows {
        writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.quantity,
            r.t,
            bounds::measured(r),
            bounds::stated(r),
            r.source.replace('|', "\\|"),
            r.verdict.label()
        )
        .unwrap();
    }
    writeln!(md, "\n{}.\n", bounds::summary(rows)).unwrap();
    md
}

/// The cost table (cf. paper Table 2).
fn demand(summaries: &[Summary]) -> String {
    let mut md = String::new();
    writeln!(md, "## Computational demand (cf. paper Table 2)\n").unwrap();
    writeln!(md, "| scene | fluid particles | steps | wall time [s] | mean Poisson iterations | threads |\n|---|---:|---:|---:|---:|---:|").unwrap();
    for s in summaries {
        writeln!(
            md,
            "| {} | {} | {} | {:.1} | {:.1} | {} |",
            s.scene, s.fluid_particles, s.steps, s.wall_time_s, s.mean_poisson_iterations, s.threads
        )
        .unwrap();
    }
    md
}
