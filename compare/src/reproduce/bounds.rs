//! The bounds the README and docs state for the full-scale results of `compare reproduce`: read
//! from `data/benchmark_bounds.toml` (the form of the CI gate's limits, by its strict reader
//! `ci_gate::limits`, each quantity a row name of `errors.csv`) and evaluated on the rows of the
//! errors table the run has just computed: which still hold, which no longer hold, and which
//! have no row to be checked on. A benchmark report, not a gate: `reproduce` writes `bounds.csv`
//! and the report's "Stated bounds" section and says which no longer hold, but does not fail.

use crate::ci_gate::limits::{self, Bound, Limit, LimitQuantity};
use crate::errors::ErrorRow;
use crate::quantity;
use crate::table::err;
use crate::CompareError;
use polars::prelude::*;
use std::path::Path;

/// The stated bounds' file in the data directory.
pub const FILE: &str = "benchmark_bounds.toml";

/// A bound's time and a row's are the same output time within this [s] (or T).
const SAME_TIME: f64 = 1e-9;

/// A quantity of `errors.csv`, by its name there (`quantity::reported_unit`).
#[derive(Debug, Clone, PartialEq)]
pub struct Reported {
    pub name: String,
    pub unit: &'static str,
}

impl LimitQuantity for Reported {
    fn resolve(name: &str) -> Option<Reported> {
        quantity::reported_unit(name).map(|unit| Reported {
            name: name.to_string(),
            unit,
        })
    }

    fn allowed() -> String {
        let mut names: Vec<&str> = quantity::reported().iter().map(|q| q.0).collect();
        names.push(quantity::GAUGE_SURFACE_RMS.name);
        names.join(", ")
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn unit(&self) -> &'static str {
        self.unit
    }

    /// Every row of `errors.csv` has a time (the landslide's whole-history rows its end time).
    fn whole_run(&self) -> bool {
        false
    }

    /// A probe's rows name the experiment's sensor or the VOF.
    fn rows_have_references() -> bool {
        true
    }
}

/// A bound as the README or a doc states it; its `why` names the document and the sentence.
pub type StatedBound = Limit<Reported>;

/// What the evaluation says of one bound at one time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Holds,
    NoLongerHolds,
    /// The errors table has no row for it: nothing was checked.
    NotComputed,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::NoLongerHolds => "NO LONGER HOLDS",
            Verdict::NotComputed => "NOT COMPUTED",
        }
    }
}

/// One stated bound at one time against one row of the errors table (or its absence).
#[derive(Debug, Clone)]
pub struct BoundRow {
    pub scene: String,
    pub quantity: String,
    /// The reference of the errors row ("" when there is no row).
    pub reference: String,
    /// The time of the row [s] (T for the water dam breaks' quantities).
    pub t: f64,
    /// Measured, in `unit`; NaN when not computed.
    pub value: f64,
    pub bound: Bound,
    pub limit: f64,
    pub unit: &'static str,
    /// The document and sentence the bound comes from, with the value as stated.
    pub source: String,
    pub verdict: Verdict,
}

/// The stated bounds of `<data>/benchmark_bounds.toml`.
pub fn read(data: &Path) -> Result<Vec<StatedBound>, CompareError> {
    limits::read(&data.join(FILE))
}

/// Every bound at each of its times against the rows of the same scene, quantity and time (one
/// result per matching row, of any reference or of those containing the bound's `reference`); a
/// NaN value does not hold, and no row at all is a `NotComputed` result, never a pass.
pub fn evaluate(bounds: &[StatedBound], rows: &[ErrorRow]) -> Vec<BoundRow> {
    let mut out = Vec::new();
    for b in bounds {
        for &t in &b.times_s {
            let result = |reference: &str, value: f64, verdict: Verdict| BoundRow {
                scene: b.scene.clone(),
                quantity: b.quantity.name.clone(),
                reference: reference.to_string(),
                t,
                value,
                bound: b.bound,
                limit: b.limit,
                unit: b.quantity.unit,
                source: b.why.clone(),
                verdict,
            };
            let matching: Vec<&ErrorRow> = rows
                .iter()
                .filter(|r| {
                    r.scene == b.scene
                        && r.quantity == b.quantity.name
                        && (r.t - t).abs() <= SAME_TIME
                        && b.reference.as_ref().is_none_or(|s| r.reference.contains(s.as_str()))
                })
                .collect();
            if matching.is_empty() {
                out.push(result("", f64::NAN, Verdict::NotComputed));
            }
            for r in matching {
                let verdict = if b.bound.passes(r.value, b.limit) {
                    Verdict::Holds
                } else {
                    Verdict::NoLongerHolds
                };
                out.push(result(&r.reference, r.value, verdict));
            }
        }
    }
    out
}

/// A value of `quantity` (in `unit`) as the report shows it: lengths in mm, ratios in %, an
/// impact time's error in T = t sqrt(g/H).
pub fn show(value: f64, unit: &str, quantity: &str) -> String {
    match unit {
        "m" => format!("{:.2} mm", 1e3 * value),
        _ if quantity == quantity::IMPACT_TIME_ERROR.name => format!("{value:.3} T"),
        _ => format!("{:.2} %", 100.0 * value),
    }
}

