//! The error table of a report: one row per scene, reference, quantity and time, held as a
//! polars DataFrame and written as `errors.csv` (columns `scene, reference, quantity, t, value,
//! unit`; t is in seconds, or the dimensionless T = t sqrt(2 g / L) for the water dam breaks, as
//! the quantity name says).

use crate::quantity::Quantity;
use crate::table::err;
use crate::CompareError;
use polars::prelude::*;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct ErrorRow {
    pub scene: String,
    pub reference: String,
    pub quantity: String,
    pub t: f64,
    pub value: f64,
    pub unit: &'static str,
}

impl ErrorRow {
    /// The row of quantity `q` evaluated from `input`.
    pub fn of<T>(scene: &str, reference: &str, t: f64, q: &Quantity<fn(&T) -> f64>, input: &T) -> ErrorRow {
        ErrorRow {
            scene: scene.to_string(),
            reference: reference.to_string(),
            quantity: q.name.to_string(),
            t,
            value: (q.eval)(input),
            unit: q.unit,
        }
    }
}

/// The rows as a DataFrame.
pub fn frame(rows: &[ErrorRow]) -> Result<DataFrame, CompareError> {
    let text = |f: fn(&ErrorRow) -> &str| rows.iter().map(f).collect::<Vec<_>>();
    df!(
        "scene" => text(|r| &r.scene),
        "reference" => text(|r| &r.reference),
        "quantity" => text(|r| r.quantity.as_str()),
        "t" => rows.iter().map(|r| r.t).collect::<Vec<_>>(),
        "value" => rows.iter().map(|r| r.value).collect::<Vec<_>>(),
        "unit" => text(|r| r.unit),
    )
    .map_err(err)
}

/// Writes the rows to `path` as CSV, whole or not at all.
pub fn write_csv(path: &Path, rows: &[ErrorRow]) -> Result<(), CompareError> {
    crate::table::write_csv(&mut frame(rows)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_one_row_per_entry_and_reads_back() {
        let rows = vec![
            ErrorRow {
                scene: "gate_regular".into(),
                reference: "VOF interFoam (committed)".into(),
                quantity: "surface_rms".into(),
                t: 0.12,
                value: 0.0042,
                unit: "m",
            },
            ErrorRow {
                scene: "dambreak_mud".into(),
                reference: "Ritter bound".into(),
                quantity: "bound_minus_front".into(),
                t: 0.2,
                value: 0.19,
                unit: "m",
            },
        ];
        let df = frame(&rows).unwrap();
        assert_eq!(df.shape(), (2, 6));
        let path = std::env::temp_dir().join(format!("errors_{}.csv", std::process::id()));
        write_csv(&path, &rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("scene,reference,quantity,t,value,unit"));
        assert_eq!(
            lines.next(),
            Some("gate_regular,VOF interFoam (committed),surface_rms,0.12,0.0042,m")
        );
        assert_eq!(lines.count(), 1);
        let back = crate::table::read_csv(&path).unwrap();
        assert_eq!(back.shape(), (2, 6));
        assert_eq!(crate::table::f64_column(&back, "value").unwrap(), [0.0042, 0.19]);
        std::fs::remove_file(&path).ok();
    }
}
