//! The text of OpenFOAM files: the `FoamFile` header every dictionary and field starts with,
//! and the initial field files of a case (`0/U`, `0/p_rgh`, `0/alpha.<phase>`) with their
//! boundary conditions at the walls and the open top.

use crate::CaseError;
use isph::scene::Scene;
use std::fmt::Write as _;

/// The `FoamFile` header a dictionary or field file starts with.
pub(crate) fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    location \"{location}\";\n    \
         object {object};\n}}\n// written by openfoam_cases from an isph scene\n\n"
    )
}

/// The velocity boundary conditions: the walls no-slip (`noSlip`), or free-slip (`slip`: zero
/// normal velocity, zero tangential stress) when every wall of the scene is `slip = "free_slip"`,
/// as ISPH's walls are then; the case has one wall patch group, so a scene mixing the two is
/// refused.
pub(crate) fn velocity_bc(scene: &Scene) -> Result<String, CaseError> {
    use isph::boundary::WallSlip;
    let free = scene.walls.iter().filter(|w| w.slip == WallSlip::FreeSlip).count();
    let wall = match free {
        0 => "noSlip",
        n if n == scene.walls.len() => "slip",
        _ => {
            let k = scene
                .walls
                .iter()
                .position(|w| w.slip == WallSlip::FreeSlip)
                .unwrap_or(0);
            return Err(CaseError::Unsupported {
                field: format!("walls[{k}].slip"),
                why: "\"free_slip\" on some walls and \"no_slip\" on others; the VOF case takes one \
                      condition for all walls: make every wall free_slip or none"
                    .into(),
            });
        }
    };
    Ok(format!(
        "    walls\n    {{\n        type {wall};\n    }}\n    atmosphere\n    {{\n        \
         type pressureInletOutletVelocity;\n        value uniform (0 0 0);\n    }}\n"
    ))
}
pub(crate) const P_BC: &str =
    "    walls\n    {\n        type fixedFluxPressure;\n        value uniform 0;\n    }\n    \
atmosphere\n    {\n        type totalPressure;\n        p0 uniform 0;\n    }\n";
const ALPHA_BC: &str = "    walls\n    {\n        type zeroGradient;\n    }\n    atmosphere\n    {\n        \
type inletOutlet;\n        inletValue uniform 0;\n        value uniform 0;\n    }\n";

/// The walls' and the atmosphere's entries of a scalar field that takes its neighbour cell's value
/// on both (`alphas`, `nut`).
pub(crate) const ZERO_GRADIENT_BC: &str =
    "    walls\n    {\n        type zeroGradient;\n    }\n    atmosphere\n    {\n        type zeroGradient;\n    }\n";

pub(crate) fn field_file(class: &str, name: &str, dims: &str, internal: &str, bc: &str) -> String {
    format!(
        "{}dimensions {dims};\n\ninternalField {internal};\n\nboundaryField\n{{\n{bc}    frontAndBack\n    {{\n        \
         type empty;\n    }}\n}}\n",
        header(class, "0", name)
    )
}

/// The `alpha.<name>` file of the given cell fractions; at the open top air comes in, so the
/// inflow value is 1 for air and 0 for a liquid.
pub(crate) fn alpha_file(name: &str, fractions: &[f64], inflow: f64) -> String {
    let mut list = String::with_capacity(fractions.len() * 8);
    let _ = write!(list, "nonuniform List<scalar>\n{}\n(\n", fractions.len());
    for &f in fractions {
        let _ = writeln!(
            list,
            "{}",
            if f == 0.0 || f == 1.0 {
                format!("{f}")
            } else {
                format!("{f:.6}")
            }
        );
    }
    list.push(')');
    let bc = ALPHA_BC.replace("uniform 0", &format!("uniform {inflow}"));
    field_file(
        "volScalarField",
        &format!("alpha.{name}"),
        "[0 0 0 0 0 0 0]",
        &list,
        &bc,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn mud() -> Scene {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml");
        Scene::from_file(&p).unwrap()
    }

    #[test]
    fn free_slip_walls_write_slip_and_a_mix_is_refused_by_name() {
        use isph::boundary::{SolidSide, Wall, WallSlip};
        let mut s = mud();
        assert!(velocity_bc(&s).unwrap().contains("type noSlip;"));
        s.walls[0].slip = WallSlip::FreeSlip;
        let bc = velocity_bc(&s).unwrap();
        assert!(bc.contains("type slip;") && !bc.contains("noSlip"), "{bc}");
        s.walls.push(Wall {
            points_m: vec![[1.0, 0.0], [1.0, 0.1]],
            solid_side: SolidSide::Both,
            thickness_m: Some(0.006),
            slip: WallSlip::NoSlip,
        });
        let e = velocity_bc(&s).unwrap_err().to_string();
        assert!(e.contains("walls[0].slip") && e.contains("free_slip"), "{e}");
    }
}
