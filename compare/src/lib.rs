//! `compare`: reads the results of any solver in the common output format (`summary.json`,
//! `front.csv`, `surface/`, `fields/`), digitised experiments with provenance headers, compares
//! them and draws the figures.
//!
//! Module map: `data` (CSV with `#` provenance lines), `front` (front histories and their
//! errors), `cases` (the validation cases: scene, scales, references), `plot` (figures),
//! `reproduce` (the README's main job).

pub mod cases;
pub mod data;
pub mod front;
pub mod mud;
pub mod plot;
pub mod reproduce;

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
}
