//! The scene error and the range checks every configuration type uses.
//!
//! Each physics module owns its configuration types (units in the field names) and their
//! `validate`, next to the physics they configure: `pressure::config`, `viscosity::config`,
//! `boundary::config`, `boundary::wall_function`, `timestep`, `rheology`, `region`, `turbulence`, `shifting`, `output`,
//! `vof`. `scene` reads the file and composes them. A failed check names the field's path in
//! the scene file, the value and what is allowed.

use std::path::PathBuf;

/// Errors while reading a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("scene file {path} is not a valid scene:\n{message}")]
    Parse { path: PathBuf, message: String },
    #[error("scene field `{field}` = {value} is not allowed: {allowed}")]
    Invalid {
        field: String,
        value: String,
        allowed: String,
    },
}

/// The error for `field` = `value`, saying what is `allowed`.
pub fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> SceneError {
    SceneError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// `v` must be finite and > 0.
pub fn positive(field: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "a finite number > 0"))
    }
}

/// `v` must be finite and >= 0.
pub fn non_negative(field: &str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "a finite number >= 0"))
    }
}

/// `v` must be finite and in [lo, hi].
pub fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(field, v, &format!("a number in [{lo}, {hi}]")))
    }
}

/// A time in (0, t_end_s], such as an interval of outputs.
pub fn interval(field: &str, v: f64, t_end_s: f64) -> Result<(), SceneError> {
    if v.is_finite() && v > 0.0 && v <= t_end_s {
        Ok(())
    } else {
        Err(invalid(field, v, "a time in (0, t_end_s]"))
    }
}

/// Tolerance and iteration cap of a Krylov solve configured in `table`.
pub fn solver_limits(table: &str, tolerance: f64, max_iterations: usize) -> Result<(), SceneError> {
    in_range(&format!("{table}.tolerance"), tolerance, 1e-14, 1e-2)?;
    if max_iterations == 0 || max_iterations > 1_000_000 {
        return Err(invalid(
            &format!("{table}.max_iterations"),
            max_iterations,
            "an integer in [1, 1000000]",
        ));
    }
    Ok(())
}

/// Largest coordinate of any point of a scene [m]: a flume larger than 10 km is a typo, and
/// coordinates near f64::MAX overflow every distance.
pub const MAX_COORDINATE_M: f64 = 1e4;

/// At least `min` points, each with finite coordinates within `MAX_COORDINATE_M`.
pub fn points(field: &str, pts: &[[f64; 2]], min: usize) -> Result<(), SceneError> {
    if pts.len() < min {
        return Err(invalid(
            field,
            format!("{} points", pts.len()),
            &format!("at least {min} points"),
        ));
    }
    for (k, p) in pts.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite() && c.abs() <= MAX_COORDINATE_M) {
            return Err(invalid(
                &format!("{field}[{k}]"),
                format!("{p:?}"),
                &format!("finite coordinates within +-{MAX_COORDINATE_M:e} m"),
            ));
        }
    }
    Ok(())
}

/// Default relative residual of a Krylov solve (pressure and implicit viscosity).
pub fn default_tolerance() -> f64 {
    1e-8
}

/// Default iteration cap of a Krylov solve.
pub fn default_max_iterations() -> usize {
    2000
}

/// serde default `true`.
pub fn yes() -> bool {
    true
}
