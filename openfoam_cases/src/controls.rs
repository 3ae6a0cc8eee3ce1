//! The solver controls of a case: `system/controlDict` (time control, with the optional start
//! phase of `vof.start_max_dt_s`), `system/fvSchemes` and `system/fvSolution`.

use crate::foam_files::header;
use crate::CaseError;
use isph::scene::{Scene, VofPressureSolver, VofReference};
use std::path::Path;

/// Writes controlDict (followed by the function objects `objects`), fvSchemes and fvSolution
/// into `dir`. With a start phase (`vof.start_max_dt_s`, `vof.start_until_s`) the controlDict
/// written runs the start, to the first write time after `start_until_s` (so the restart keeps
/// the whole run's write times), and the one returned with that time runs the rest of the run
/// from there (`startFrom latestTime`) at `vof.max_dt_s`.
#[allow(clippy::too_many_arguments)]
pub fn write(
    dir: &Path,
    scene: &Scene,
    vof: &VofReference,
    solver: &str,
    cell: f64,
    write_interval: f64,
    objects: &str,
    names: &[&str],
) -> Result<Option<(f64, String)>, CaseError> {
    let put = |rel: &str, text: String| -> Result<(), CaseError> {
        isph::output::write_atomic(&dir.join(rel), text.as_bytes()).map_err(|e| CaseError::Write(format!("{rel}: {e}")))
    };
    let t_end = scene.numerics.t_end_s;
    let start_until = vof
        .start_until_s
        .map(|u| ((u / write_interval - 1e-9).ceil() * write_interval).min(t_end));
    let control = |end: f64, max_dt: f64, restart: bool| {
        let dict = control_dict(scene, solver, cell, write_interval, vof.max_courant, max_dt);
        let dict = dict.replace(&format!("endTime {t_end};"), &format!("endTime {end};"));
        let dict = if restart {
            dict.replace("startFrom startTime;", "startFrom latestTime;")
        } else {
            dict
        };
        dict + objects
    };
    let start_phase = match (start_until, vof.start_max_dt_s) {
        (Some(until), Some(dt)) => {
            put("system/controlDict", control(until, dt, false))?;
            Some((until, control(t_end, vof.max_dt_s, true)))
        }
        _ => {
            put("system/controlDict", control(t_end, vof.max_dt_s, false))?;
            None
        }
    };
    put("system/fvSchemes", fv_schemes(vof.viscous_face, solver)?)?;
    put(
        "system/fvSolution",
        fv_solution(names, vof.pressure_solver, vof.pressure_tolerance),
    )?;
    Ok(start_phase)
}

fn control_dict(scene: &Scene, solver: &str, cell: f64, write_interval: f64, max_co: f64, max_dt: f64) -> String {
    // the first step: a hundredth of the time a free fall of one cell takes; interFoam adapts it
    let g = (scene.gravity_m_s2[0].powi(2) + scene.gravity_m_s2[1].powi(2))
        .sqrt()
        .max(1e-3);
    let dt0 = (0.01 * (2.0 * cell / g).sqrt()).min(max_dt);
    format!(
        "{}application {solver};\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {};\n\
         deltaT {dt0:e};\nwriteControl adjustable;\nwriteInterval {write_interval};\npurgeWrite 0;\n\
         writeFormat ascii;\nwritePrecision 8;\nwriteCompression off;\ntimeFormat general;\n\
         timePrecision 8;\nrunTimeModifiable no;\nadjustTimeStep yes;\nmaxCo {max_co};\n\
         maxAlphaCo {max_co};\nmaxDeltaT {};\n",
        header("dictionary", "system", "controlDict"),
        scene.numerics.t_end_s,
        max_dt.min(write_interval)
    )
}

const FV_SCHEMES: &str = "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    \
location \"system\";\n    object fvSchemes;\n}\n// written by openfoam_cases: second order in space, \
Euler in time, MULES with vanLeer for alpha\n\nddtSchemes\n{\n    default Euler;\n}\n\ngradSchemes\n{\n    \
default Gauss linear;\n}\n\ndivSchemes\n{\n    div(rhoPhi,U) Gauss linearUpwind grad(U);\n    \
div(phi,alpha) Gauss vanLeer;\n    div(phirb,alpha) Gauss linear;\n    \
div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;\n}\n\nlaplacianSchemes\n{\n    \
default Gauss linear corrected;\n}\n\ninterpolationSchemes\n{\n    default linear;\n}\n\n\
snGradSchemes\n{\n    default corrected;\n}\n";

/// fvSchemes, with the momentum Laplacian's face average of the viscosity `face`
/// (`vof.viscous_face`); the harmonic one for interFoam only (multiphaseInterFoam names its
/// viscous term otherwise).
fn fv_schemes(face: isph::scene::VofViscousFace, solver: &str) -> Result<String, CaseError> {
    match face {
        isph::scene::VofViscousFace::Linear => Ok(FV_SCHEMES.to_string()),
        isph::scene::VofViscousFace::Harmonic if solver == "interFoam" => Ok(FV_SCHEMES.replace(
            "    default Gauss linear corrected;\n",
            "    default Gauss linear corrected;\n    laplacian((rho*nuEff),U) Gauss harmonic corrected;\n",
        )),
        isph::scene::VofViscousFace::Harmonic => Err(CaseError::Unsupported {
            field: "vof.viscous_face".into(),
            why: format!("\"harmonic\" is written for interFoam (one fluid and air), not for {solver}; use \"linear\""),
        }),
    }
}

