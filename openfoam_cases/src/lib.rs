//! `openfoam_cases`: will generate, run and sample OpenFOAM interFoam cases from isph scene
//! files (issue 4). Today it only locates an OpenFOAM installation, which the harness uses to
//! say whether a live VOF reference is possible.

use std::path::PathBuf;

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
