//! `budget.csv` (one row per solver, level, option, quantity and time) and `budget.md` (a
//! table per solver and level, the base runs' ISPH-VOF difference above them).

use super::{Cell, Options, Prepared};
use crate::CompareError;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The files the study wrote.
#[derive(Debug, Clone)]
pub struct Written {
    pub csv: PathBuf,
    pub markdown: PathBuf,
}

fn num(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.6e}"))
}

fn mm(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{:+.1}", 1e3 * x))
}

fn label(p: &Prepared, c: &Cell) -> String {
    c.option.map_or("base".into(), |k| p.options[k].label.clone())
}

pub fn write(opts: &Options, p: &Prepared, cells: &[Cell]) -> Result<Written, CompareError> {
    let times = crate::sensitivity::times(&p.base);
    std::fs::create_dir_all(&p.out).map_err(|e| CompareError::Read {
        path: p.out.display().to_string(),
        message: e.to_string(),
    })?;
    let mut csv = String::from("solver,level_m,option,quantity,t_s,value,shift\n");
    for c in cells.iter().filter(|c| c.failed.is_none()) {
        let name = label(p, c).replace(',', ";");
        for (k, &t) in times.iter().enumerate() {
            let _ = writeln!(
                csv,
                "{},{},{name},front_m,{t},{},{}",
                c.solver,
                c.level_m,
                num(c.front_m[k]),
                num(c.front_shift_m[k])
            );
            if c.option.is_some() {
                let _ = writeln!(
                    csv,
                    "{},{},{name},surface_rms_shift_m,{t},,{}",
                    c.solver,
                    c.level_m,
                    num(c.surface_shift_m[k])
                );
            }
        }
        if c.runout_m.is_some() {
            let _ = writeln!(
                csv,
                "{},{},{name},runout_m,,{},{}",
                c.solver,
                c.level_m,
                num(c.runout_m),
                num(c.runout_shift_m)
            );
        }
    }
    let csv_path = p.out.join("budget.csv");
    isph::output::write_atomic(&csv_path, csv.as_bytes())?;
    let md = markdown(opts, p, cells, &times);
    let md_path = p.out.join("budget.md");
    isph::output::write_atomic(&md_path, md.as_bytes())?;
    Ok(Written {
        csv: csv_path,
        markdown: md_path,
    })
}