/// The measured value of a row as the report shows it ("no row" when not computed).
pub fn measured(r: &BoundRow) -> String {
    match r.verdict {
        Verdict::NotComputed => "no row".into(),
        _ => show(r.value, r.unit, &r.quantity),
    }
}

/// The stated bound of a row, e.g. "<= 4.20 mm".
pub fn stated(r: &BoundRow) -> String {
    format!("{} {}", r.bound.symbol(), show(r.limit, r.unit, &r.quantity))
}

/// The one-line summary: how many hold, and which no longer hold or were not computed.
pub fn summary(rows: &[BoundRow]) -> String {
    let of = |v: Verdict| rows.iter().filter(|r| r.verdict == v).collect::<Vec<_>>();
    let list = |rs: &[&BoundRow]| {
        rs.iter()
            .map(|r| {
                format!(
                    "{} {} at t = {} ({}, stated {})",
                    r.scene,
                    r.quantity,
                    r.t,
                    measured(r),
                    stated(r)
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let (broken, missing) = (of(Verdict::NoLongerHolds), of(Verdict::NotComputed));
    let mut line = format!(
        "stated bounds: {} hold, {} no longer hold",
        of(Verdict::Holds).len(),
        broken.len()
    );
    if !broken.is_empty() {
        line.push_str(&format!(": {}", list(&broken)));
    }
    if !missing.is_empty() {
        line.push_str(&format!("; {} not computed: {}", missing.len(), list(&missing)));
    }
    line
}

/// The rows as a DataFrame (`bounds.csv`).
pub fn frame(rows: &[BoundRow]) -> Result<DataFrame, CompareError> {
    let text = |f: fn(&BoundRow) -> &str| rows.iter().map(f).collect::<Vec<_>>();
    df!(
        "scene" => text(|r| &r.scene),
        "quantity" => text(|r| &r.quantity),
        "reference" => text(|r| &r.reference),
        "t" => rows.iter().map(|r| r.t).collect::<Vec<_>>(),
        "measured" => rows.iter().map(|r| r.value).collect::<Vec<_>>(),
        "bound" => text(|r| r.bound.symbol()),
        "limit" => rows.iter().map(|r| r.limit).collect::<Vec<_>>(),
        "unit" => text(|r| r.unit),
        "verdict" => text(|r| r.verdict.label()),
        "source" => text(|r| &r.source),
    )
    .map_err(err)
}

/// Writes the rows to `path` as CSV, whole or not at all (the table writer of `errors.csv`).
pub fn write_csv(path: &Path, rows: &[BoundRow]) -> Result<(), CompareError> {
    crate::table::write_csv(&mut frame(rows)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_row(scene: &str, quantity: &str, t: f64, value: f64) -> ErrorRow {
        ErrorRow {
            scene: scene.into(),
            reference: "VOF interFoam (committed)".into(),
            quantity: quantity.into(),
            t,
            value,
            unit: quantity::reported_unit(quantity).unwrap(),
        }
    }

    const BOUNDS: &str = r#"
[[limit]]
scene = "gate_regular"
quantity = "surface_rms"
times_s = [0.12, 0.19]
bound = "at_most"
limit = 0.0042
unit = "m"
why = "README: 1.9-4.2 mm RMS"

[[limit]]
scene = "dambreak_mud"
quantity = "front_error_of_travel"
times_s = [0.3]
bound = "at_least"
limit = 0
unit = "1"
why = "docs/validation.md: always slightly ahead"

[[limit]]
scene = "landslide"
quantity = "gauge_x0.5m_surface_rms"
times_s = [1.0]
bound = "at_most"
limit = 0.0066
unit = "m"
why = "README: gauges 4.6-6.6 mm RMS"
"#;

    #[test]
    fn bounds_hold_break_or_are_reported_missing() {
        let bounds = limits::parse::<Reported>(BOUNDS).unwrap();
        let rows = vec![
            error_row("gate_regular", "surface_rms", 0.12, 0.0042),
            error_row("gate_regular", "surface_rms", 0.19, 0.0043),
            // another scene, quantity or time is not the bound's row
            error_row("gate_submerged", "surface_rms", 0.12, 0.001),
            error_row("gate_regular", "surface_max", 0.12, 0.001),
            error_row("dambreak_mud", "front_error_of_travel", 0.3, -0.01),
            error_row("landslide", "gauge_x0.5m_surface_rms", 0.5, 0.001),
        ];
        let r = evaluate(&bounds, &rows);
        assert_eq!(r.len(), 4, "{r:?}");
        assert_eq!((r[0].t, r[0].value, r[0].verdict), (0.12, 0.0042, Verdict::Holds));
        assert_eq!((r[1].t, r[1].verdict), (0.19, Verdict::NoLongerHolds));
        assert_eq!(r[1].source, "README: 1.9-4.2 mm RMS");
        assert_eq!(r[2].verdict, Verdict::NoLongerHolds, "ISPH behind VOF: {:?}", r[2]);
        assert_eq!(r[3].quantity, "gauge_x0.5m_surface_rms");
        assert_eq!(r[3].verdict, Verdict::NotComputed, "no row at t = 1 s: {:?}", r[3]);
        assert!(r[3].value.is_nan() && r[3].reference.is_empty());
        let line = summary(&r);
        assert!(line.starts_with("stated bounds: 1 hold, 2 no longer hold: "), "{line}");
        assert!(
            line.contains("gate_regular surface_rms at t = 0.19 (4.30 mm, stated <= 4.20 mm)"),
            "{line}"
        );
        assert!(line.contains("dambreak_mud front_error_of_travel at t = 0.3 (-1.00 %, stated >= 0.00 %)"));
        assert!(
            line.ends_with("; 1 not computed: landslide gauge_x0.5m_surface_rms at t = 1 (no row, stated <= 6.60 mm)")
        );
        // a NaN value does not hold
        let nan = evaluate(
            &bounds[..1],
            &[error_row("gate_regular", "surface_rms", 0.12, f64::NAN)],
        );
        assert_eq!(nan[0].verdict, Verdict::NoLongerHolds);
        assert_eq!(nan[1].verdict, Verdict::NotComputed);
    }

    #[test]
    fn a_bound_with_a_reference_checks_only_the_rows_naming_it() {
        let text = r#"
[[limit]]
scene = "dambreak_water_lobovsky"
quantity = "plateau_mean_relative_error"
times_s = [5.5]
bound = "at_most"
limit = 0.15
unit = "1"
reference = "Lobovsky et al. (2014) S1"
why = "docs/validation.md: S1 within 15 %"
"#;
        let bounds = limits::parse::<Reported>(text).unwrap();
        let row = |reference: &str, value: f64| ErrorRow {
            reference: reference.into(),
            ..error_row("dambreak_water_lobovsky", "plateau_mean_relative_error", 5.5, value)
        };
        let rows = [
            row("Lobovsky et al. (2014) S1, probe 0 at y = 3 mm", 0.066),
            // another sensor, and the VOF at S1, are not the bound's rows
            row("Lobovsky et al. (2014) S3, probe 2 at y = 30 mm", -0.2),
            row("VOF interFoam (committed), probe 0 at y = 3 mm", -0.3),
        ];
        let r = evaluate(&bounds, &rows);
        assert_eq!(r.len(), 1, "{r:?}");
        assert_eq!((r[0].value, r[0].verdict), (0.066, Verdict::Holds));
        assert_eq!(show(0.0216, "1", "impact_time_error"), "0.022 T");
        // with no row naming it, the bound is not computed, not passed
        let r = evaluate(&bounds, &rows[1..]);
        assert_eq!(r[0].verdict, Verdict::NotComputed);
        // an empty reference is refused
        let e = limits::parse::<Reported>(&text.replace("\"Lobovsky et al. (2014) S1\"", "\" \"")).unwrap_err();
        assert!(e.contains("limit[0]") && e.contains(".reference"), "{e}");
        // the CI gate's rows have one reference a scene: its reader refuses the field
        let gate = text
            .replace("plateau_mean_relative_error", "surface_rms")
            .replace("unit = \"1\"", "unit = \"m\"");
        let e = limits::parse::<crate::ci_gate::limits::Gated>(&gate).unwrap_err();
        assert!(e.contains(".reference: given"), "{e}");
    }

    #[test]
    fn the_table_has_one_row_per_result() {
        let bounds = limits::parse::<Reported>(BOUNDS).unwrap();
        let r = evaluate(&bounds, &[error_row("gate_regular", "surface_rms", 0.12, 0.003)]);
        let path = std::env::temp_dir().join(format!("bounds_{}.csv", std::process::id()));
        write_csv(&path, &r).unwrap();
        let back = crate::table::read_csv(&path).unwrap();
        assert_eq!(back.shape(), (4, 10));
        let verdicts = crate::table::str_column(&back, "verdict").unwrap();
        assert_eq!(verdicts, ["holds", "NOT COMPUTED", "NOT COMPUTED", "NOT COMPUTED"]);
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn the_shipped_file_reads_strictly() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let bounds = read(&data).unwrap();
        assert!(bounds.len() >= 10, "{}", bounds.len());
        for b in &bounds {
            assert!(
                b.why.starts_with("README") || b.why.starts_with("docs/"),
                "every bound names its document: {:?}",
                b.why
            );
        }
        // the reader is the gate's: a name errors.csv does not have is refused, listing them
        let e = limits::parse::<Reported>(&BOUNDS.replacen("surface_rms", "surface_rmss", 1)).unwrap_err();
        assert!(e.contains("limit[0]") && e.contains("gauge_x{x}m_surface_rms"), "{e}");
        let e = limits::parse::<Reported>(&BOUNDS.replacen("unit = \"1\"", "unit = \"m\"", 1)).unwrap_err();
        assert!(e.contains("limit[1]") && e.contains(".unit"), "{e}");
        let e = limits::parse::<Reported>(&BOUNDS.replacen("times_s = [1.0]\n", "", 1)).unwrap_err();
        assert!(e.contains("limit[2]") && e.contains(".times_s: missing"), "{e}");
    }
}
