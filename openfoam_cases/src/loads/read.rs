//! Reads OpenFOAM 1912's probe and force files into the rows of `pressure_probes.csv` and
//! `wall_forces.csv`, in the columns `isph` writes.
//!
//! Each row is the mean of two time steps: the step that ends at the history time and the one
//! before it, read from the every-step function objects. interFoam's pressure on the mud scenes
//! alternates from one step to the next (a two-step mode of its PISO loop; on the submerged gate
//! at 5 mm cells the total vertical wall load swings by +-4 % and the plate's by +-15 %, at
//! 2.5 mm the plate's by more than its mean), so one step's value at the history interval
//! aliases the mode into a slow false swing. The two-step mean cancels it and closes the
//! momentum balance (docs/validation.md, "The VOF's wall loads").
//!
//! The formats, as interFoam 1912 writes them:
//! - `postProcessing/pressureProbes/0/p`: `# Probe k (x y z)` lines, two header lines `#  Probe 0 1 ...`
//!   and `#  Time`, then one line per time: the time and one value per probe;
//! - `postProcessing/<forces>/0/force.dat`: `#` lines, the last of them
//!   `# Time (total_x total_y total_z) (pressure_x pressure_y pressure_z) (viscous_x viscous_y
//!   viscous_z)`, then one line per time in the same layout, the vectors in parentheses.

use super::{forces_name, forces_steps_name, LoadPlan, PROBES, PROBES_STEPS};
use crate::CaseError;
use isph::scene::Scene;
use std::path::Path;

/// Rows of a probe file with `n` probes: (time [s], one value per probe).
pub fn parse_probes(text: &str, n: usize) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Result<Vec<f64>, _> = line.split_whitespace().map(str::parse::<f64>).collect();
        let v = v.map_err(|_| format!("line {}: not a row of numbers: {line}", k + 1))?;
        if v.len() != n + 1 {
            return Err(format!(
                "line {}: {} values after the time, {n} probes expected (OpenFOAM leaves out a probe \
                 it finds in no cell)",
                k + 1,
                v.len().saturating_sub(1)
            ));
        }
        rows.push((v[0], v[1..].to_vec()));
    }
    Ok(rows)
}

/// Rows of a `force.dat`: (time [s], [pressure_x, pressure_y, viscous_x, viscous_y] [N]), the
/// columns found by their names in the last `#` line.
pub fn parse_forces(text: &str) -> Result<Vec<(f64, [f64; 4])>, String> {
    let tokens = |l: &str| -> Vec<String> {
        l.replace(['(', ')', '#'], " ")
            .split_whitespace()
            .map(str::to_string)
            .collect()
    };
    let header = text
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(tokens)
        .find(|t| t.first().is_some_and(|w| w == "Time"))
        .ok_or("no '# Time ...' header line")?;
    let col = |name: &str| {
        header
            .iter()
            .position(|w| w == name)
            .ok_or(format!("no column {name} in the header"))
    };
    let cols = [
        col("pressure_x")?,
        col("pressure_y")?,
        col("viscous_x")?,
        col("viscous_y")?,
    ];
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Result<Vec<f64>, _> = tokens(line).iter().map(|w| w.parse::<f64>()).collect();
        let v = v.map_err(|_| format!("line {}: not a row of numbers: {line}", k + 1))?;
        if v.len() != header.len() {
            return Err(format!(
                "line {}: {} values, the header names {}",
                k + 1,
                v.len(),
                header.len()
            ));
        }
        rows.push((v[0], cols.map(|c| v[c])));
    }
    Ok(rows)
}

/// The header of `pressure_probes.csv` for `n` probes, as `isph` writes it.
pub fn pressure_header(n: usize) -> Vec<String> {
    std::iter::once("t_s".to_string())
        .chain((0..n).map(|k| format!("p_{k}_pa")))
        .collect()
}

/// The header of `wall_forces.csv` for the walls of `scene`, as `isph` writes it.
pub fn force_header(scene: &Scene) -> Vec<String> {
    let mut h = vec!["t_s".to_string()];
    for (k, w) in scene.walls.iter().enumerate() {
        for s in 0..w.points_m.len().saturating_sub(1) {
            for part in ["pressure_fx", "pressure_fy", "viscous_fx", "viscous_fy"] {
                h.push(format!("wall{k}_seg{s}_{part}_n_m"));
            }
        }
    }
    h
}

/// Reads `<case>/postProcessing/<name>/0/<file>`, followed by the same file of every later
/// start time (a run restarted after its start phase, `vof.start_max_dt_s`): their data lines
/// after the last time already read (a restart repeats its first time), their `#` lines dropped.
fn read(case: &Path, name: &str, file: &str) -> Result<String, CaseError> {
    let dir = case.join("postProcessing").join(name);
    let first = dir.join("0").join(file);
    let mut text = std::fs::read_to_string(&first).map_err(|e| CaseError::io(&first, e))?;
    let mut starts: Vec<(f64, std::path::PathBuf)> = std::fs::read_dir(&dir)
        .map_err(|e| CaseError::io(&dir, e))?
        .flatten()
        .filter_map(|e| {
            let t: f64 = e.file_name().to_str()?.parse().ok()?;
            (t > 0.0).then(|| (t, e.path().join(file)))
        })
        .collect();
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let time_of = |l: &str| l.split_whitespace().next().and_then(|t| t.parse::<f64>().ok());
    for (_, path) in starts {
        let last = text
            .lines()
            .rev()
            .find_map(|l| time_of(l.trim()))
            .unwrap_or(f64::NEG_INFINITY);
        let more = std::fs::read_to_string(&path).map_err(|e| CaseError::io(&path, e))?;
        for line in more.lines() {
            let l = line.trim();
            if !l.starts_with('#') && time_of(l).is_some_and(|t| t > last && !same_time(t, last)) {
                text.push_str(line);
                text.push('\n');
            }
        }
    }
    Ok(text)
}

