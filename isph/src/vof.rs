//! The `[vof]` table of a scene: the settings of the interFoam (VOF) reference that
//! `openfoam_cases` generates from the same scene. The ISPH solver ignores it.

use crate::config::{in_range, interval, invalid, SceneError};
use serde::{Deserialize, Serialize};

/// How `openfoam_cases` writes a liquid's viscosity into transportProperties.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VofViscosity {
    /// The scene's own regularised law (Papanastasiou, bi-viscosity or cap; power law) as a table
    /// nu(strain rate) through OpenFOAM's `strainRateFunction`, within 1 % of the law from 1e-3
    /// to 1e3 1/s: both solvers see one law.
    #[default]
    Table,
    /// OpenFOAM's own `HerschelBulkley` / `powerLaw`, capped at the law's rest viscosity (nu0,
    /// nuMax): the usual OpenFOAM set-up, kept for comparison. It differs from a Papanastasiou
    /// law between about 0.1/m and 10/m, where the cap has a kink and Papanastasiou is smooth.
    OpenfoamCap,
}

/// How interFoam averages the mixture's rho nu onto the faces of its momentum Laplacian
/// (`laplacian((rho*nuEff),U)` in fvSchemes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VofViscousFace {
    /// The arithmetic mean of the two cells (OpenFOAM's `Gauss linear corrected`). The default.
    /// A face between an unyielded cell (the rest viscosity) and a yielded one takes about half
    /// the rest viscosity.
    #[default]
    Linear,
    /// The harmonic mean (`Gauss harmonic corrected`), the usual average of a diffusive flux
    /// across a jump of its coefficient: the weaker side sets the stress. Measured on
    /// `dambreak_mud_arrest.toml` (docs/validation.md, "Runout at arrest"): the runout at
    /// 10 / 5 / 3.33 mm cells 1.849 / 1.813 / 1.848 m against the linear mean's 1.798 / 1.860 /
    /// 2.074 m.
    Harmonic,
}

/// What interFoam models of turbulence (`vof.turbulence`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VofTurbulence {
    /// Laminar, whatever the scene's `[turbulence]` says (that table is then ISPH's). The
    /// default, and what every committed reference was made with.
    #[default]
    Laminar,
    /// The scene's Smagorinsky `[turbulence]` as interFoam's LES: the same constant C_s, the 2-D
    /// cell size as the filter width (ISPH's is dx), and the walls' faces at the first cell's
    /// eddy viscosity, as ISPH's wall pairs take the fluid particle's. ISPH's Van Driest
    /// damping is not written (at these spacings it leaves the first particles' eddy viscosity
    /// nearly whole: docs/validation.md, "Wall pressure and forces"). interFoam only.
    SceneLes,
}

/// Settings of the interFoam case `openfoam_cases` generates from a scene: the mesh, the second
/// phase (air), the liquids' viscosity model and the time-step control. The fluid, walls, gravity, end and output times come
/// from the rest of the scene, so both solvers answer the same question.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VofReference {
    /// Default (square) cell size of the VOF mesh [m]; `--cell` overrides it.
    pub cell_m: f64,
    /// Top of the VOF domain, an open atmosphere [m]; default the highest wall point.
    #[serde(default)]
    pub top_m: Option<f64>,
    /// Density of the air phase [kg/m^3]; default 1.
    #[serde(default = "default_air_density")]
    pub air_density_kg_m3: f64,
    /// Kinematic viscosity of the air phase [m^2/s]; default 1.48e-5.
    #[serde(default = "default_air_nu")]
    pub air_viscosity_m2_s: f64,
    /// Largest Courant number, for both maxCo and maxAlphaCo; default 0.5.
    #[serde(default = "default_max_courant")]
    pub max_courant: f64,
    /// Largest time step of interFoam [s]; default 1e-3 (the paper's ISPH step). On 1.25 mm
    /// cells the paper's mud cannot start at it: its first steps of 1.6-2.3e-4 s set off
    /// currents of 1-18 m/s in the mud at rest (measured; 2.5 mm cells start cleanly). A start
    /// phase (`start_max_dt_s`, `start_until_s`) keeps the small step to the first write time
    /// only.
    #[serde(default = "default_vof_max_dt")]
    pub max_dt_s: f64,
    /// How the liquids' viscosity is written: "table" (default, the scene's own law) or
    /// "openfoam_cap" (OpenFOAM's HerschelBulkley / powerLaw with a cap at the rest viscosity).
    #[serde(default)]
    pub viscosity_model: VofViscosity,
    /// How the viscosity is averaged onto the faces of the momentum Laplacian: "linear"
    /// (default) or "harmonic" (interFoam only: one fluid and air).
    #[serde(default)]
    pub viscous_face: VofViscousFace,
    /// Turbulence in interFoam: "laminar" (default) or "scene_les" (the scene's Smagorinsky
    /// `[turbulence]` as interFoam's LES; the scene must have one).
    #[serde(default)]
    pub turbulence: VofTurbulence,
    /// Interval at which alpha is written for the front history [s]; default
    /// `output.history_interval_s`, else t_end / 20.
    #[serde(default)]
    pub history_interval_s: Option<f64>,
    /// A start phase: interFoam's step at most `start_max_dt_s` [s] until `start_until_s` [s]
    /// (rounded up to a write time), then `max_dt_s` from there (a restart from that time).
    /// Both or neither. Measured on the paper's mud at 1.25 mm cells: the first steps at
    /// 1.6-2.3e-4 s grew, within five steps, a circulation of 1-15 m/s in the mud at rest,
    /// with the step then held at 4e-5 s by its Courant number; at 5e-5 s they do not (2.5 mm
    /// cells start at 2.3e-4 s cleanly, so the stable first step falls as the cell squared).
    #[serde(default)]
    pub start_max_dt_s: Option<f64>,
    #[serde(default)]
    pub start_until_s: Option<f64>,
    /// The p_rgh solver: "pcg" (default: PCG/DIC, the correctors before the last to 5 % of
    /// their initial residual, as the committed references were made) or "gamg" (GAMG, every
    /// corrector to `pressure_tolerance`).
    #[serde(default)]
    pub pressure_solver: VofPressureSolver,
    /// Absolute tolerance of the p_rgh solves; default 1e-7.
    #[serde(default = "default_pressure_tolerance")]
    pub pressure_tolerance: f64,
}

