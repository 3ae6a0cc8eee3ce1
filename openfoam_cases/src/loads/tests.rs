use super::read::*;
use super::*;
use crate::layout::Layout;
use std::path::Path;

/// A tank 1 m long and 0.6 m high with `walls` (TOML array of tables) and `output` lines.
fn scene(walls: &str, output: &str) -> Scene {
    Scene::from_toml_str(&format!(
        r#"
name = "tank"
[numerics]
dx_m = 0.01
t_end_s = 0.1
time_step = {{ mode = "fixed", dt_s = 0.001 }}
[fluid]
density_kg_m3 = 1000.0
rheology = {{ model = "newtonian", viscosity_pa_s = 1.0e-3 }}
regions = [{{ shape = "rectangle", x_min_m = 0.0, x_max_m = 0.3, y_min_m = 0.0, y_max_m = 0.2 }}]
{walls}
[output]
times_s = [0.05]
history_interval_s = 0.002
{output}
[vof]
cell_m = 0.1
"#
    ))
    .unwrap()
}

const TANK: &str = "[[walls]]\npoints_m = [[0.0, 0.6], [0.0, 0.0], [1.0, 0.0], [1.0, 0.6]]\nsolid_side = \"right\"\n";
const PLATE: &str = "[[walls]]\npoints_m = [[0.5, 0.2], [0.5, 0.4]]\nsolid_side = \"both\"\nthickness_m = 0.2\n";
const SLOPE: &str =
    "[[walls]]\npoints_m = [[0.0, 0.6], [0.0, 0.4], [0.4, 0.0], [1.0, 0.0], [1.0, 0.6]]\nsolid_side = \"right\"\n";

fn plan(s: &Scene) -> Result<Option<LoadPlan>, CaseError> {
    LoadPlan::new(s, &Layout::from_scene(s, 0.1).unwrap(), 1.2)
}

fn lobovsky() -> Scene {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_water_lobovsky.toml");
    Scene::from_file(&p).unwrap()
}

#[test]
fn a_scene_without_probes_or_forces_has_no_plan() {
    assert!(plan(&scene(TANK, "")).unwrap().is_none());
}

#[test]
fn the_lobovsky_wall_sensors_sit_on_their_wall_faces_and_its_walls_are_three_patches() {
    let s = lobovsky();
    let layout = Layout::from_scene(&s, 0.005).unwrap();
    let p = LoadPlan::new(&s, &layout, 1.0).unwrap().unwrap();
    assert_eq!(p.interval_s, 0.001);
    assert!(p.probes.iter().all(|q| q.site == ProbeSite::Wall));
    // each sensor on its wall face, 1e-4 cells inside; the one at 15 mm, between two faces, kept
    // as far from the lower face's end
    assert_eq!(p.probes[0].sample, [1.61 - 5e-7, 0.003]);
    assert_eq!(p.probes[1].sample, [1.61 - 5e-7, 0.015 - 5e-7]);
    // the open top at 0.6 m: interFoam's p there is rho_air g y = -5.886 Pa
    assert!((p.p_atmosphere_pa - -9.81 * 0.6).abs() < 1e-12);
    let names: Vec<String> = p.segments.iter().map(SegmentPatch::name).collect();
    assert_eq!(names, ["wall0_seg0", "wall0_seg1", "wall0_seg2"]);
    // 0.6 / 0.005 faces on each side, 1.61 / 0.005 on the bed
    let counts: Vec<usize> = p.segments.iter().map(|s| s.faces.len()).collect();
    assert_eq!(counts, [120, 322, 120]);
    let fo = p.function_objects();
    for text in [
        "    pressureProbes\n    {\n        type probes;\n        libs (\"libsampling.so\");\n        \
         writeControl adjustableRunTime;\n        writeInterval 0.001;\n        interpolationScheme cellPoint;\n        \
         fields (p);\n        probeLocations\n        (\n            (1.609999500 0.003000000 0.002500000)\n",
        "            (1.609999500 0.079999500 0.002500000)\n        );\n    }\n",
        "    pressureProbesSteps\n    {\n        type probes;\n        libs (\"libsampling.so\");\n        \
         writeControl timeStep;\n        writeInterval 1;\n        interpolationScheme cellPoint;\n",
        "    forces_wall0_seg2\n    {\n        type forces;\n        libs (\"libforces.so\");\n        \
         executeControl adjustableRunTime;\n        executeInterval 0.001;\n        writeControl adjustableRunTime;\n        \
         writeInterval 0.001;\n        patches (wall0_seg2);\n        p p;\n        U U;\n        rho rho;\n        \
         pRef -5.886e0;\n        CofR (0 0 0);\n    }\n",
    ] {
        assert!(fo.contains(text), "missing\n{text}\nin\n{fo}");
    }
    // one box per straight run of faces, thin across the wall and in z
    let topo = p.topo_set_actions();
    assert_eq!(topo.matches("source boxToFace").count(), 3);
    assert!(
        topo.contains("(1.609998750 0.000000000 0.001250000) (1.610001250 0.600000000 0.003750000)"),
        "{topo}"
    );
    let create = p.create_patch_entries();
    assert_eq!(create.matches("inGroups (walls);").count(), 3);
    assert!(create.contains("name wall0_seg1;") && create.contains("set wall0_seg1;"));
}

