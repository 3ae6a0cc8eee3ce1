//! `constant/turbulenceProperties` and `0/nut` of a case (`vof.turbulence`): laminar, naming the
//! scene's ISPH-only tables, or the scene's Smagorinsky model as interFoam's LES.

use crate::foam_files::{field_file, header, ZERO_GRADIENT_BC};
use crate::CaseError;
use isph::scene::{Scene, VofTurbulence};
use isph::turbulence::Turbulence;

/// `constant/turbulenceProperties`: laminar, naming the scene's ISPH-only tables; or, under
/// `vof.turbulence = "scene_les"`, the scene's Smagorinsky model as interFoam's LES.
pub(crate) fn properties(scene: &Scene, turbulence: VofTurbulence) -> String {
    let head = header("dictionary", "constant", "turbulenceProperties");
    match (turbulence, &scene.turbulence) {
        (VofTurbulence::SceneLes, Some(Turbulence::Smagorinsky { constant, .. })) => format!(
            "{head}// the scene's [turbulence] (Smagorinsky, C_s = {constant}), vof.turbulence = \"scene_les\";\n\
             // C_s^2 = Ck sqrt(Ck / Ce) (OpenFOAM's Smagorinsky, k from the local equilibrium);\n\
             // the filter width is the cell size (cubeRootVol on a one-cell-thick mesh: sqrt(V / thickness))\n\
             simulationType LES;\nLES\n{{\n    LESModel Smagorinsky;\n    turbulence on;\n    printCoeffs on;\n    \
             delta cubeRootVol;\n    SmagorinskyCoeffs\n    {{\n        Ck {};\n        Ce {SMAGORINSKY_CE};\n    }}\n    \
             cubeRootVolCoeffs\n    {{\n        deltaCoeff 1;\n    }}\n}}\n",
            smagorinsky_ck(*constant)
        ),
        _ => format!(
            "{head}// laminar: the mud's apparent viscosity keeps the flow laminar on the mesh scale{}\n\
             simulationType laminar;\n",
            isph_only_note(scene)
        ),
    }
}

/// OpenFOAM's default Ce of its Smagorinsky model.
const SMAGORINSKY_CE: f64 = 1.048;

/// OpenFOAM's Ck for a Smagorinsky constant C_s: its model takes k from the local equilibrium
/// of production and dissipation, so nu_t = Ck delta sqrt(k) = Ck sqrt(Ck / Ce) delta^2 |S|,
/// and C_s^2 = Ck sqrt(Ck / Ce): Ck = (C_s^2 sqrt(Ce))^(2/3).
fn smagorinsky_ck(cs: f64) -> f64 {
    (cs * cs * SMAGORINSKY_CE.sqrt()).powf(2.0 / 3.0)
}

/// `0/nut` of an LES case: the walls' faces at the first cell's eddy viscosity (zeroGradient),
/// as ISPH's wall pairs take the fluid particle's.
pub(crate) fn nut_file() -> String {
    field_file(
        "volScalarField",
        "nut",
        "[0 2 -1 0 0 0 0]",
        "uniform 0",
        ZERO_GRADIENT_BC,
    )
}

/// The scene's tables the laminar VOF case does not model, as a comment line for
/// `turbulenceProperties` (empty when there are none).
fn isph_only_note(scene: &Scene) -> String {
    let mut tables = Vec::new();
    if scene.turbulence.is_some() {
        tables.push("[turbulence]");
    }
    if scene.wall_function.is_some() {
        tables.push("[wall_function]");
    }
    if tables.is_empty() {
        String::new()
    } else {
        let verb = if tables.len() == 1 { "is" } else { "are" };
        format!(
            "\n// the scene's {} {verb} ISPH's: not modelled here",
            tables.join(" and ")
        )
    }
}

/// `vof.turbulence = "scene_les"` is written for interFoam only.
pub(crate) fn supported(turbulence: VofTurbulence, solver: &str) -> Result<(), CaseError> {
    if turbulence == VofTurbulence::SceneLes && solver != "interFoam" {
        return Err(CaseError::Unsupported {
            field: "vof.turbulence".into(),
            why: format!("\"scene_les\" is written for interFoam only, and this scene runs {solver}"),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::write_case;
    use std::path::Path;

    #[test]
    fn the_isph_only_tables_are_named_in_the_laminar_case() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml");
        let mut s = Scene::from_file(&p).unwrap();
        assert!(isph_only_note(&s).contains("[turbulence]"));
        assert!(!isph_only_note(&s).contains("[wall_function]"));
        s.turbulence = None;
        assert_eq!(isph_only_note(&s), "");
        s.wall_function = Some(isph::scene::WallFunction {
            side_walls_width_m: None,
        });
        assert!(isph_only_note(&s).contains("[wall_function] is ISPH's"));
    }

    #[test]
    fn scene_les_writes_the_scenes_smagorinsky_constant_and_the_walls_eddy_viscosity() {
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_water_lobovsky.toml"),
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("ofc_les_{}", std::process::id()));
        // the default: laminar, the scene's [turbulence] named as ISPH's, no nut
        write_case(&Scene::from_toml_str(&text).unwrap(), 0.02, &dir, 1).unwrap();
        let tp = std::fs::read_to_string(dir.join("constant/turbulenceProperties")).unwrap();
        assert!(
            tp.contains("simulationType laminar;") && tp.contains("[turbulence] is ISPH's"),
            "{tp}"
        );
        assert!(!dir.join("0.orig/nut").exists());
        let les = text.replace("[vof]", "[vof]\nturbulence = \"scene_les\"");
        write_case(&Scene::from_toml_str(&les).unwrap(), 0.02, &dir, 1).unwrap();
        let tp = std::fs::read_to_string(dir.join("constant/turbulenceProperties")).unwrap();
        assert!(
            tp.contains("simulationType LES;") && tp.contains("LESModel Smagorinsky;"),
            "{tp}"
        );
        assert!(tp.contains("delta cubeRootVol;") && tp.contains("Ce 1.048;"), "{tp}");
        // the Ck written gives back the scene's C_s = 0.1 through C_s^2 = Ck sqrt(Ck / Ce)
        let ck: f64 = tp
            .split("\n        Ck ")
            .nth(1)
            .unwrap()
            .split(';')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            ((ck * (ck / SMAGORINSKY_CE).sqrt()).sqrt() - 0.1).abs() < 1e-12,
            "Ck {ck}"
        );
        let nut = std::fs::read_to_string(dir.join("0.orig/nut")).unwrap();
        assert!(nut.contains("walls\n    {\n        type zeroGradient;"), "{nut}");
        // the laminar case that follows removes it with the other fields
        write_case(&Scene::from_toml_str(&text).unwrap(), 0.02, &dir, 1).unwrap();
        assert!(!dir.join("0.orig/nut").exists());
        std::fs::remove_dir_all(&dir).ok();
        // a scene without [turbulence] has no model to write: refused, naming the field
        let none = les.replace(
            "[turbulence]\nmodel = \"smagorinsky\"\nconstant = 0.1\nwall_damping = true\n",
            "",
        );
        assert_ne!(none, les);
        let e = Scene::from_toml_str(&none).unwrap_err().to_string();
        assert!(e.contains("vof.turbulence") && e.contains("scene_les"), "{e}");
    }
}
