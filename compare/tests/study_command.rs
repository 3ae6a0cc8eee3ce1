//! `compare sensitivity` and the study options `--jobs`, `--plan`, `--gather` (issue 21) as a
//! user runs them: the command line, its exit codes and files. Here rather than in tests/
//! because only this crate's tests get the `compare` binary (`CARGO_BIN_EXE_compare`).
//!
//! Coarse and short (the mud dam break at 12-15 mm spacing to 0.2 s, about 1 s a run; the arrest
//! scene at 15 mm until it stops, about 10 s a run): these
//! check the harness, not the physics; docs/validation.md has the study at the scene's spacing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud.toml")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("compare-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn compare(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_compare")).args(args).output().unwrap()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

const COARSE: [&str; 5] = ["--dx", "0.012", "--t-end", "0.2", "--quiet"];

/// `compare sensitivity <mud> --vary ... <extra> --out <out>` at the coarse spacing.
fn sensitivity(vary: &[&str], out: &Path, extra: &[&str]) -> Output {
    let s = scene();
    let mut args = vec!["sensitivity", path(&s)];
    for v in vary {
        args.extend(["--vary", v]);
    }
    args.extend(COARSE);
    args.extend(extra);
    args.extend(["--out", path(out)]);
    compare(&args)
}

const TWO: [&str; 2] = [
    "fluid.rheology.yield_stress_pa=0.8,1.25",
    "fluid.rheology.index=0.9,1.1",
];

