//! `openfoam_cases`: OpenFOAM VOF cases generated from isph scene files (interFoam for mud + air,
//! multiphaseInterFoam for several liquids + air), run and sampled into the same files the `isph`
//! command writes, so that both solvers answer the same question and are compared like for like.
//!
//! - [`layout`]: the 2-D multi-block mesh of a scene (tank, plates, a staircase bed);
//! - [`case`]: the case dictionaries (OpenFOAM 1912, Debian's `openfoam` package);
//! - [`loads`]: the scene's pressure probes and wall forces as function objects (the wall patch
//!   split into one patch per wall segment), read back into `pressure_probes.csv` and
//!   `wall_forces.csv`;
//! - [`viscosity`]: the liquids' laws in transportProperties (the scene's own law as a
//!   `strainRateFunction` table, or OpenFOAM's capped HerschelBulkley / powerLaw);
//! - [`run`]: blockMesh (topoSet and subsetMesh for a staircase; topoSet and createPatch for
//!   the wall segments' patches), checkMesh, the solver (serial
//!   or decomposePar + mpirun), logs;
//! - [`sample`]: the alpha = 0.5 isolines, the front, each phase's extent, the gauges,
//!   `summary.json`.
//!
//! Only a scene with a `[vof]` table has a VOF case.

pub mod case;
pub mod controls;
pub mod foam_files;
pub mod layout;
pub mod loads;
pub mod run;
pub mod sample;
pub mod turbulence;
pub mod viscosity;

use std::path::{Path, PathBuf};

/// Why a case could not be written, run or sampled.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error(transparent)]
    Scene(#[from] isph::scene::SceneError),
    #[error("scene '{0}' asks for no VOF reference: it has no [vof] table (add one with at least cell_m)")]
    NoVof(String),
    #[error("{field}: {why}")]
    Unsupported { field: String, why: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("cannot write {0}")]
    Write(String),
    #[error("OpenFOAM's '{0}' is not on PATH; install OpenFOAM 1912 (Debian: apt-get install -y openfoam)")]
    Missing(String),
    #[error("{utility} failed; {log}:\n{lines}")]
    Failed {
        utility: String,
        log: PathBuf,
        lines: String,
    },
    #[error("sampling: {0}")]
    Sample(String),
}

impl CaseError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        CaseError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// An OpenFOAM installation found on PATH.
#[derive(Debug, Clone)]
pub struct Installation {
    /// Path of the `interFoam` binary.
    pub interfoam: PathBuf,
}

/// Looks for `interFoam` on PATH (Debian's `openfoam` package puts it in /usr/bin).
pub fn locate() -> Option<Installation> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("interFoam"))
        .find(|p| p.is_file())
        .map(|interfoam| Installation { interfoam })
}

#[cfg(test)]
mod tests {
    #[test]
    fn locate_finds_only_existing_binaries() {
        if let Some(i) = super::locate() {
            assert!(i.interfoam.is_file());
        }
    }
}
