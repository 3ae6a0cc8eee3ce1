//! Writes an OpenFOAM 1912 interFoam case (mud + air) for a scene.
//!
//! Layout as any OpenFOAM user expects: `system/` (blockMeshDict, controlDict, fvSchemes,
//! fvSolution, decomposeParDict), `constant/` (transportProperties, g, turbulenceProperties) and
//! `0/` (alpha.mud, U, p_rgh). The initial mud fraction of each cell is computed here from the
//! scene's regions (exact area for rectangles, 16 x 16 sub-samples for polygons), so no setFields
//! is needed and a depth that falls between cell faces (a 0.027 m tailwater on 2.5 mm cells) is
//! represented by a partly filled cell instead of being rounded to a face.

use crate::foam_files::{alpha_file, field_file, header, velocity_bc, P_BC, ZERO_GRADIENT_BC};
use crate::layout::Layout;
use crate::loads::LoadPlan;
use crate::turbulence;
use crate::viscosity;
use crate::CaseError;
use isph::geometry::Vec2;
use isph::rheology::Law;
use isph::scene::{Material, Region, Scene, VofTurbulence, VofViscosity};
use std::fmt::Write as _;
use std::path::Path;

/// What the generated case is, for the run and the summary.
#[derive(Debug, Clone)]
pub struct CaseInfo {
    pub layout: Layout,
    /// `interFoam` (one fluid and air) or `multiphaseInterFoam` (several fluids and air).
    pub solver: String,
    /// The liquid phases, each with its field `alpha.<name>`: `mud` for a one-fluid scene (the
    /// name the committed references use), else the scene's phase names; air comes on top.
    pub phases: Vec<String>,
    /// Cell size [m].
    pub cell_m: f64,
    /// interFoam's writeInterval [s]: a common divisor of the output times and the history interval.
    pub write_interval_s: f64,
    /// The viscosity model of each liquid, as written to transportProperties (for a table, the
    /// scene's law it holds).
    pub viscosity_model: String,
    /// Kinematic viscosity at rest nu0 of a non-Newtonian law as written [m^2/s]: the table's
    /// value at strain rate 0, or the cap nu0 / nuMax of `openfoam_cap` (the largest, with
    /// several phases; None if all are Newtonian).
    pub nu0_m2_s: Option<f64>,
    /// The pressure probes and wall forces the scene asks for (None: neither).
    pub loads: Option<LoadPlan>,
    /// With a start phase (`vof.start_max_dt_s`): the time it ends [s] and the controlDict
    /// of the rest of the run, which `run` puts in place of the start's before restarting.
    pub start_phase: Option<(f64, String)>,
}

