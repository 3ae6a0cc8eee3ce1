//! Writes an OpenFOAM 1912 interFoam case (mud + air) for a scene.
//!
//! Layout as any OpenFOAM user expects: `system/` (blockMeshDict, controlDict, fvSchemes,
//! fvSolution, decomposeParDict), `constant/` (transportProperties, g, turbulenceProperties) and
//! `0/` (alpha.mud, U, p_rgh). The initial mud fraction of each cell is computed here from the
//! scene's regions (exact area for rectangles, 16 x 16 sub-samples for polygons), so no setFields
//! is needed and a depth that falls between cell faces (a 0.027 m tailwater on 2.5 mm cells) is
//! represented by a partly filled cell instead of being rounded to a face.

use crate::layout::Layout;
use crate::CaseError;
use isph::geometry::{point_in_polygon, Vec2};
use isph::rheology::Law;
use isph::scene::{Region, Scene};
use std::fmt::Write as _;
use std::path::Path;

/// What the generated case is, for the run and the summary.
#[derive(Debug, Clone)]
pub struct CaseInfo {
    pub layout: Layout,
    /// Cell size [m].
    pub cell_m: f64,
    /// interFoam's writeInterval [s]: a common divisor of the output times and the history interval.
    pub write_interval_s: f64,
    /// The mud's viscosity model, as written to transportProperties.
    pub viscosity_model: String,
    /// Kinematic viscosity cap nu0 of a yield-stress or shear-thinning law [m^2/s].
    pub nu0_m2_s: Option<f64>,
}

/// Writes the whole case for `scene` at cell size `cell` [m] into `dir` (created if missing),
/// decomposed for `np` processes when `np` > 1.
pub fn write_case(scene: &Scene, cell: f64, dir: &Path, np: usize) -> Result<CaseInfo, CaseError> {
    let vof = scene.vof.as_ref().ok_or_else(|| CaseError::NoVof(scene.name.clone()))?;
    if !scene.phases.is_empty() {
        // a two-fluid VOF case (mud + air) cannot hold a third phase; multiphaseInterFoam is
        // the way (issue 8), not written yet
        return Err(CaseError::Unsupported {
            field: "phases".into(),
            why: format!(
                "{} further phase(s): only single-fluid scenes (fluid + air) have a VOF case so far",
                scene.phases.len()
            ),
        });
    }
    // the range of vof.cell_m; it also keeps the cell counts far from overflow
    if !(1e-5..=1.0).contains(&cell) {
        return Err(CaseError::Unsupported {
            field: "--cell".into(),
            why: format!("{cell} m; give a cell size in [1e-5, 1] m"),
        });
    }
    let layout = Layout::from_scene(scene, cell)?;
    if layout.n_cells() > 4_000_000 {
        return Err(CaseError::Unsupported {
            field: "--cell".into(),
            why: format!("{cell} m gives {} cells; at most 4e6 are allowed", layout.n_cells()),
        });
    }
    let write_interval = write_interval(scene)?;
    let rho = scene.fluid.density_kg_m3;
    let (viscosity_model, mud_block, nu0) = mud_transport(scene, rho)?;

    clear_stale(dir)?;
    for sub in ["system", "constant", "0"] {
        std::fs::create_dir_all(dir.join(sub)).map_err(|e| CaseError::io(&dir.join(sub), e))?;
    }
    let put = |rel: &str, text: String| -> Result<(), CaseError> {
        isph::output::write_atomic(&dir.join(rel), text.as_bytes()).map_err(|e| CaseError::Write(format!("{rel}: {e}")))
    };
    put("system/blockMeshDict", block_mesh_dict(&layout))?;
    put(
        "system/controlDict",
        control_dict(scene, cell, write_interval, vof.max_courant, vof.max_dt_s),
    )?;
    put("system/fvSchemes", FV_SCHEMES.to_string())?;
    put("system/fvSolution", FV_SOLUTION.to_string())?;
    put(
        "system/decomposeParDict",
        format!(
            "{}numberOfSubdomains {np};\nmethod simple;\ncoeffs\n{{\n    n ({np} 1 1);\n}}\n",
            header("dictionary", "system", "decomposeParDict")
        ),
    )?;
    put(
        "constant/transportProperties",
        format!(
            "{}// mud: the scene's fluid, its stresses divided by rho (OpenFOAM's coefficients are kinematic)\n\
             phases (mud air);\n\n{mud_block}\nair\n{{\n    transportModel Newtonian;\n    nu {};\n    rho {};\n}}\n\n\
             // no surface tension: the ISPH model has none\nsigma 0;\n",
            header("dictionary", "constant", "transportProperties"),
            vof.air_viscosity_m2_s,
            vof.air_density_kg_m3
        ),
    )?;
    put(
        "constant/g",
        format!(
            "{}dimensions [0 1 -2 0 0 0 0];\nvalue ({} {} 0);\n",
            header("uniformDimensionedVectorField", "constant", "g"),
            scene.gravity_m_s2[0],
            scene.gravity_m_s2[1]
        ),
    )?;
    put(
        "constant/turbulenceProperties",
        format!(
            "{}// laminar: the mud's apparent viscosity keeps the flow laminar on the mesh scale\n\
             simulationType laminar;\n",
            header("dictionary", "constant", "turbulenceProperties")
        ),
    )?;
    put("0/alpha.mud", alpha_field(scene, &layout))?;
    write_scene(scene, &dir.join("scene.toml"))?;
    put(
        "0/U",
        field_file("volVectorField", "U", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)", U_BC),
    )?;
    put(
        "0/p_rgh",
        field_file("volScalarField", "p_rgh", "[1 -1 -2 0 0 0 0]", "uniform 0", P_BC),
    )?;
    Ok(CaseInfo {
        layout,
        cell_m: cell,
        write_interval_s: write_interval,
        viscosity_model,
        nu0_m2_s: nu0,
    })
}