#[test]
fn bad_input_exits_2_naming_the_path_and_runs_nothing() {
    let root = scratch("bad");
    let cases: [(&[&str], &str, &[&str]); 8] = [
        (
            &["fluid.rheology.yeld_stress_pa=0.8"],
            "fluid.rheology.yeld_stress_pa",
            &["unknown field path", "yield_stress_pa"],
        ),
        (
            &["fluid.rheology.model=0.8"],
            "fluid.rheology.model",
            &["a string", "not a number"],
        ),
        (&["fluid.rheology=0.8"], "fluid.rheology", &["a table", "not a number"]),
        (
            &["fluid.density_kg_m3=0"],
            "fluid.density_kg_m3",
            &["finite number > 0"],
        ),
        (
            &["fluid.density_kg_m3=-1.2"],
            "fluid.density_kg_m3",
            &["finite number > 0"],
        ),
        (
            &["fluid.density_kg_m3=inf"],
            "fluid.density_kg_m3",
            &["finite number > 0"],
        ),
        // 0.5 x 5 = 2.5 is outside the index's [0.05, 2]
        (
            &["fluid.rheology.index=5"],
            "fluid.rheology.index",
            &["2.5", "[0.05, 2]"],
        ),
        // a valid first parameter does not run before the second is refused
        (
            &["fluid.rheology.yield_stress_pa=0.8", "fluid.rheology.index=1.1,4.5"],
            "fluid.rheology.index",
            &["2.25", "[0.05, 2]"],
        ),
    ];
    for (k, (vary, field, says)) in cases.iter().enumerate() {
        let out = root.join(format!("case{k}"));
        let o = sensitivity(vary, &out, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{vary:?}: {err}");
        assert!(err.contains(field), "{vary:?}: the error does not name {field}: {err}");
        for s in *says {
            assert!(err.contains(s), "{vary:?}: the error does not say `{s}`: {err}");
        }
        assert!(!out.exists(), "{vary:?}: {} was made", out.display());
    }
}

/// The rows of a sensitivity.csv, split at commas.
fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn a_coarse_study_has_finite_elasticities_and_jobs_and_gather_give_the_same_bytes() {
    let root = scratch("run");
    let (serial, parallel, gathered) = (root.join("j1"), root.join("j2"), root.join("gathered"));
    let o = sensitivity(&TWO, &serial, &["--jobs", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(serial.join("sensitivity.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("parameter,factor,quantity,t_s,value,elasticity")
    );
    let rows = rows(&csv);
    // 2 parameters x (front + surface shift) x 3 factors at the one output time (the end, 0.2 s)
    assert_eq!(rows.len(), 12, "{csv}");
    for p in ["fluid.rheology.yield_stress_pa", "fluid.rheology.index"] {
        let base = rows
            .iter()
            .find(|r| r[0] == p && r[1] == "1.0" && r[2] == "front_m")
            .unwrap_or_else(|| panic!("no base front row of {p}: {csv}"));
        assert_eq!(base[3], "0.2");
        let e: f64 = base[5].parse().unwrap_or(f64::NAN);
        assert!(e.is_finite(), "{p}: elasticity `{}`", base[5]);
        let front: f64 = base[4].parse().unwrap();
        assert!(front > 0.5 && front < 1.0, "{p}: front {front} m at 0.2 s");
    }
    assert!(serial.join("sensitivity.md").is_file() && serial.join("tornado.png").is_file());
    // --jobs 2: the same bytes
    let o = sensitivity(&TWO, &parallel, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again = std::fs::read_to_string(parallel.join("sensitivity.csv")).unwrap();
    assert!(again == csv, "--jobs 2 differs from --jobs 1:\n{csv}\n---\n{again}");
    // --gather on the serial run's directories, into another directory: the same bytes, nothing run
    let o = sensitivity(&TWO, &gathered, &["--gather", path(&serial)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = std::fs::read_to_string(gathered.join("sensitivity.csv")).unwrap();
    assert!(back == csv, "--gather differs from the run:\n{csv}\n---\n{back}");
    assert!(!gathered.join("isph").exists(), "--gather ran something");
    // --gather of runs made at another spacing: refused, exit 2
    let s = scene();
    let mut other = vec!["sensitivity", path(&s), "--vary", TWO[0], "--vary", TWO[1]];
    other.extend(["--dx", "0.015", "--t-end", "0.2", "--quiet", "--gather", path(&serial)]);
    let other_out = root.join("other");
    other.extend(["--out", path(&other_out)]);
    let o = compare(&other);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("dx = 0.012 m") && err.contains("0.015"), "{err}");
    // --gather where a run is missing: exit 2, naming its directory
    std::fs::remove_file(serial.join("isph/fluid.rheology.index_x1.1/summary.json")).unwrap();
    let o = sensitivity(&TWO, &root.join("missing"), &["--gather", path(&serial)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("fluid.rheology.index_x1.1"), "{err}");
}

#[test]
fn a_plan_has_one_line_per_run_with_its_scene_and_runs_nothing() {
    let root = scratch("plan");
    let (out, file) = (root.join("study"), root.join("jobs.txt"));
    let o = sensitivity(&TWO, &out, &["--plan", path(&file)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = std::fs::read_to_string(&file).unwrap();
    let lines: Vec<&str> = plan.lines().collect();
    assert_eq!(lines.len(), 5, "base + 4 variants:\n{plan}");
    assert!(!out.join("isph").exists(), "the plan ran something");
    for l in &lines {
        assert!(l.contains(" run ") && l.contains("--out"), "{l}");
        // the scene file the line names exists and is a valid scene at the study's spacing
        let scene = l.split('\'').nth(3).unwrap_or_else(|| panic!("no quoted scene in {l}"));
        let s = isph::Scene::from_file(Path::new(scene)).unwrap();
        assert_eq!((s.numerics.dx_m, s.numerics.t_end_s), (0.012, 0.2), "{l}");
    }
    let low = out.join("scenes/fluid.rheology.yield_stress_pa_x0.8.toml");
    match isph::Scene::from_file(&low).unwrap().fluid.rheology {
        isph::scene::Rheology::HerschelBulkley { yield_stress_pa, .. } => assert_eq!(yield_stress_pa, 20.0),
        other => panic!("{other:?}"),
    }
}

/// errors.csv without its wall_s column (a measured time, different in every run).
fn without_wall(csv: &str) -> String {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let k = header.iter().position(|c| *c == "wall_s").expect("a wall_s column");
    csv.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(k);
            f.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn converge_with_two_jobs_plan_and_gather_gives_the_serial_tables() {
    let root = scratch("converge");
    let s = scene();
    let study = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "converge",
            path(&s),
            "--dx",
            "0.015,0.012",
            "--t-end",
            "0.2",
            "--vof",
            "committed",
            "--quiet",
            "--out",
            path(out),
        ];
        args.extend(extra);
        compare(&args)
    };
    let (serial, parallel) = (root.join("j1"), root.join("j2"));
    for (out, jobs) in [(&serial, "1"), (&parallel, "2")] {
        let o = study(out, &["--jobs", jobs]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let errors = |d: &Path| std::fs::read_to_string(d.join("errors.csv")).unwrap();
    assert!(
        errors(&serial).lines().count() > 1,
        "no error rows: {}",
        errors(&serial)
    );
    assert_eq!(without_wall(&errors(&serial)), without_wall(&errors(&parallel)));
    for f in ["orders.csv", "slopes.csv"] {
        let (a, b) = (
            std::fs::read(serial.join(f)).unwrap(),
            std::fs::read(parallel.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs between --jobs 1 and 2");
    }
    // the plan: a line per ISPH level, nothing run
    let (planned, file) = (root.join("planned"), root.join("jobs.txt"));
    let o = study(&planned, &["--plan", path(&file)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&file).unwrap().lines().count(), 2);
    assert!(!planned.join("isph").exists() && !planned.join("errors.csv").exists());
    // gathered from the serial run's directories: its tables
    let gathered = root.join("gathered");
    let o = study(&gathered, &["--gather", path(&serial)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(errors(&serial), errors(&gathered));
}

#[test]
fn with_output_arrest_the_runout_has_rows_and_a_negative_elasticity_to_the_yield_stress() {
    // the arrest scene at 15 mm (about 230 particles) until the mud stops (2.2 s measured), one
    // factor: the elasticity one-sided against the base on both rows (measured -0.56)
    let out = scratch("arrest").join("study");
    let s = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes/dambreak_mud_arrest.toml");
    let o = compare(&[
        "sensitivity",
        path(&s),
        "--vary",
        "fluid.rheology.yield_stress_pa=1.25",
        "--dx",
        "0.015",
        "--jobs",
        "2",
        "--quiet",
        "--out",
        path(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).unwrap();
    let runout: Vec<Vec<String>> = rows(&csv).into_iter().filter(|r| r[2] == "runout_m").collect();
    assert_eq!(runout.len(), 2, "{csv}");
    let num = |r: &Vec<String>, k: usize| r[k].parse::<f64>().unwrap_or(f64::NAN);
    let (base, stiffer) = (&runout[0], &runout[1]);
    assert_eq!((base[1].as_str(), stiffer[1].as_str()), ("1.0", "1.25"));
    for r in &runout {
        assert!(num(r, 3) > 0.5, "an arrest time: {r:?}");
        assert!(num(r, 4) > 1.0 && num(r, 4) < 2.0, "a runout inside the flume: {r:?}");
    }
    assert!(
        num(stiffer, 4) < num(base, 4),
        "a 25 % higher yield stress must stop sooner: {runout:?}"
    );
    let e = num(base, 5);
    assert!(e < 0.0 && e == num(stiffer, 5), "{runout:?}");
}
