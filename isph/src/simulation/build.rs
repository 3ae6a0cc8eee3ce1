//! What `Simulation::new` builds from a scene: the viscous model, the free-surface condition of
//! the Poisson equation and the ordered list of stages. Each part is built only if the scene
//! declares the physics it serves: an inviscid scene has no viscous stage, a Newtonian one no
//! Herschel-Bulkley law or eddy viscosity, a single-phase one no multi-phase stage, a scene
//! without `[shifting]` no shifting stage.

use super::stages::Stage;
use crate::kernel::Kernel;
use crate::pressure;
use crate::rheology::Law;
use crate::scene::{Scene, SurfacePressure, Turbulence, ViscosityMode};
use crate::turbulence::Smagorinsky;
use crate::viscosity::ViscousModel;

/// The stages of one step for `scene`, in order.
pub fn stages(scene: &Scene) -> Vec<Stage> {
    let viscous = scene.is_viscous();
    let mut s = Vec::with_capacity(12);
    if viscous {
        s.extend([Stage::NeighboursStart, Stage::ViscousPredictor]);
    } else {
        s.push(Stage::Predictor);
    }
    s.extend([Stage::Drift, Stage::Neighbours]);
    let multiphase = scene.materials().len() > 1;
    if multiphase {
        s.push(Stage::WallRestDensity);
    }
    s.extend([
        Stage::DensityAndSurface,
        Stage::Projection,
        Stage::Corrector { multiphase },
        Stage::Boundaries,
    ]);
    if scene.shifting.is_some() {
        s.push(Stage::Shifting);
    }
    s
}

/// The viscous model of a viscous scene, None for an inviscid one; `h` is the smoothing length
/// [m].
pub fn viscous_model(scene: &Scene, h: f64) -> Option<ViscousModel> {
    if !scene.is_viscous() {
        return None;
    }
    let laws = scene
        .materials()
        .iter()
        .map(|m| m.rheology.law().unwrap_or(Law::Newtonian { mu_pa_s: 0.0 }))
        .collect();
    let turbulence = scene.turbulence.as_ref().map(|t| match *t {
        Turbulence::Smagorinsky { constant, wall_damping } => Smagorinsky {
            constant,
            filter_width_m: scene.numerics.dx_m,
            wall_damping,
        },
    });
    let v = &scene.numerics.viscosity;
    Some(ViscousModel {
        laws,
        turbulence,
        operator: scene.fluid.viscous_operator,
        implicit: scene.viscosity_mode() == ViscosityMode::Implicit,
        tolerance: v.tolerance,
        max_iterations: v.max_iterations,
        preconditioner: v.preconditioner,
        eta_m: scene.numerics.pressure.eta_over_h * h,
        pair_rate: v.pair_rate,
        wall_velocity: v.wall_velocity,
        min_wall_distance_m: 0.5 * scene.numerics.dx_m,
        wall_forces: scene.output.wall_forces,
        wall_function: scene.wall_function.clone(),
    })
}

/// How P = 0 at the free surface enters the Poisson equation.
pub fn surface_condition(scene: &Scene, kernel: &Kernel) -> pressure::poisson::Surface {
    match scene.numerics.free_surface.pressure_condition {
        SurfacePressure::Dirichlet => pressure::poisson::Surface::Dirichlet,
        SurfacePressure::GhostAir => {
            let mut full = [0.0; crate::material::MAX_PHASES];
            let dx = scene.numerics.dx_m;
            for (k, m) in scene.materials().iter().enumerate() {
                let rho = m.density_kg_m3;
                let eta = scene.numerics.pressure.eta_over_h * kernel.h;
                full[k] = pressure::poisson::full_lattice_coefficient(kernel, dx, rho * dx * dx, rho, eta);
            }
            pressure::poisson::Surface::GhostAir { full }
        }
    }
}

/// A line per stage for `isph check` and the tests: the stage's name and the parts it runs
/// (for the viscous predictor: explicit or implicit, the operator, each phase's law, LES, the
/// wall function; for
/// the corrector of a multi-phase scene: the Hu & Adams pair force).
pub fn describe(stages: &[Stage], viscous: Option<&ViscousModel>) -> Vec<String> {
    stages
        .iter()
        .map(|s| match (s, viscous) {
            (Stage::ViscousPredictor, Some(m)) => {
                let mut parts = vec![
                    if m.implicit { "implicit" } else { "explicit" }.to_string(),
                    m.operator.name().to_string(),
                ];
                parts.extend(m.laws.iter().map(|l| law_name(l).to_string()));
                if m.turbulence.is_some() {
                    parts.push("smagorinsky".into());
                }
                if let Some(w) = &m.wall_function {
                    parts.push("log_law_walls".into());
                    if w.side_walls_width_m.is_some() {
                        parts.push("side_walls".into());
                    }
                }
                format!("{} ({})", s.name(), parts.join(", "))
            }
            (Stage::Corrector { multiphase: true }, _) => format!("{} (hu_adams_2006)", s.name()),
            _ => s.name().to_string(),
        })
        .collect()
}