/// Whether two times OpenFOAM wrote [s] are the same one (to its written precision).
fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1e-3)
}

/// Checks that `times` [s] are those of the first source read, `first`; `what` names the
/// source for the error.
fn same_times(first: &[f64], times: &[f64], what: &str) -> Result<(), CaseError> {
    let differ = first.len() != times.len() || first.iter().zip(times).any(|(&a, &b)| !same_time(a, b));
    if differ {
        return Err(CaseError::Sample(format!(
            "{what}: its {} times are not the {} of the other function objects",
            times.len(),
            first.len()
        )));
    }
    Ok(())
}

/// The history times `at` [s] (the rows of the function object at the history interval), each
/// with the mean of the every-step rows `steps` (time, values) at that time and the step before
/// it (the first step alone); `what` names the every-step source for the error.
pub fn two_step_means(at: &[f64], steps: &[(f64, Vec<f64>)], what: &str) -> Result<Vec<(f64, Vec<f64>)>, CaseError> {
    let mut out = Vec::with_capacity(at.len());
    let mut j = 0;
    for &t in at {
        while j < steps.len() && steps[j].0 < t && !same_time(t, steps[j].0) {
            j += 1;
        }
        if j == steps.len() || !same_time(t, steps[j].0) {
            return Err(CaseError::Sample(format!(
                "{what}: no time step at the history time {t} s"
            )));
        }
        let v = match j {
            0 => steps[0].1.clone(),
            _ => steps[j]
                .1
                .iter()
                .zip(&steps[j - 1].1)
                .map(|(a, b)| 0.5 * (a + b))
                .collect(),
        };
        out.push((t, v));
    }
    Ok(out)
}

/// The rows of `pressure_probes.csv` from a finished case: the time, then each probe's gauge
/// pressure [Pa] in the scene's order (interFoam's p less the atmosphere's), the two-step mean.
pub fn pressure_rows(plan: &LoadPlan, case: &Path) -> Result<Vec<Vec<f64>>, CaseError> {
    let n = plan.probes.len();
    let parse = |name: &str| {
        parse_probes(&read(case, name, "p")?, n)
            .map_err(|e| CaseError::Sample(format!("postProcessing/{name}/0/p: {e}")))
    };
    let at: Vec<f64> = parse(PROBES)?.iter().map(|r| r.0).collect();
    let means = two_step_means(&at, &parse(PROBES_STEPS)?, &format!("postProcessing/{PROBES_STEPS}"))?;
    Ok(means
        .into_iter()
        .map(|(t, values)| {
            std::iter::once(t)
                .chain(values.iter().map(|v| v - plan.p_atmosphere_pa))
                .collect()
        })
        .collect())
}

/// The rows of `wall_forces.csv` from a finished case: the time, then for every segment of every
/// wall the pressure and viscous force the fluid exerts on it [N per m of span], the two-step
/// mean; 0 for a segment no cell touches.
pub fn force_rows(plan: &LoadPlan, case: &Path) -> Result<Vec<Vec<f64>>, CaseError> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut times: Option<Vec<f64>> = None;
    let width = 1 + 4 * plan.segments.len();
    for (i, seg) in plan.segments.iter().enumerate() {
        if seg.faces.is_empty() {
            continue;
        }
        let parse = |name: &str| {
            parse_forces(&read(case, name, "force.dat")?)
                .map(|r| r.into_iter().map(|(t, f)| (t, f.to_vec())).collect::<Vec<_>>())
                .map_err(|e| CaseError::Sample(format!("postProcessing/{name}/0/force.dat: {e}")))
        };
        let (name, steps) = (forces_name(&seg.name()), forces_steps_name(&seg.name()));
        let t: Vec<f64> = parse(&name)?.iter().map(|r| r.0).collect();
        let parsed = two_step_means(&t, &parse(&steps)?, &format!("postProcessing/{steps}"))?;
        match &times {
            Some(first) => same_times(first, &t, &format!("postProcessing/{name}"))?,
            None => {
                rows = t
                    .iter()
                    .map(|&t| {
                        let mut r = vec![0.0; width];
                        r[0] = t;
                        r
                    })
                    .collect();
                times = Some(t);
            }
        }
        for (row, (_, f)) in rows.iter_mut().zip(&parsed) {
            for (c, v) in f.iter().enumerate() {
                row[1 + 4 * i + c] = v / plan.dz_m;
            }
        }
    }
    Ok(rows)
}