/// Writes the scene as TOML (after validation and defaults), the provenance of a case or of
/// sampled results.
pub fn write_scene(scene: &Scene, path: &Path) -> Result<(), CaseError> {
    let text = toml::to_string(scene).map_err(|e| CaseError::Write(format!("{}: {e}", path.display())))?;
    isph::output::write_atomic(path, text.as_bytes()).map_err(|e| CaseError::Write(e.to_string()))
}

/// Removes what an earlier case in `dir` left that the new one would not overwrite: the mesh,
/// time directories other than 0, processor directories and logs.
fn clear_stale(dir: &Path) -> Result<(), CaseError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let time_dir = name.parse::<f64>().is_ok() && name != "0";
        if time_dir || name.starts_with("processor") || name.starts_with("log.") {
            let p = e.path();
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            r.map_err(|err| CaseError::io(&p, err))?;
        }
    }
    let mesh = dir.join("constant").join("polyMesh");
    if mesh.exists() {
        std::fs::remove_dir_all(&mesh).map_err(|e| CaseError::io(&mesh, e))?;
    }
    Ok(())
}

/// The largest interval of which every output time and the history interval are multiples,
/// found on a 1 microsecond grid [s].
fn write_interval(scene: &Scene) -> Result<f64, CaseError> {
    let t_end = scene.numerics.t_end_s;
    let vof = scene.vof.as_ref().expect("checked by the caller");
    let history = vof
        .history_interval_s
        .or(scene.output.history_interval_s)
        .unwrap_or(t_end / 20.0);
    let micro = |t: f64| (t * 1e6).round() as u64;
    let gcd = |mut a: u64, mut b: u64| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    let mut g = micro(history);
    for &t in scene.output.times_s.iter().chain(std::iter::once(&t_end)) {
        if (t * 1e6 - (t * 1e6).round()).abs() > 1e-3 {
            return Err(CaseError::Unsupported {
                field: "output.times_s".into(),
                why: format!("{t} s is not on a 1 us grid, which interFoam's write times need"),
            });
        }
        g = gcd(g, micro(t));
    }
    let interval = g as f64 * 1e-6;
    if interval < t_end / 2000.0 {
        return Err(CaseError::Unsupported {
            field: "output.times_s".into(),
            why: format!(
                "the output times and the history interval have no common interval above t_end / \
                 2000 (found {interval} s); interFoam writes at multiples of one interval"
            ),
        });
    }
    Ok(interval)
}