fn markdown(opts: &Options, p: &Prepared, cells: &[Cell], times: &[f64]) -> String {
    let mut md = String::new();
    let ts = times.iter().map(|t| format!("{t}")).collect::<Vec<_>>().join(" / ");
    let _ = writeln!(md, "# Model-form budget: {}\n", p.base.name);
    let _ = writeln!(
        md,
        "How far each modelling choice moves the front and the free surface, each option alone \
         against the base run of the same solver and level (`compare budget`). Front shifts in mm \
         at t = {ts} s, (option - base); surface: RMS of the elevation's shift in mm. `n/a`: the \
         option has no counterpart in that solver; `not run`: it has, but the VOF ran no options; \
         `failed`: the run stopped (its reason above).\n"
    );
    let _ = writeln!(md, "Options:\n");
    for o in &p.options {
        let solvers = match (o.isph, o.vof) {
            (true, true) => "ISPH and VOF",
            (true, false) => "ISPH only",
            (false, true) => "VOF only",
            (false, false) => "neither",
        };
        let _ = writeln!(md, "- **{}**: `{}` ({solvers})", o.label, o.spec);
    }
    if !p.vof_live {
        let _ = writeln!(
            md,
            "\nThe VOF ran no options here (`--vof {}`, or no interFoam on PATH): its tables have the committed base runs only.",
            format!("{:?}", opts.vof).to_lowercase()
        );
    }
    // the thing to explain: the base runs' ISPH - VOF front
    let bases: Vec<&Cell> = cells
        .iter()
        .filter(|c| c.option.is_none() && c.failed.is_none())
        .collect();
    for c in cells.iter().filter(|c| c.failed.is_some()) {
        let _ = writeln!(
            md,
            "\n**{} {} at {} mm failed**: {}",
            c.solver,
            label(p, c),
            1e3 * c.level_m,
            c.failed.as_deref().unwrap_or_default()
        );
    }
    let (isph, vof): (Vec<&Cell>, Vec<&Cell>) = bases.iter().partition(|c| c.solver == "isph");
    if !isph.is_empty() && !vof.is_empty() {
        let _ = writeln!(md, "\n## The base runs' fronts [m]\n");
        let _ = writeln!(
            md,
            "| solver | level [mm] | {} |",
            times
                .iter()
                .map(|t| format!("t = {t} s"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(md, "|---|---:|{}", "---:|".repeat(times.len()));
        for c in isph.iter().chain(&vof) {
            let fr = c
                .front_m
                .iter()
                .map(|f| f.map_or("-".into(), |x| format!("{x:.4}")))
                .collect::<Vec<_>>()
                .join(" | ");
            let _ = writeln!(md, "| {} | {} | {fr} |", c.solver, 1e3 * c.level_m);
        }
        let (fi, fv) = (
            isph.iter().min_by(|a, b| a.level_m.total_cmp(&b.level_m)).unwrap(),
            vof.iter().min_by(|a, b| a.level_m.total_cmp(&b.level_m)).unwrap(),
        );
        let d = times
            .iter()
            .enumerate()
            .map(|(k, _)| match (fi.front_m[k], fv.front_m[k]) {
                (Some(a), Some(b)) => format!("{:+.1} mm ({:+.2} %)", 1e3 * (a - b), 100.0 * (a - b) / b),
                _ => "-".into(),
            })
            .collect::<Vec<_>>()
            .join(" / ");
        let _ = writeln!(
            md,
            "\nISPH ({} mm) - VOF ({} mm), the finest levels: {d} at t = {ts} s (% of the VOF's front).",
            1e3 * fi.level_m,
            1e3 * fv.level_m
        );
    }
    for solver in ["isph", "vof"] {
        let levels: Vec<f64> = {
            let mut l: Vec<f64> = bases.iter().filter(|c| c.solver == solver).map(|c| c.level_m).collect();
            l.sort_by(f64::total_cmp);
            l
        };
        for level in levels {
            let name = if solver == "isph" { "ISPH, dx" } else { "VOF, cell" };
            let _ = writeln!(md, "\n## {name} = {} mm\n", 1e3 * level);
            let runout = p.base.output.arrest.is_some() && solver == "isph";
            let _ = writeln!(
                md,
                "| option | front shift [mm] at {ts} s | front shift / base front [%] | surface RMS shift [mm] |{}",
                if runout { " runout shift [mm] |" } else { "" }
            );
            let _ = writeln!(md, "|---|---:|---:|---:|{}", if runout { "---:|" } else { "" });
            for (k, o) in p.options.iter().enumerate() {
                let here = cells
                    .iter()
                    .find(|c| c.solver == solver && c.level_m == level && c.option == Some(k));
                let exists = if solver == "isph" { o.isph } else { o.vof };
                let why = match here {
                    _ if !exists => Some("n/a"),
                    None => Some("not run"),
                    Some(c) if c.failed.is_some() => Some("failed"),
                    Some(_) => None,
                };
                if let Some(why) = why {
                    let na = if runout { format!(" {why} |") } else { String::new() };
                    let _ = writeln!(md, "| {} | {why} | {why} | {why} |{na}", o.label);
                    continue;
                }
                let c = here.expect("checked above");
                let shift = c.front_shift_m.iter().map(|&v| mm(v)).collect::<Vec<_>>().join(" / ");
                let rel = c
                    .front_shift_m
                    .iter()
                    .zip(&c.front_m)
                    .map(|(s, f)| match (s, f) {
                        (Some(s), Some(f)) => format!("{:+.2}", 100.0 * s / (f - s)),
                        _ => "-".into(),
                    })
                    .collect::<Vec<_>>()
                    .join(" / ");
                let surf = c
                    .surface_shift_m
                    .iter()
                    .map(|v| v.map_or("-".into(), |x| format!("{:.1}", 1e3 * x)))
                    .collect::<Vec<_>>()
                    .join(" / ");
                let ro = if runout {
                    format!(" {} |", mm(c.runout_shift_m))
                } else {
                    String::new()
                };
                let _ = writeln!(md, "| {} | {shift} | {rel} | {surf} |{ro}", o.label);
            }
        }
    }
    md
}