#[test]
fn a_plate_gets_the_faces_around_it_and_the_tank_the_rest() {
    let s = scene(&format!("{TANK}{PLATE}"), "wall_forces = true");
    let layout = Layout::from_scene(&s, 0.1).unwrap();
    let p = LoadPlan::new(&s, &layout, 1.0).unwrap().unwrap();
    let counts: Vec<(String, usize)> = p.segments.iter().map(|s| (s.name(), s.faces.len())).collect();
    // 6 + 10 + 6 tank faces; the plate (x 0.4..0.6, y 0.1..0.5) two faces wide and four high:
    // 4 + 4 sides and 2 + 2 ends
    let expected = [
        ("wall0_seg0", 6),
        ("wall0_seg1", 10),
        ("wall0_seg2", 6),
        ("wall1_seg0", 12),
    ];
    assert_eq!(counts, expected.map(|(n, c)| (n.to_string(), c)).to_vec(), "{counts:?}");
    let total: usize = wall_faces(&layout).len();
    assert_eq!(total, 34);
    // the plate's faces as four runs: two sides, two ends
    assert_eq!(runs(&p.segments[3].faces).len(), 4);
    // wall forces and no probes: no probe function object; each patch's forces at the history
    // times and at every step
    let fo = p.function_objects();
    assert!(
        !fo.contains("type probes") && fo.matches("type forces;").count() == 8,
        "{fo}"
    );
    assert!(
        fo.contains(
            "    forces_wall1_seg0_steps\n    {\n        type forces;\n        libs (\"libforces.so\");\n        \
             executeControl timeStep;\n        executeInterval 1;\n        writeControl timeStep;\n        \
             writeInterval 1;\n        patches (wall1_seg0);\n"
        ),
        "{fo}"
    );
}

#[test]
fn a_staircase_bed_gives_its_steps_to_the_slope() {
    let s = scene(
        SLOPE,
        "wall_forces = true\npressure_probes_m = [[0.2, 0.2], [0.25, 0.35], [0.7, 0.0]]",
    );
    let layout = Layout::from_scene(&s, 0.1).unwrap();
    let p = LoadPlan::new(&s, &layout, 1.0).unwrap().unwrap();
    // on the slope's line (a wall sensor), in a cell above it, on the flat bed
    let sites: Vec<ProbeSite> = p.probes.iter().map(|q| q.site).collect();
    assert_eq!(sites, [ProbeSite::Wall, ProbeSite::Cell, ProbeSite::Wall]);
    let counts: Vec<usize> = p.segments.iter().map(|s| s.faces.len()).collect();
    // left side above the slope 2 faces, the slope's staircase 4 + 4, the flat bed 6, the
    // right side 6
    assert_eq!(counts, [2, 8, 6, 6]);
    assert_eq!(counts.iter().sum::<usize>(), wall_faces(&layout).len());
}