/// Writes the whole case for `scene` at cell size `cell` [m] into `dir` (created if missing),
/// decomposed for `np` processes when `np` > 1.
pub fn write_case(scene: &Scene, cell: f64, dir: &Path, np: usize) -> Result<CaseInfo, CaseError> {
    let vof = scene.vof.as_ref().ok_or_else(|| CaseError::NoVof(scene.name.clone()))?;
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
    let u_bc = velocity_bc(scene)?;
    let write_interval = write_interval(scene)?;
    let loads = LoadPlan::new(scene, &layout, vof.air_density_kg_m3)?;
    let phases = vof_phases(scene)?;
    let mut blocks = String::new();
    let (mut models, mut nu0) = (Vec::new(), None::<f64>);
    for ph in &phases {
        let (model, block, cap) = transport(ph, vof.viscosity_model)?;
        blocks.push_str(&block);
        blocks.push('\n');
        models.push(if phases.len() > 1 {
            format!("{}: {model}", ph.name)
        } else {
            model
        });
        nu0 = match (nu0, cap) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }
    let viscosity_model = models.join(", ");
    let names: Vec<&str> = phases.iter().map(|p| p.name.as_str()).chain(["air"]).collect();
    let solver = solver_name(scene);

    clear_stale(dir)?;
    for sub in ["system", "constant"] {
        std::fs::create_dir_all(dir.join(sub)).map_err(|e| CaseError::io(&dir.join(sub), e))?;
    }
    let put = |rel: &str, text: String| -> Result<(), CaseError> {
        isph::output::write_atomic(&dir.join(rel), text.as_bytes()).map_err(|e| CaseError::Write(format!("{rel}: {e}")))
    };
    put("system/blockMeshDict", block_mesh_dict(&layout))?;
    let objects = loads.as_ref().map(|l| l.function_objects()).unwrap_or_default();
    let start_phase = crate::controls::write(dir, scene, vof, solver, cell, write_interval, &objects, &names)?;
    put(
        "system/decomposeParDict",
        format!(
            "{}numberOfSubdomains {np};\nmethod simple;\ncoeffs\n{{\n    n ({np} 1 1);\n}}\n",
            header("dictionary", "system", "decomposeParDict")
        ),
    )?;
    put(
        "constant/transportProperties",
        transport_properties(vof, &blocks, &names),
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
    turbulence::supported(vof.turbulence, solver)?;
    put(
        "constant/turbulenceProperties",
        turbulence::properties(scene, vof.turbulence),
    )?;
    // a staircase bed is cut out of the blockMesh mesh by subsetMesh, which would try to map
    // fields of the uncut size, and createPatch would rewrite the fields' wall entries for the
    // split patches: the fields wait in 0.orig until the mesh is final
    let split = loads.as_ref().is_some_and(LoadPlan::splits_walls);
    let t0 = if layout.flat_bed() && !split { "0" } else { "0.orig" };
    std::fs::create_dir_all(dir.join(t0)).map_err(|e| CaseError::io(&dir.join(t0), e))?;
    if !layout.flat_bed() {
        put("system/topoSetDict", topo_set_dict(&layout))?;
    }
    if let Some(l) = loads.as_ref().filter(|l| l.splits_walls()) {
        let topo = format!(
            "{}{}",
            header("dictionary", "system", "topoSetDict"),
            l.topo_set_actions()
        );
        put("system/topoSetDict.walls", topo)?;
        let create = format!(
            "{}{}",
            header("dictionary", "system", "createPatchDict"),
            l.create_patch_entries()
        );
        put("system/createPatchDict", create)?;
    }
    let fractions = volume_fractions(scene, &layout, &phases);
    for (ph, f) in phases.iter().zip(&fractions) {
        put(&format!("{t0}/alpha.{}", ph.name), alpha_file(&ph.name, f, 0.0))?;
    }
    if phases.len() > 1 {
        // multiphaseInterFoam: air is a phase of its own, and `alphas` (the phase index field it
        // writes for viewing) is read if present
        let n = layout.n_cells();
        let air: Vec<f64> = (0..n)
            .map(|c| (1.0 - fractions.iter().map(|f| f[c]).sum::<f64>()).clamp(0.0, 1.0))
            .collect();
        put(&format!("{t0}/alpha.air"), alpha_file("air", &air, 1.0))?;
        put(
            &format!("{t0}/alphas"),
            field_file(
                "volScalarField",
                "alphas",
                "[0 0 0 0 0 0 0]",
                "uniform 0",
                ZERO_GRADIENT_BC,
            ),
        )?;
    }
    write_scene(scene, &dir.join("scene.toml"))?;
    put(
        &format!("{t0}/U"),
        field_file("volVectorField", "U", "[0 1 -1 0 0 0 0]", "uniform (0 0 0)", &u_bc),
    )?;
    put(
        &format!("{t0}/p_rgh"),
        field_file("volScalarField", "p_rgh", "[1 -1 -2 0 0 0 0]", "uniform 0", P_BC),
    )?;
    if vof.turbulence == VofTurbulence::SceneLes {
        put(&format!("{t0}/nut"), turbulence::nut_file())?;
    }
    Ok(CaseInfo {
        layout,
        solver: solver.to_string(),
        phases: phases.iter().map(|p| p.name.clone()).collect(),
        cell_m: cell,
        write_interval_s: write_interval,
        viscosity_model,
        nu0_m2_s: nu0,
        loads,
        start_phase,
    })
}

/// Writes the scene as TOML (after validation and defaults), the provenance of a case or of
/// sampled results.
pub fn write_scene(scene: &Scene, path: &Path) -> Result<(), CaseError> {
    let text = toml::to_string(scene).map_err(|e| CaseError::Write(format!("{}: {e}", path.display())))?;
    isph::output::write_atomic(path, text.as_bytes()).map_err(|e| CaseError::Write(e.to_string()))
}

/// Removes what an earlier case in `dir` left that the new one would not overwrite: the mesh,
/// time directories, processor directories, function-object output and logs.
fn clear_stale(dir: &Path) -> Result<(), CaseError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        // 0 and 0.orig too: the fields are written anew into one of them
        let time_dir = name.parse::<f64>().is_ok() || name == "0.orig";
        let stale = name.starts_with("processor") || name.starts_with("log.") || name == "postProcessing";
        if time_dir || stale {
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

/// One liquid of the VOF case: a scene material under the name the case gives it.
struct VofPhase<'a> {
    /// Field and dictionary name: `mud` for a one-fluid scene, else the scene's phase name.
    name: String,
    /// Where errors point: `fluid` or `phases[k]`.
    field: String,
    material: Material<'a>,
}

/// The liquids of the case, checked for names OpenFOAM takes as field names.
fn vof_phases(scene: &Scene) -> Result<Vec<VofPhase<'_>>, CaseError> {
    let materials = scene.materials();
    let multi = materials.len() > 1;
    materials
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let field = isph::scene::material_field(k);
            let name = if multi { m.name.to_string() } else { "mud".to_string() };
            let word = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if multi && (!word || name == "air") {
                return Err(CaseError::Unsupported {
                    field: format!("{field}.name"),
                    why: format!(
                        "\"{name}\" cannot name a VOF phase: give a letter then letters, digits or \
                         '_', other than \"air\" (the case's gas phase)"
                    ),
                });
            }
            Ok(VofPhase {
                name,
                field,
                material: *m,
            })
        })
        .collect()
}

