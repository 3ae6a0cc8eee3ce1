//! The fluids of a scene as the solver sees them: phase 0 is `fluid`, then `phases` in order,
//! each with its reference density, its law (`rheology`) and its initial regions (`region`).

use crate::config::{invalid, positive, SceneError};
use crate::region::Region;
use crate::rheology::Rheology;

/// Most phases a scene may have, `fluid` included.
pub const MAX_PHASES: usize = 8;

/// Where scene errors point for material k (`Scene::materials` order): `fluid` or `phases[k-1]`.
pub fn material_field(k: usize) -> String {
    if k == 0 {
        "fluid".to_string()
    } else {
        format!("phases[{}]", k - 1)
    }
}

/// One fluid of a scene as the solver sees it: phase 0 is `fluid`, then `phases` in order.
#[derive(Debug, Clone, Copy)]
pub struct Material<'a> {
    pub name: &'a str,
    /// Reference density rho_0 [kg/m^3].
    pub density_kg_m3: f64,
    pub rheology: &'a Rheology,
    pub regions: &'a [Region],
}

/// Checks the materials' names, densities and laws (in `Scene::materials` order).
pub fn validate(materials: &[Material]) -> Result<(), SceneError> {
    if materials.len() > MAX_PHASES {
        return Err(invalid(
            "phases",
            materials.len() - 1,
            &format!("at most {} further phases", MAX_PHASES - 1),
        ));
    }
    for (k, mat) in materials.iter().enumerate() {
        let pre = material_field(k);
        if mat.name.trim().is_empty() {
            return Err(invalid(&format!("{pre}.name"), "\"\"", "a non-empty string"));
        }
        if materials[..k].iter().any(|o| o.name == mat.name) {
            return Err(invalid(
                &format!("{pre}.name"),
                format!("{:?}", mat.name),
                "a name no other phase has",
            ));
        }
        positive(&format!("{pre}.density_kg_m3"), mat.density_kg_m3)?;
        if mat.density_kg_m3 > 1e5 {
            return Err(invalid(
                &format!("{pre}.density_kg_m3"),
                mat.density_kg_m3,
                "at most 1e5 kg/m^3",
            ));
        }
        mat.rheology.validate(&pre)?;
    }
    Ok(())
}

/// Checks the initial regions of every material at spacing `dx_m` [m].
pub fn validate_regions(materials: &[Material], dx_m: f64) -> Result<(), SceneError> {
    for (m, mat) in materials.iter().enumerate() {
        let pre = material_field(m);
        if mat.regions.is_empty() {
            return Err(invalid(&format!("{pre}.regions"), "[]", "at least one region"));
        }
        for (k, r) in mat.regions.iter().enumerate() {
            r.validate(&format!("{pre}.regions[{k}]"), dx_m)?;
        }
    }
    Ok(())
}