#[test]
fn probes_the_mesh_has_no_fluid_at_are_refused_naming_the_probe() {
    // the probes are set after the scene is read: the scene's own check (isph::loads) refuses
    // most of them already, and this is the VOF mesh's check behind it
    for (probes, words) in [
        (
            &[[0.5, 0.1], [1.2, 0.1]][..],
            &["output.pressure_probes_m[1]", "[1.2, 0.1]", "outside the VOF mesh"][..],
        ),
        (
            &[[0.5, 0.3]][..],
            &[
                "output.pressure_probes_m[0]",
                "on the line of walls[1]",
                "0.1 m either side",
            ][..],
        ),
        (
            &[[0.45, 0.3]][..],
            &["output.pressure_probes_m[0]", "inside a plate"][..],
        ),
        (&[[0.5, 0.7]][..], &["outside the VOF mesh", "y in [0, 0.6] m"][..]),
    ] {
        let mut s = scene(&format!("{TANK}{PLATE}"), "");
        s.output.pressure_probes_m = probes.to_vec();
        let e = plan(&s).unwrap_err().to_string();
        for w in words {
            assert!(e.contains(w), "'{w}' missing from: {e}");
        }
    }
    let mut s = scene(SLOPE, "");
    s.output.pressure_probes_m = vec![[0.1, 0.1]];
    let e = plan(&s).unwrap_err().to_string();
    assert!(e.contains("below the bed"), "{e}");
    // on a plate's face, in the fluid beside it
    let s = scene(
        &format!("{TANK}{PLATE}"),
        "pressure_probes_m = [[0.6, 0.35], [0.65, 0.3]]",
    );
    let probes = plan(&s).unwrap().unwrap().probes;
    assert_eq!(
        probes.iter().map(|q| q.site).collect::<Vec<_>>(),
        [ProbeSite::Wall, ProbeSite::Cell]
    );
    // the face's cell is on its right: moved into it
    assert_eq!(probes[0].sample, [0.6 + 1e-4 * 0.1, 0.35]);
    assert_eq!(probes[1].sample, [0.65, 0.3]);
}

#[test]
fn a_history_interval_of_too_many_rows_is_refused() {
    let mut s = scene(TANK, "wall_forces = true");
    s.output.history_interval_s = Some(1e-7);
    let e = plan(&s).unwrap_err().to_string();
    assert!(e.contains("output.history_interval_s") && e.contains("100,000"), "{e}");
}

#[test]
fn the_headers_are_the_isph_ones() {
    assert_eq!(pressure_header(2), ["t_s", "p_0_pa", "p_1_pa"]);
    let s = scene(&format!("{TANK}{PLATE}"), "");
    let h = force_header(&s);
    assert_eq!(h.len(), 1 + 4 * 4);
    assert_eq!(
        &h[..5],
        [
            "t_s",
            "wall0_seg0_pressure_fx_n_m",
            "wall0_seg0_pressure_fy_n_m",
            "wall0_seg0_viscous_fx_n_m",
            "wall0_seg0_viscous_fy_n_m"
        ]
    );
    assert_eq!(h[16], "wall1_seg0_viscous_fy_n_m");
}

/// The head and two rows of interFoam 1912's `probes` file for three probes (run here).
const PROBES_1912: &str = "# Probe 0 (0.1 0 0.005)\n# Probe 1 (0.1 0.005 0.005)\n# Probe 2 (0.1 0.15 0.005)\n\
#         Probe               0               1               2\n#          Time\n\
          0.003       930.92989       930.92989      -1.4218525\n\
          0.006        930.9578        930.9578      -1.4224249\n";

