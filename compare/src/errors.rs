//! The error table of a report: one row per scene, reference, quantity and time, written as
//! `errors.csv` (columns `scene, reference, quantity, t, value, unit`; t is in seconds, or the
//! dimensionless T = t sqrt(2 g / L) for the water dam breaks, as the quantity name says).

use crate::CompareError;
use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct ErrorRow {
    pub scene: String,
    pub reference: String,
    pub quantity: &'static str,
    pub t: f64,
    pub value: f64,
    pub unit: &'static str,
}

/// Writes the rows to `path`, whole or not at all.
pub fn write_csv(path: &Path, rows: &[ErrorRow]) -> Result<(), CompareError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| CompareError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    w.write_record(["scene", "reference", "quantity", "t", "value", "unit"])
        .map_err(err)?;
    for r in rows {
        w.write_record([
            r.scene.as_str(),
            r.reference.as_str(),
            r.quantity,
            &format!("{}", r.t),
            &format!("{:.6e}", r.value),
            r.unit,
        ])
        .map_err(err)?;
    }
    let bytes = w.into_inner().map_err(|e| CompareError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    isph::output::write_atomic(path, &bytes)?;
    Ok(())
}