/// fvSolution: the single-fluid one as it was, or the same solvers with multiphaseInterFoam's
/// alpha controls (its MULES is explicit; four sub-cycles as OpenFOAM's damBreak4phase).
/// The p_rgh solver is `vof.pressure_solver` at `vof.pressure_tolerance`.
fn fv_solution(names: &[&str], pressure: VofPressureSolver, tolerance: f64) -> String {
    let p_rgh = match pressure {
        VofPressureSolver::Pcg => {
            format!("solver PCG;\n        preconditioner DIC;\n        tolerance {tolerance:e};\n        relTol 0.05;")
        }
        VofPressureSolver::Gamg => {
            format!("solver GAMG;\n        smoother DIC;\n        tolerance {tolerance:e};\n        relTol 0;")
        }
    };
    let base = FV_SOLUTION.replace(
        "solver PCG;\n        preconditioner DIC;\n        tolerance 1e-7;\n        relTol 0.05;",
        &p_rgh,
    );
    if names.len() <= 2 {
        return base;
    }
    let from = base.find("    \"alpha.mud.*\"").expect("alpha block");
    let to = base.find("    \"pcorr.*\"").expect("pcorr block");
    format!(
        "{}    \"alpha.*\"\n    {{\n        nAlphaSubCycles 4;\n        cAlpha 1;\n    }}\n{}",
        &base[..from],
        &base[to..]
    )
}

// PCG/DIC for p_rgh: GAMG went wrong at the wall contact line with a cap nu0 >= 0.1 m^2/s
// (measured here); a momentum predictor because the mud's viscous term dominates its momentum.
const FV_SOLUTION: &str = "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    \
location \"system\";\n    object fvSolution;\n}\n// written by openfoam_cases\n\nsolvers\n{\n    \
\"alpha.mud.*\"\n    {\n        nAlphaCorr 2;\n        nAlphaSubCycles 1;\n        cAlpha 1;\n        \
MULESCorr yes;\n        nLimiterIter 5;\n        solver smoothSolver;\n        smoother symGaussSeidel;\n        \
tolerance 1e-8;\n        relTol 0;\n    }\n    \"pcorr.*\"\n    {\n        solver PCG;\n        \
preconditioner DIC;\n        tolerance 1e-5;\n        relTol 0;\n    }\n    p_rgh\n    {\n        \
solver PCG;\n        preconditioner DIC;\n        tolerance 1e-7;\n        relTol 0.05;\n    }\n    \
p_rghFinal\n    {\n        $p_rgh;\n        relTol 0;\n    }\n    \"(U|UFinal)\"\n    {\n        \
solver PBiCGStab;\n        preconditioner DILU;\n        tolerance 1e-7;\n        relTol 0;\n    }\n}\n\n\
PIMPLE\n{\n    momentumPredictor yes;\n    nOuterCorrectors 1;\n    nCorrectors 3;\n    \
nNonOrthogonalCorrectors 0;\n}\n\nrelaxationFactors\n{\n    equations\n    {\n        \".*\" 1;\n    }\n}\n";

#[cfg(test)]
mod tests {
    use super::*;

    fn mud() -> Scene {
        Scene::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml")).unwrap()
    }

    #[test]
    fn the_viscous_face_average_is_linear_by_default_and_harmonic_when_asked_for_interfoam() {
        use isph::scene::VofViscousFace;
        assert_eq!(mud().vof.unwrap().viscous_face, VofViscousFace::Linear);
        assert_eq!(fv_schemes(VofViscousFace::Linear, "interFoam").unwrap(), FV_SCHEMES);
        let h = fv_schemes(VofViscousFace::Harmonic, "interFoam").unwrap();
        assert!(
            h.contains(
                "laplacianSchemes\n{\n    default Gauss linear corrected;\n    \
                 laplacian((rho*nuEff),U) Gauss harmonic corrected;\n}"
            ),
            "{h}"
        );
        let e = fv_schemes(VofViscousFace::Harmonic, "multiphaseInterFoam")
            .unwrap_err()
            .to_string();
        assert!(e.contains("vof.viscous_face") && e.contains("interFoam"), "{e}");
        let text =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml"))
                .unwrap()
                .replace("[vof]", "[vof]\nviscous_face = \"harmonic\"");
        assert_eq!(
            Scene::from_toml_str(&text).unwrap().vof.unwrap().viscous_face,
            VofViscousFace::Harmonic
        );
        let bad = text.replace("\"harmonic\"", "\"geometric\"");
        let e = Scene::from_toml_str(&bad).unwrap_err().to_string();
        assert!(e.contains("geometric") && e.contains("harmonic"), "{e}");
    }
}