/// The head and two rows of interFoam 1912's `force.dat` (run here).
const FORCES_1912: &str = "# Force         \n# CofR          : (0.00000000e+00 0.00000000e+00 0.00000000e+00)\n#\n\
# Time          \t(total_x total_y total_z)\t(pressure_x pressure_y pressure_z)\t(viscous_x viscous_y viscous_z)\n\
0.003           \t(4.39750053e-11 -1.96391194e+00 0.00000000e+00)\t(0.00000000e+00 -1.96391194e+00 0.00000000e+00)\t(4.39750053e-11 6.09566795e-12 0.00000000e+00)\n\
0.006           \t(7.20576934e-11 -1.96393741e+00 0.00000000e+00)\t(1.00000000e-03 -1.96393741e+00 0.00000000e+00)\t(7.20576934e-11 -1.49734143e-12 0.00000000e+00)\n";

#[test]
fn reads_the_1912_probe_file() {
    let rows = parse_probes(PROBES_1912, 3).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1], (0.006, vec![930.9578, 930.9578, -1.4224249]));
    // a probe OpenFOAM found in no cell leaves a column out
    let e = parse_probes(PROBES_1912, 4).unwrap_err();
    assert!(e.contains("line 6") && e.contains("4 probes expected"), "{e}");
}

#[test]
fn reads_the_1912_force_file_by_its_column_names() {
    let rows = parse_forces(FORCES_1912).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0], (0.003, [0.0, -1.96391194, 4.39750053e-11, 6.09566795e-12]));
    assert_eq!(rows[1].1[0], 1e-3);
    assert!(parse_forces("0.1 (1 2 3)\n").unwrap_err().contains("header"));
    let short = FORCES_1912.replace("(viscous_x viscous_y viscous_z)", "");
    assert!(parse_forces(&short).unwrap_err().contains("viscous_x"));
}

#[test]
fn rows_are_gauge_per_metre_and_in_the_scene_order() {
    let s = scene(
        &format!("{TANK}{PLATE}"),
        "wall_forces = true\npressure_probes_m = [[0.3, 0.3], [0.0, 0.1], [0.1, 0.15], [1.0, 0.3]]",
    );
    let p = plan(&s).unwrap().unwrap();
    let case = std::env::temp_dir().join(format!("ofc_loads_{}", std::process::id()));
    let put = |rel: String, text: &str| {
        let f = case.join("postProcessing").join(rel);
        std::fs::create_dir_all(f.parent().unwrap()).unwrap();
        std::fs::write(f, text).unwrap();
    };
    let probes = "# Probe 0\n#  Probe 0 1 2 3\n#  Time\n0.002 10 30 20 40\n0.004 11 31 21 41\n";
    put(format!("{PROBES}/0/p"), probes);
    // every step: the history rows are each history time's step averaged with the one before
    put(
        format!("{PROBES_STEPS}/0/p"),
        "# Probe 0\n#  Probe 0 1 2 3\n#  Time\n0.001 0 0 0 0\n0.002 10 30 20 40\n0.003 20 20 20 20\n0.004 11 31 21 41\n",
    );
    let rows = pressure_rows(&p, &case).unwrap();
    let g = 1.2 * 9.81 * 0.6; // the atmosphere's p is -rho_air g y_top
    let expected = [
        [0.002, 5.0 + g, 15.0 + g, 10.0 + g, 20.0 + g],
        [0.004, 15.5 + g, 25.5 + g, 20.5 + g, 30.5 + g],
    ];
    for (row, want) in rows.iter().zip(expected) {
        assert!(row.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{rows:?}");
    }
    // a history time with no step in the every-step file is refused
    put(
        format!("{PROBES_STEPS}/0/p"),
        "# Probe 0\n#  Time\n0.001 0 0 0 0\n0.002 10 30 20 40\n",
    );
    assert!(pressure_rows(&p, &case)
        .unwrap_err()
        .to_string()
        .contains("no time step at the history time 0.004"));
    for seg in p.patches() {
        put(format!("{}/0/force.dat", forces_name(&seg.name())), FORCES_1912);
        put(format!("{}/0/force.dat", forces_steps_name(&seg.name())), FORCES_1912);
    }
    let rows = force_rows(&p, &case).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1].len(), 1 + 4 * 4);
    // N over the 0.1 m thickness: N/m; the second row the mean of the two steps, the first the
    // first step alone
    assert!((rows[1][1 + 4 * 3] - 0.5e-2).abs() < 1e-15, "{rows:?}");
    assert!((rows[1][2] - -19.63924675).abs() < 1e-9 && (rows[0][2] - -19.6391194).abs() < 1e-9);
    // a segment whose times differ from the others' is refused
    for name in [forces_name("wall1_seg0"), forces_steps_name("wall1_seg0")] {
        put(
            format!("{name}/0/force.dat"),
            &FORCES_1912.replace("0.006  ", "0.007  "),
        );
    }
    assert!(force_rows(&p, &case).unwrap_err().to_string().contains("times"));
    std::fs::remove_dir_all(&case).ok();
}