/// The mud's block of transportProperties: (model name, text, nu0).
fn mud_transport(scene: &Scene, rho: f64) -> Result<(String, String, Option<f64>), CaseError> {
    let law = scene.fluid.rheology.law().ok_or_else(|| CaseError::Unsupported {
        field: "fluid.rheology".into(),
        why: "an inviscid fluid has no VOF counterpart here; give it a viscosity".into(),
    })?;
    let rest = law.rest_viscosity();
    if !matches!(law, Law::Newtonian { .. }) && (rest.is_nan() || rest <= 0.0) {
        // OpenFOAM's laws are capped at nu0 / nuMax, set at the rest viscosity: zero for a
        // shear-thickening law without yield stress would make the mud inviscid
        return Err(CaseError::Unsupported {
            field: "fluid.rheology".into(),
            why: "a law whose viscosity at rest is 0 (shear-thickening, index > 1, without a yield \
                  stress) has no cap to give OpenFOAM's nu0 / nuMax"
                .into(),
        });
    }
    let mut s = String::from("mud\n{\n");
    let out = match law {
        Law::Newtonian { mu_pa_s } => {
            let _ = write!(s, "    transportModel Newtonian;\n    nu {:e};\n", mu_pa_s / rho);
            ("Newtonian".to_string(), None)
        }
        // nu = min(nu0, (tau0 + k sr^n) / sr) in OpenFOAM: a cap, set at the rest viscosity
        // of the scene's regularised law (Papanastasiou: tau_B m + K m^(1-n)), divided by rho
        Law::HerschelBulkley { tau_b, k, n, .. } => {
            let nu0 = law.rest_viscosity() / rho;
            let _ = write!(
                s,
                "    transportModel HerschelBulkley;\n    HerschelBulkleyCoeffs\n    {{\n        \
                 tau0 {:e};\n        k {:e};\n        n {};\n        nu0 {:e};\n    }}\n",
                tau_b / rho,
                k / rho,
                n,
                nu0
            );
            ("HerschelBulkley".to_string(), Some(nu0))
        }
        // nu = max(nuMin, min(nuMax, k sr^(n-1)))
        Law::PowerLaw { k, n, .. } => {
            let nu_max = law.rest_viscosity() / rho;
            let _ = write!(
                s,
                "    transportModel powerLaw;\n    powerLawCoeffs\n    {{\n        k {:e};\n        \
                 n {};\n        nuMin 1e-12;\n        nuMax {:e};\n    }}\n",
                k / rho,
                n,
                nu_max
            );
            ("powerLaw".to_string(), Some(nu_max))
        }
    };
    let _ = write!(s, "    rho {rho};\n}}\n");
    Ok((out.0, s, out.1))
}

fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    location \"{location}\";\n    \
         object {object};\n}}\n// written by openfoam_cases from an isph scene\n\n"
    )
}

fn block_mesh_dict(l: &Layout) -> String {
    let (nxp, nyp) = (l.x_breaks.len(), l.y_breaks.len());
    let v = |i: usize, j: usize, k: usize| k * nxp * nyp + j * nxp + i;
    let mut s = header("dictionary", "system", "blockMeshDict");
    s.push_str("scale 1;\n\nvertices\n(\n");
    for k in 0..2 {
        for y in &l.y_breaks {
            for x in &l.x_breaks {
                let _ = writeln!(s, "    ({x:.9} {y:.9} {:.9})", k as f64 * l.dz);
            }
        }
    }
    s.push_str(");\n\nblocks\n(\n");
    for (bi, bj) in l.blocks() {
        let (a, b, c, d) = (v(bi, bj, 0), v(bi + 1, bj, 0), v(bi + 1, bj + 1, 0), v(bi, bj + 1, 0));
        let (e, f, g, h) = (v(bi, bj, 1), v(bi + 1, bj, 1), v(bi + 1, bj + 1, 1), v(bi, bj + 1, 1));
        let _ = writeln!(
            s,
            "    hex ({a} {b} {c} {d} {e} {f} {g} {h}) ({} {} 1) simpleGrading (1 1 1)",
            l.nx[bi], l.ny[bj]
        );
    }
    s.push_str(
        ");\n\nedges ();\n\nboundary\n(\n    atmosphere\n    {\n        type patch;\n        faces\n        (\n",
    );
    let top = l.n_by() - 1;
    for (bi, bj) in l.blocks().filter(|&(_, bj)| bj == top) {
        let _ = writeln!(
            s,
            "            ({} {} {} {})",
            v(bi, bj + 1, 0),
            v(bi + 1, bj + 1, 0),
            v(bi + 1, bj + 1, 1),
            v(bi, bj + 1, 1)
        );
    }
    s.push_str("        );\n    }\n    frontAndBack\n    {\n        type empty;\n        faces\n        (\n");
    for (bi, bj) in l.blocks() {
        let _ = writeln!(
            s,
            "            ({} {} {} {})\n            ({} {} {} {})",
            v(bi, bj, 0),
            v(bi, bj + 1, 0),
            v(bi + 1, bj + 1, 0),
            v(bi + 1, bj, 0),
            v(bi, bj, 1),
            v(bi + 1, bj, 1),
            v(bi + 1, bj + 1, 1),
            v(bi, bj + 1, 1)
        );
    }
    // every other boundary face (tank sides, bed, plate faces) is a no-slip wall
    s.push_str("        );\n    }\n);\n\ndefaultPatch\n{\n    name walls;\n    type wall;\n}\n\nmergePatchPairs ();\n");
    s
}

