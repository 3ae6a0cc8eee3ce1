//! `compare`: reads the results of any solver in the common output format (`summary.json`,
//! `front.csv`, `surface/`, `fields/`), digitised experiments with provenance headers, compares
//! them and draws the figures.
//!
//! Module map (one concept per module):
//! - `quantity`: every compared quantity, defined once (name as in the tables, unit, definition,
//!   evaluation); used by `reproduce`, `mud`, `converge`, `ci_gate` and `stability`;
//! - `gci`: observed order, Richardson extrapolation and GCI (Celik et al. 2008), pure maths;
//! - `table`: result tables as polars DataFrames, written to and read back from CSV;
//! - `errors`: the report's error table (`errors.csv`);
//! - `reproduce` (the README's main job; `reproduce::report` renders `report.md`,
//!   `reproduce::bounds` checks the README's and docs' stated bounds on its errors), `converge`
//!   (convergence studies; `converge::report` renders `converge.md` and the figures),
//!   `stability` (the stability suite), `multiphase` (lock exchange, landslide), `ci_gate` (the
//!   CI gate: its limits file, its check, `compare gate`'s markdown and JUnit report),
//!   `sensitivity` (parameter studies: elasticities of the front, runout and surface to any
//!   numeric scene field; `sensitivity::report` renders `sensitivity.md` and the tornado);
//! - `jobs`: the independent runs of a study run N at a time (`--jobs`), written as a job list
//!   (`--plan`) or read back from their directories (`--gather`);
//! - the cases: `cases` (the validation cases: scene, scales, references), `mud` (paper case
//!   4a), `gate` (paper case 4b, surface differences), `loads` (wall pressure at probes against
//!   an experiment's sensors, wall-force histories), `arrest` (runout at arrest over spacing,
//!   both solvers, against the Coussot et al. 1996 arrested shape);
//! - readers and helpers: `data` (CSV with `#` provenance lines), `fields` (particles from VTU),
//!   `front` (front histories and their errors), `profile` (free-surface elevation, RMS
//!   differences, isoline distances), `vof` (live or committed VOF reference), `plot` (figures).

pub mod arrest;
pub mod budget;
pub mod cases;
pub mod ci_gate;
pub mod converge;
pub mod data;
pub mod errors;
pub mod fields;
pub mod front;
pub mod gate;
pub mod gci;
pub mod jobs;
pub mod loads;
pub mod mud;
pub mod multiphase;
pub mod plot;
pub mod profile;
pub mod quantity;
pub mod reproduce;
pub mod sensitivity;
pub mod stability;
pub mod table;
pub mod uncertainty;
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
    /// Bad input to the CI gate: a missing reference or result.
    #[error("CI gate: {0}")]
    Gate(String),
    /// An invalid limits file (`ci_gate::limits`: the gate's limits, reproduce's stated bounds).
    #[error("limits file {path}: {message}")]
    Limits { path: String, message: String },
    /// Bad input to a study, found before anything ran (`compare` exits 2): the message names
    /// the argument or field, the value and what is allowed.
    #[error("{0}")]
    BadInput(String),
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

/// What the unit tests of several modules read from the repository's data/.
#[cfg(test)]
pub(crate) mod testdata {
    use std::path::PathBuf;

    /// The repository's data/ directory.
    pub fn dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data")
    }

    /// The shipped scene data/scenes/<name>.toml.
    pub fn scene(name: &str) -> isph::Scene {
        isph::Scene::from_file(&dir().join("scenes").join(format!("{name}.toml"))).unwrap()
    }
}