#[test]
fn a_restarted_run_continues_its_files_from_the_restart_time() {
    // after a start phase (vof.start_max_dt_s) interFoam restarts at 0.004 and its function
    // objects start new files under postProcessing/<name>/0.004, repeating the restart time
    let s = scene(&format!("{TANK}{PLATE}"), "pressure_probes_m = [[0.3, 0.3]]");
    let p = plan(&s).unwrap().unwrap();
    let case = std::env::temp_dir().join(format!("ofc_restart_{}", std::process::id()));
    let put = |rel: String, text: &str| {
        let f = case.join("postProcessing").join(rel);
        std::fs::create_dir_all(f.parent().unwrap()).unwrap();
        std::fs::write(f, text).unwrap();
    };
    let head = "# Probe 0 (0.3 0.3 0)\n#  Probe 0\n#  Time\n";
    put(format!("{PROBES}/0/p"), &format!("{head}0.002 10\n0.004 20\n"));
    put(format!("{PROBES}/0.004/p"), &format!("{head}0.004 20\n0.006 30\n"));
    put(
        format!("{PROBES_STEPS}/0/p"),
        &format!("{head}0.001 0\n0.002 10\n0.003 10\n0.004 20\n"),
    );
    put(
        format!("{PROBES_STEPS}/0.004/p"),
        &format!("{head}0.004 20\n0.005 20\n0.006 30\n"),
    );
    let rows = pressure_rows(&p, &case).unwrap();
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.002, 0.004, 0.006]);
    // 0.006: the mean of its step and 0.005's, both from the restart's file
    assert!((rows[2][1] - rows[1][1] - 10.0).abs() < 1e-12, "{rows:?}");
    std::fs::remove_dir_all(&case).ok();
}

#[test]
fn the_boundary_check_finds_missing_and_leftover_faces() {
    let s = lobovsky();
    let p = LoadPlan::new(&s, &Layout::from_scene(&s, 0.005).unwrap(), 1.0)
        .unwrap()
        .unwrap();
    let patch =
        |name: &str, n: usize| format!("\n    {name}\n    {{\n        type wall;\n        nFaces {n};\n    }}\n");
    let good = format!(
        "{}{}{}",
        patch("wall0_seg0", 120),
        patch("wall0_seg1", 322),
        patch("wall0_seg2", 120)
    );
    assert_eq!(check_boundary(&p, &good), Ok(()));
    let bad = good.replace("nFaces 322", "nFaces 321");
    assert!(check_boundary(&p, &bad)
        .unwrap_err()
        .contains("wall0_seg1 has 321 faces"));
    let left = format!("{}{good}", patch("walls", 2));
    assert!(check_boundary(&p, &left).unwrap_err().contains("2 wall faces"));
}