fn control_dict(scene: &Scene, cell: f64, write_interval: f64, max_co: f64, max_dt: f64) -> String {
    // the first step: a hundredth of the time a free fall of one cell takes; interFoam adapts it
    let g = (scene.gravity_m_s2[0].powi(2) + scene.gravity_m_s2[1].powi(2))
        .sqrt()
        .max(1e-3);
    let dt0 = (0.01 * (2.0 * cell / g).sqrt()).min(max_dt);
    format!(
        "{}application interFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {};\n\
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

const U_BC: &str = "    walls\n    {\n        type noSlip;\n    }\n    atmosphere\n    {\n        \
type pressureInletOutletVelocity;\n        value uniform (0 0 0);\n    }\n";
const P_BC: &str = "    walls\n    {\n        type fixedFluxPressure;\n        value uniform 0;\n    }\n    \
atmosphere\n    {\n        type totalPressure;\n        p0 uniform 0;\n    }\n";
const ALPHA_BC: &str = "    walls\n    {\n        type zeroGradient;\n    }\n    atmosphere\n    {\n        \
type inletOutlet;\n        inletValue uniform 0;\n        value uniform 0;\n    }\n";

fn field_file(class: &str, name: &str, dims: &str, internal: &str, bc: &str) -> String {
    format!(
        "{}dimensions {dims};\n\ninternalField {internal};\n\nboundaryField\n{{\n{bc}    frontAndBack\n    {{\n        \
         type empty;\n    }}\n}}\n",
        header(class, "0", name)
    )
}

/// Initial mud fraction of every cell, in OpenFOAM's cell order.
fn alpha_field(scene: &Scene, l: &Layout) -> String {
    let (xe, ye) = (l.x_edges(), l.y_edges());
    let fraction = |ix: usize, iy: usize| -> f64 {
        let (x0, x1, y0, y1) = (xe[ix], xe[ix + 1], ye[iy], ye[iy + 1]);
        let area = (x1 - x0) * (y1 - y0);
        let mut f = 0.0;
        for r in &scene.fluid.regions {
            f += match r {
                Region::Rectangle {
                    x_min_m,
                    x_max_m,
                    y_min_m,
                    y_max_m,
                } => {
                    let w = (x1.min(*x_max_m) - x0.max(*x_min_m)).max(0.0);
                    let h = (y1.min(*y_max_m) - y0.max(*y_min_m)).max(0.0);
                    w * h / area
                }
                Region::Polygon { points_m } => {
                    let poly: Vec<Vec2> = points_m.iter().map(|p| Vec2::new(p[0], p[1])).collect();
                    let n = 16;
                    let inside = (0..n * n)
                        .filter(|k| {
                            let q = Vec2::new(
                                x0 + ((k % n) as f64 + 0.5) / n as f64 * (x1 - x0),
                                y0 + ((k / n) as f64 + 0.5) / n as f64 * (y1 - y0),
                            );
                            point_in_polygon(q, &poly)
                        })
                        .count();
                    inside as f64 / (n * n) as f64
                }
            };
        }
        f.clamp(0.0, 1.0)
    };
    let order = l.cell_order();
    let mut list = String::with_capacity(order.len() * 8);
    let _ = write!(list, "nonuniform List<scalar>\n{}\n(\n", order.len());
    for &(ix, iy) in &order {
        let f = fraction(ix, iy);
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
    field_file("volScalarField", "alpha.mud", "[0 0 0 0 0 0 0]", &list, ALPHA_BC)
}
