//! The `isph` command end to end: bad input, determinism across thread counts, outputs that
//! other tools read.

use std::path::{Path, PathBuf};
use std::process::Command;

fn isph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_isph"))
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("data")
        .join("scenes")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isph-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `isph run` on a scene text and returns (success, stderr).
fn run_text(name: &str, text: &str) -> (bool, String) {
    let dir = scratch(name);
    let f = dir.join("scene.toml");
    std::fs::write(&f, text).unwrap();
    let out = isph()
        .args([
            "run",
            f.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).to_string())
}

#[test]
fn bad_scenes_fail_cleanly_naming_the_field() {
    let good = std::fs::read_to_string(scenes().join("hydrostatic.toml")).unwrap();
    let cases = [
        (
            "unknown",
            good.replace("[fluid]", "[fluid]\ncolour = \"blue\""),
            "unknown field `colour`",
        ),
        (
            "missing",
            good.replace("t_end_s = 1.0\n", ""),
            "missing field `t_end_s`",
        ),
        ("range", good.replace("dx_m = 0.02", "dx_m = -0.02"), "numerics.dx_m"),
        ("type", good.replace("dx_m = 0.02", "dx_m = \"fine\""), "dx_m"),
        (
            "late_output",
            good.replace("times_s = [0.5, 1.0]", "times_s = [0.5, 2.0]"),
            "output.times_s[1]",
        ),
        (
            "no_fluid",
            good.replace(
                "x_max_m = 0.5, y_min_m = 0.0, y_max_m = 0.5",
                "x_max_m = 0.01, y_min_m = 0.0, y_max_m = 0.5",
            ),
            "x_max_m",
        ),
        (
            "fluid_in_wall",
            good.replace("x_min_m = 0.0, x_max_m = 0.5", "x_min_m = -0.2, x_max_m = -0.1"),
            "no fluid particle",
        ),
    ];
    for (name, text, expect) in cases {
        let (ok, err) = run_text(name, &text);
        assert!(!ok, "{name}: must fail");
        assert!(err.contains(expect), "{name}: stderr does not name `{expect}`:\n{err}");
        assert!(!err.contains("panicked"), "{name}: panicked:\n{err}");
    }
}

/// A short, coarse dam break (1,250 fluid particles: several work chunks per thread).
fn run_ko(threads: usize, tag: &str) -> PathBuf {
    let out = scratch(&format!("{tag}{threads}"));
    let scene = scenes().join("dambreak_water_ko.toml");
    let st = isph()
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--dx",
            "0.04",
            "--t-end",
            "0.18",
            "--threads",
            &threads.to_string(),
            "--quiet",
        ])
        .status()
        .unwrap();
    assert!(st.success());
    out
}

#[test]
fn results_are_bit_identical_on_one_and_two_threads() {
    let (a, b) = (run_ko(1, "det"), run_ko(2, "det"));
    for f in [
        "front.csv",
        "density_error.csv",
        "surface/t_0.1738.csv",
        "fields/t_0.1738.vtu",
        "fields/fields.pvd",
    ] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(!x.is_empty());
        assert!(x == y, "{f} differs between 1 and 2 threads");
    }
    // whole files only: no temporary left behind
    for d in [a.join("fields"), a.join("surface"), a.clone()] {
        for e in std::fs::read_dir(d).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().to_string();
            assert!(!n.contains("partial"), "{n}");
        }
    }
}

#[test]
fn meshio_reads_the_vtu_files() {
    let out = run_ko(2, "meshio");
    let vtu = out.join("fields").join("t_0.1738.vtu");
    let script = "import sys, meshio\nm = meshio.read(sys.argv[1])\nprint(len(m.points), sorted(m.point_data))";
    let r = Command::new("python3")
        .args(["-c", script, vtu.to_str().unwrap()])
        .output();
    let in_ci = std::env::var("CI").map(|v| v == "true").unwrap_or(false);
    match r {
        Ok(o) if o.status.success() => {
            let s = String::from_utf8_lossy(&o.stdout);
            for field in ["velocity", "pressure", "density", "free_surface"] {
                assert!(s.contains(field), "meshio sees no `{field}`: {s}");
            }
        }
        Ok(o) if in_ci => panic!("meshio failed in CI: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) if in_ci => panic!("python3 missing in CI: {e}"),
        _ => eprintln!(
            "SKIPPED meshio_reads_the_vtu_files: python3 with meshio is not installed here (pip install meshio)"
        ),
    }
}