fn law_name(l: &Law) -> &'static str {
    match l {
        Law::Newtonian { .. } => "newtonian",
        Law::PowerLaw { .. } => "power_law",
        Law::HerschelBulkley { .. } => "herschel_bulkley",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The stages every shipped scene builds: each has exactly the parts its physics declares
    /// (a Newtonian scene no Herschel-Bulkley law or LES, a single-phase one no wall density, a
    /// scene without `[shifting]` no shifting). A new shipped scene needs its line here.
    const SHIPPED: [(&str, &str); 23] = [
        ("dambreak_mud.toml", "neighbours_start -> viscous_predictor (implicit, morris_transpose, herschel_bulkley, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("dambreak_mud_arrest.toml", "neighbours_start -> viscous_predictor (implicit, morris, herschel_bulkley, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("dambreak_water_ko.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"),
        ("dambreak_water_lobovsky.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("dambreak_water_mm.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"),
        ("gate_regular.toml", "neighbours_start -> viscous_predictor (implicit, morris_transpose, herschel_bulkley, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("gate_submerged.toml", "neighbours_start -> viscous_predictor (implicit, morris_transpose, herschel_bulkley, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("hydrostatic.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"),
        ("multiphase/landslide.toml", "neighbours_start -> viscous_predictor (implicit, morris, newtonian, herschel_bulkley) -> drift -> neighbours -> wall_rest_density -> density_and_surface -> projection -> corrector (hu_adams_2006) -> boundaries -> shifting"),
        ("multiphase/landslide_small.toml", "neighbours_start -> viscous_predictor (implicit, morris, newtonian, herschel_bulkley) -> drift -> neighbours -> wall_rest_density -> density_and_surface -> projection -> corrector (hu_adams_2006) -> boundaries -> shifting"),
        ("multiphase/lock_exchange.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian, newtonian) -> drift -> neighbours -> wall_rest_density -> density_and_surface -> projection -> corrector (hu_adams_2006) -> boundaries -> shifting"),
        ("multiphase/two_layer_hydrostatic.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian, newtonian) -> drift -> neighbours -> wall_rest_density -> density_and_surface -> projection -> corrector (hu_adams_2006) -> boundaries"),
        ("poiseuille_hb.toml", "neighbours_start -> viscous_predictor (implicit, morris, herschel_bulkley) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/adaptive_largest.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"),
        ("stability/gate_no_tailwater.toml", "neighbours_start -> viscous_predictor (implicit, morris, herschel_bulkley, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/hydrostatic_20s.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"),
        ("stability/mud_stiff_regularisation.toml", "neighbours_start -> viscous_predictor (implicit, morris, herschel_bulkley, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/power_law_n02.toml", "neighbours_start -> viscous_predictor (implicit, morris, power_law) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/rigid_column.toml", "neighbours_start -> viscous_predictor (implicit, morris, herschel_bulkley) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"),
        ("stability/shear_thickening_n15.toml", "neighbours_start -> viscous_predictor (explicit, morris, power_law) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/water_impact_fallback.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/water_les_impact.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian, smagorinsky) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
        ("stability/water_wall_function_impact.toml", "neighbours_start -> viscous_predictor (explicit, morris, newtonian, smagorinsky, log_law_walls, side_walls) -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries -> shifting"),
    ];

    fn describe_scene(scene: &Scene) -> String {
        let h = scene.h();
        describe(&stages(scene), viscous_model(scene, h).as_ref()).join(" -> ")
    }

    #[test]
    fn every_shipped_scene_builds_the_stages_of_its_physics() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes");
        let mut found = Vec::new();
        for sub in ["", "multiphase", "stability"] {
            for e in std::fs::read_dir(dir.join(sub)).unwrap() {
                let p = e.unwrap().path();
                if p.extension().is_some_and(|x| x == "toml") {
                    let name = Path::new(sub).join(p.file_name().unwrap());
                    found.push((name.display().to_string(), p));
                }
            }
        }
        found.sort();
        let listed: Vec<&str> = SHIPPED.iter().map(|s| s.0).collect();
        let shipped: Vec<&str> = found.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(listed, shipped, "the table must list every shipped scene");
        for ((name, path), (_, want)) in found.iter().zip(SHIPPED) {
            let scene = Scene::from_file(path).unwrap();
            assert_eq!(describe_scene(&scene), want, "{name}");
        }
    }

    #[test]
    fn an_inviscid_scene_builds_no_viscous_stage_and_a_multiphase_one_its_wall_density() {
        let text = r#"
name = "box"
[numerics]
dx_m = 0.01
t_end_s = 0.1
time_step = { mode = "fixed", dt_s = 0.001 }
[fluid]
density_kg_m3 = 1000.0
rheology = { model = "inviscid" }
regions = [{ shape = "rectangle", x_min_m = 0.0, x_max_m = 0.1, y_min_m = 0.0, y_max_m = 0.1 }]
[[walls]]
points_m = [[0.0, 0.2], [0.0, 0.0], [0.1, 0.0], [0.1, 0.2]]
solid_side = "right"
[output]
times_s = [0.05]
"#;
        let scene = Scene::from_toml_str(text).unwrap();
        assert_eq!(
            describe_scene(&scene),
            "predictor -> drift -> neighbours -> density_and_surface -> projection -> corrector -> boundaries"
        );
        assert!(viscous_model(&scene, scene.h()).is_none());
        let mut two = scene.clone();
        two.phases.push(crate::scene::Phase {
            name: "heavy".into(),
            density_kg_m3: 2000.0,
            rheology: crate::scene::Rheology::Inviscid,
            regions: scene.fluid.regions.clone(),
        });
        assert!(stages(&two).contains(&Stage::WallRestDensity));
        assert!(stages(&two).contains(&Stage::Corrector { multiphase: true }));
    }
}