/// interFoam's p_rgh solver (`vof.pressure_solver`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VofPressureSolver {
    /// PCG with DIC; every corrector but the last to relTol 0.05. The default.
    #[default]
    Pcg,
    /// GAMG with a DIC smoother, every corrector to the tolerance (relTol 0). With relTol 0.05
    /// GAMG's three-cycle intermediate solves left a circulation of about 1 m/s in the mud at
    /// 1.25 mm within 2 ms (Courant number 0.03 against 0.004 with every corrector converged;
    /// measured); converged, it is 2.1 times faster a step than PCG there.
    Gamg,
}

fn default_pressure_tolerance() -> f64 {
    1e-7
}

fn default_air_density() -> f64 {
    1.0
}
fn default_air_nu() -> f64 {
    1.48e-5
}
fn default_vof_max_dt() -> f64 {
    1e-3
}
fn default_max_courant() -> f64 {
    0.5
}

impl VofReference {
    /// Checks the table against the scene's end time and the density of its fluid [kg/m^3].
    pub fn validate(&self, t_end_s: f64, fluid_density_kg_m3: f64) -> Result<(), SceneError> {
        in_range("vof.cell_m", self.cell_m, 1e-5, 1.0)?;
        if let Some(t) = self.top_m {
            if !t.is_finite() {
                return Err(invalid("vof.top_m", t, "a finite height [m]"));
            }
        }
        in_range(
            "vof.air_density_kg_m3",
            self.air_density_kg_m3,
            1e-6,
            0.1 * fluid_density_kg_m3,
        )?;
        in_range("vof.air_viscosity_m2_s", self.air_viscosity_m2_s, 1e-9, 1.0)?;
        in_range("vof.max_courant", self.max_courant, 0.01, 1.0)?;
        in_range("vof.max_dt_s", self.max_dt_s, 1e-8, t_end_s)?;
        if let Some(h) = self.history_interval_s {
            interval("vof.history_interval_s", h, t_end_s)?;
        }
        in_range("vof.pressure_tolerance", self.pressure_tolerance, 1e-14, 1e-3)?;
        match (self.start_max_dt_s, self.start_until_s) {
            (None, None) => {}
            (Some(dt), Some(until)) => {
                in_range("vof.start_max_dt_s", dt, 1e-9, self.max_dt_s)?;
                in_range("vof.start_until_s", until, dt, t_end_s)?;
            }
            (Some(_), None) => {
                return Err(invalid(
                    "vof.start_until_s",
                    "missing",
                    "the end of the start phase [s], given with vof.start_max_dt_s",
                ))
            }
            (None, Some(_)) => {
                return Err(invalid(
                    "vof.start_max_dt_s",
                    "missing",
                    "the largest step of the start phase [s], given with vof.start_until_s",
                ))
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;
    use std::path::Path;

    fn gate_text() -> String {
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/gate_regular.toml")).unwrap()
    }

    #[test]
    fn viscosity_model_defaults_to_the_table_and_parses_the_cap() {
        let text = gate_text();
        let s = Scene::from_toml_str(&text).unwrap();
        assert_eq!(s.vof.unwrap().viscosity_model, VofViscosity::Table);
        let cap = text.replace("cell_m = 0.0025", "cell_m = 0.0025\nviscosity_model = \"openfoam_cap\"");
        let s = Scene::from_toml_str(&cap).unwrap();
        assert_eq!(s.vof.as_ref().unwrap().viscosity_model, VofViscosity::OpenfoamCap);
        // written back as the scene file says it
        let again = Scene::from_toml_str(&toml::to_string(&s).unwrap()).unwrap();
        assert_eq!(again.vof.unwrap().viscosity_model, VofViscosity::OpenfoamCap);
    }

    #[test]
    fn a_bad_viscosity_model_names_the_field_the_value_and_the_choices() {
        let bad = gate_text().replace(
            "cell_m = 0.0025",
            "cell_m = 0.0025\nviscosity_model = \"herschel_bulkley\"",
        );
        let e = Scene::from_toml_str(&bad).unwrap_err().to_string();
        for word in ["viscosity_model", "herschel_bulkley", "`table`", "`openfoam_cap`"] {
            assert!(e.contains(word), "{word} missing from: {e}");
        }
    }
}
