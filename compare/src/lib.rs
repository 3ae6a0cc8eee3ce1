//! `compare`: reads the results of any solver in the common output format (`summary.json`,
//! `front.csv`, `surface/`, `fields/`), digitised experiments with provenance headers, compares
//! them and draws the figures.
//!
//! Module map: `ci_gate` (the CI thresholds and their check), `converge` (convergence studies, order, GCI), `data` (CSV with `#` provenance lines), `errors` (the report's error table), `fields` (particles from VTU), `front` (front histories and their
//! errors), `cases` (the validation cases: scene, scales, references), `plot` (figures),
//! `profile` (free-surface elevation and RMS differences), `vof` (live or committed VOF
//! reference), `gate` (paper case 4b), `reproduce` (the README's main job), `stability` (the stability suite).

pub mod cases;
pub mod ci_gate;
pub mod converge;
pub mod data;
pub mod errors;
pub mod fields;
pub mod front;
pub mod gate;
pub mod mud;
pub mod multiphase;
pub mod plot;
pub mod profile;
pub mod reproduce;
pub mod stability;
pub mod vof;

/// Errors of the comparison harness.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("cannot draw {path}: {message}")]
    Plot { path: String, message: String },
    #[error(transparent)]
    Run(#[from] isph::run::RunError),
    #[error(transparent)]
    Scene(#[from] isph::scene::SceneError),
    #[error(transparent)]
    Output(#[from] isph::output::OutputError),
    #[error("VOF reference: {0}")]
    Vof(String),
    #[error("table: {0}")]
    Table(String),
}

/// Least-squares line y = a x + b through `points`: (a, b), in centred form; NaN for fewer than
/// two points or one x.
pub fn line_fit(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2))
    });
    let a = num / den;
    (a, my - a * mx)
}

/// Writes serialisable rows as a CSV table with a header, atomically (a temporary file, then a
/// rename).
pub fn write_table<T: serde::Serialize>(rows: &[T], path: &std::path::Path) -> Result<(), CompareError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| CompareError::Table(e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| CompareError::Table(e.to_string()))?;
    Ok(isph::output::write_atomic(path, &bytes)?)
}