/// interFoam for one fluid and air, multiphaseInterFoam for more.
pub fn solver_name(scene: &Scene) -> &'static str {
    if scene.phases.is_empty() {
        "interFoam"
    } else {
        "multiphaseInterFoam"
    }
}

/// A liquid's block of transportProperties: (model name, text, kinematic viscosity at rest).
fn transport(ph: &VofPhase, mode: VofViscosity) -> Result<(String, String, Option<f64>), CaseError> {
    let rho = ph.material.density_kg_m3;
    let law = ph.material.rheology.law().ok_or_else(|| CaseError::Unsupported {
        field: format!("{}.rheology", ph.field),
        why: "an inviscid fluid has no VOF counterpart here; give it a viscosity".into(),
    })?;
    let rest = law.rest_viscosity();
    let mut s = format!("{}\n{{\n", ph.name);
    let out = match (law, mode) {
        (Law::Newtonian { mu_pa_s }, _) => {
            let _ = write!(s, "    transportModel Newtonian;\n    nu {:e};\n", mu_pa_s / rho);
            ("Newtonian".to_string(), None)
        }
        // the scene's own law, regularisation included (viscosity.rs)
        (_, VofViscosity::Table) => {
            let table = viscosity::law_table(&law, rho);
            s.push_str(&viscosity::strain_rate_function(&table));
            (
                format!(
                    "strainRateFunction: {}-point table of {}",
                    table.len(),
                    viscosity::describe(&law)
                ),
                Some(table[0].1),
            )
        }
        (_, VofViscosity::OpenfoamCap) if rest.is_nan() || rest <= 0.0 => {
            // OpenFOAM's laws are capped at nu0 / nuMax, set at the rest viscosity: zero for a
            // shear-thickening law without yield stress would make the mud inviscid
            return Err(CaseError::Unsupported {
                field: format!("{}.rheology", ph.field),
                why: "a law whose viscosity at rest is 0 (shear-thickening, index > 1, without a yield \
                      stress) has no cap to give OpenFOAM's nu0 / nuMax; use vof.viscosity_model = \
                      \"table\""
                    .into(),
            });
        }
        // nu = min(nu0, (tau0 + k sr^n) / sr) in OpenFOAM: a cap, set at the rest viscosity
        // of the scene's regularised law (Papanastasiou: tau_B m + K m^(1-n)), divided by rho
        (Law::HerschelBulkley { tau_b, k, n, .. }, VofViscosity::OpenfoamCap) => {
            let nu0 = rest / rho;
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
        (Law::PowerLaw { k, n, .. }, VofViscosity::OpenfoamCap) => {
            let nu_max = rest / rho;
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

fn block_mesh_dict(l: &Layout) -> String {
    let (nxp, nyp) = (l.x_breaks.len(), l.y_breaks.len());
    let v = |i: usize, j: usize, k: usize| k * nxp * nyp + j * nxp + i;
    let mut s = header("dictionary", "system", "blockMeshDict");
    s.push_str("scale 1;\n\nvertices\n(\n");
    for k in 0..2 {
        for &y in &l.y_breaks {
            for &x in &l.x_breaks {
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

/// topoSetDict: the cellSet `kept` of the cells above a staircase bed, for subsetMesh.
fn topo_set_dict(l: &Layout) -> String {
    let mut labels = String::new();
    for (k, c) in l.kept_block_mesh_cells().iter().enumerate() {
        let _ = write!(labels, "{c}{}", if k % 16 == 15 { "\n            " } else { " " });
    }
    format!(
        "{}actions\n(\n    {{\n        name kept;\n        type cellSet;\n        action new;\n        \
         source labelToCell;\n        value\n        (\n            {labels}\n        );\n    }}\n);\n",
        header("dictionary", "system", "topoSetDict")
    )
}

/// transportProperties: interFoam's two phases and `sigma`, or multiphaseInterFoam's list of
/// phases and a zero `sigmas` for every pair (the ISPH model has no surface tension).
fn transport_properties(vof: &isph::scene::VofReference, blocks: &str, names: &[&str]) -> String {
    let head = header("dictionary", "constant", "transportProperties");
    let air = format!(
        "air\n{{\n    transportModel Newtonian;\n    nu {};\n    rho {};\n}}\n",
        vof.air_viscosity_m2_s, vof.air_density_kg_m3
    );
    if names.len() <= 2 {
        return format!(
            "{head}// mud: the scene's fluid, its stresses divided by rho (OpenFOAM's coefficients are kinematic)\n\
             phases (mud air);\n\n{blocks}{air}\n// no surface tension: the ISPH model has none\nsigma 0;\n"
        );
    }
    let mut sigmas = String::new();
    for (i, a) in names.iter().enumerate() {
        for b in &names[i + 1..] {
            let _ = writeln!(sigmas, "    ({a} {b}) 0");
        }
    }
    format!(
        "{head}// the scene's phases, their stresses divided by rho (OpenFOAM's coefficients are kinematic), \
         and air\nphases\n(\n{blocks}{air});\n\n// no surface tension: the ISPH model has none\nsigmas\n(\n{sigmas});\n"
    )
}

/// Initial volume fraction of each liquid in every cell, in OpenFOAM's cell order.
///
/// One liquid on a flat bed: exact areas for rectangles, 16 x 16 sub-samples for polygons (the
/// committed references were made so). Otherwise 16 x 16 sub-samples per cell, each point taken
/// by the last phase whose regions hold it (a phase replaces `fluid` where they overlap, as in
/// the ISPH scene); points under a staircase bed do not count.
fn volume_fractions(scene: &Scene, l: &Layout, phases: &[VofPhase]) -> Vec<Vec<f64>> {
    let order = l.cell_order();
    let (xe, ye) = (l.x_edges(), l.y_edges());
    if phases.len() == 1 && l.flat_bed() {
        let cell = |ix: usize, iy: usize| [xe[ix], xe[ix + 1], ye[iy], ye[iy + 1]];
        return vec![order
            .iter()
            .map(|&(ix, iy)| single_fluid_fraction(scene, cell(ix, iy)))
            .collect()];
    }
    let n = 16;
    let mut out = vec![vec![0.0; order.len()]; phases.len()];
    for (c, &(ix, iy)) in order.iter().enumerate() {
        let mut count = vec![0usize; phases.len()];
        let mut counted = 0usize;
        for k in 0..n * n {
            let x = xe[ix] + ((k % n) as f64 + 0.5) / n as f64 * (xe[ix + 1] - xe[ix]);
            let y = ye[iy] + ((k / n) as f64 + 0.5) / n as f64 * (ye[iy + 1] - ye[iy]);
            let q = Vec2::new(x, y);
            match phases
                .iter()
                .rposition(|ph| ph.material.regions.iter().any(|r| r.contains(q)))
            {
                Some(p) => count[p] += 1,
                // the part of a kept cell under a staircase bed is solid, neither liquid nor air
                None if y < l.bed_at(x) => continue,
                None => {}
            }
            counted += 1;
        }
        for (p, &m) in count.iter().enumerate() {
            out[p][c] = if counted == 0 { 0.0 } else { m as f64 / counted as f64 };
        }
    }
    out
}

/// The one-fluid, flat-bed fraction of the cell [x0, x1] x [y0, y1].
fn single_fluid_fraction(scene: &Scene, [x0, x1, y0, y1]: [f64; 4]) -> f64 {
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
            Region::Polygon { .. } => {
                let n = 16;
                let inside = (0..n * n)
                    .filter(|k| {
                        let q = Vec2::new(
                            x0 + ((k % n) as f64 + 0.5) / n as f64 * (x1 - x0),
                            y0 + ((k / n) as f64 + 0.5) / n as f64 * (y1 - y0),
                        );
                        r.contains(q)
                    })
                    .count();
                inside as f64 / (n * n) as f64
            }
        };
    }
    f.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mud() -> Scene {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml");
        Scene::from_file(&p).unwrap()
    }

    fn block(scene: &Scene, mode: VofViscosity) -> (String, String, Option<f64>) {
        let phases = vof_phases(scene).unwrap();
        transport(&phases[0], mode).unwrap()
    }

    #[test]
    fn a_start_phase_ends_at_a_write_time_and_the_rest_restarts_from_it() {
        let text =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml"))
                .unwrap();
        let dir = std::env::temp_dir().join(format!("ofc_start_{}", std::process::id()));
        let with = text.replace(
            "[vof]",
            "[vof]\nstart_max_dt_s = 5e-5\nstart_until_s = 0.01\npressure_solver = \"gamg\"\npressure_tolerance = 1e-9",
        );
        let info = write_case(&Scene::from_toml_str(&with).unwrap(), 0.01, &dir, 1).unwrap();
        // the write interval is 0.02 s: the start phase runs to the first write time after 0.01
        let (until, rest) = info.start_phase.unwrap();
        assert_eq!(until, 0.02);
        let start = std::fs::read_to_string(dir.join("system/controlDict")).unwrap();
        for line in [
            "startFrom startTime;",
            "endTime 0.02;",
            "maxDeltaT 0.00005;",
            "deltaT 5e-5;",
        ] {
            assert!(start.contains(line), "{line} not in\n{start}");
        }
        for line in ["startFrom latestTime;", "endTime 0.6;", "maxDeltaT 0.001;"] {
            assert!(rest.contains(line), "{line} not in\n{rest}");
        }
        let fv = std::fs::read_to_string(dir.join("system/fvSolution")).unwrap();
        assert!(
            fv.contains("solver GAMG;\n        smoother DIC;\n        tolerance 1e-9;\n        relTol 0;"),
            "{fv}"
        );
        // without one: one controlDict, PCG as the committed references were made
        let info = write_case(&Scene::from_toml_str(&text).unwrap(), 0.01, &dir, 1).unwrap();
        assert!(info.start_phase.is_none());
        let fv = std::fs::read_to_string(dir.join("system/fvSolution")).unwrap();
        assert!(
            fv.contains("solver PCG;\n        preconditioner DIC;\n        tolerance 1e-7;\n        relTol 0.05;"),
            "{fv}"
        );
        // one of the two alone is refused, naming the other
        let half = text.replace("[vof]", "[vof]\nstart_max_dt_s = 5e-5");
        let e = Scene::from_toml_str(&half).unwrap_err().to_string();
        assert!(e.contains("vof.start_until_s"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_mud_gets_its_own_law_as_a_table_by_default() {
        let s = mud();
        assert_eq!(s.vof.as_ref().unwrap().viscosity_model, VofViscosity::Table);
        let (model, text, nu0) = block(&s, VofViscosity::Table);
        assert_eq!(
            model,
            "strainRateFunction: 302-point table of herschel_bulkley tau_B = 25 Pa, K = 0.07 Pa s^n, \
             n = 0.5, papanastasiou m = 100 s"
        );
        assert!(
            text.starts_with("mud\n{\n") && text.ends_with("    rho 1200;\n}\n"),
            "{text}"
        );
        assert!(text.contains("transportModel strainRateFunction;") && !text.contains("HerschelBulkley"));
        // the Papanastasiou plateau over rho, as the cap below
        assert_eq!(nu0, Some((25.0 * 100.0 + 0.07 * 10.0) / 1200.0));
    }

    #[test]
    fn openfoam_cap_writes_herschel_bulkley_capped_at_the_rest_viscosity() {
        let (model, text, nu0) = block(&mud(), VofViscosity::OpenfoamCap);
        assert_eq!(model, "HerschelBulkley");
        assert_eq!(nu0, Some(2.0839166666666666));
        assert!(
            text.contains(
                "    transportModel HerschelBulkley;\n    HerschelBulkleyCoeffs\n    {\n        \
                 tau0 2.0833333333333332e-2;\n        k 5.833333333333334e-5;\n        n 0.5;\n        \
                 nu0 2.0839166666666666e0;\n    }\n"
            ),
            "{text}"
        );
        // a shear-thickening law has no cap to give; the table holds it (nu = 0 at rest)
        let mut thick = mud();
        thick.fluid.rheology = isph::scene::Rheology::PowerLaw {
            consistency_pa_sn: 0.07,
            index: 1.5,
            regularisation: isph::scene::default_regularisation(),
        };
        let phases = vof_phases(&thick).unwrap();
        let e = transport(&phases[0], VofViscosity::OpenfoamCap)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("fluid.rheology") && e.contains("at rest is 0") && e.contains("table"),
            "{e}"
        );
        let (model, _, nu0) = transport(&phases[0], VofViscosity::Table).unwrap();
        assert!(
            model.starts_with("strainRateFunction") && model.contains("power_law"),
            "{model}"
        );
        assert_eq!(nu0, Some(0.0));
    }
}
