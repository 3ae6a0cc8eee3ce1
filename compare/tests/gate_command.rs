//! `compare gate` as a user's CI runs it: on a result directory already run (gate_regular at
//! the gate's coarse spacing, about 5 s), its table, `gate.md`, `gate.xml` and exit code; the
//! same result with its 0.19 s surface raised by 10 mm (a known breach: the RMS against the
//! reference becomes at least 10 mm - 3.0 mm measured > 4.5 mm); and bad input refused with
//! exit code 2 and a message naming the field.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("compare-gate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn gate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_compare"))
        .arg("gate")
        .args(args)
        .output()
        .unwrap()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The tags of `xml` nest and close (declaration skipped, self-closing tags allowed): a
/// well-formed element structure.
fn assert_balanced(xml: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').expect("a tag ends") + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') {
            continue;
        }
        assert!(!tag.contains('<'), "'<' inside a tag: {tag}");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name.trim()), "unbalanced </{name}>");
        } else if !tag.ends_with('/') {
            stack.push(tag.split_whitespace().next().unwrap().to_string());
        }
    }
    assert!(stack.is_empty(), "unclosed: {stack:?}");
    assert!(!rest.contains('>'), "stray '>'");
}

/// Raises every point of a surface file by `dy_m`.
fn raise(file: &Path, dy_m: f64) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        match f[1].parse::<f64>() {
            Ok(y) if i > 0 => out.push_str(&format!("{},{},{}\n", f[0], y + dy_m, f[2])),
            _ => out.push_str(&format!("{line}\n")),
        }
    }
    std::fs::write(file, out).unwrap();
}

#[test]
fn the_command_checks_a_result_directory() {
    let results = scratch("results");
    let scene = isph::Scene::from_file(&data().join("scenes/gate_regular.toml")).unwrap();
    isph::run::run_with(compare::ci_gate::coarse(scene).unwrap(), &results, true).unwrap();
    let out = scratch("out");
    let o = gate(&["--results", path(&results), "--out", path(&out)]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    eprintln!("{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "the solver passes");
    // gate_regular's limits: surface_rms and surface_overlap at 0.12 and 0.19 s, and three
    // whole-run counts
    let md = std::fs::read_to_string(out.join("gate.md")).unwrap();
    assert!(stdout.contains(&md), "the table is printed");
    assert!(md.contains("7 of 7 checks passed."), "{md}");
    assert!(
        md.contains("| gate_regular | surface_rms | 0.19 s | whole tank |"),
        "{md}"
    );
    assert!(
        md.contains("| gate_regular | poisson_not_converged | whole run | whole tank | 0 | <= 0 |"),
        "{md}"
    );
    assert_eq!(md.lines().filter(|l| l.ends_with("| pass |")).count(), 7);
    // beside the limits, not gated: the result against the reference's own uncertainty (its
    // three VOF levels), per region at the gated times
    assert!(
        md.contains("## gate_regular: against the reference's own uncertainty (informative, not gated)"),
        "{md}"
    );
    for t in ["0.12", "0.19"] {
        for region in ["reservoir", "jump", "downstream"] {
            assert!(md.contains(&format!("| {t} | {region} |")), "{t} s {region}: {md}");
        }
    }
    let xml = std::fs::read_to_string(out.join("gate.xml")).unwrap();
    assert_balanced(&xml);
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
    assert_eq!(xml.matches("<testcase ").count(), 7);
    assert_eq!(xml.matches("<failure ").count(), 0);
    assert!(xml.contains("tests=\"7\" failures=\"0\""), "{xml}");

    // the same result, its surface at 0.19 s 10 mm too high
    let raised = scratch("raised");
    std::fs::create_dir_all(raised.join("surface")).unwrap();
    std::fs::copy(results.join("summary.json"), raised.join("summary.json")).unwrap();
    for t in ["t_0.1200.csv", "t_0.1900.csv"] {
        std::fs::copy(results.join("surface").join(t), raised.join("surface").join(t)).unwrap();
    }
    raise(&raised.join("surface/t_0.1900.csv"), 0.010);
    let o = gate(&["--results", path(&raised), "--out", path(&out)]);
    assert_eq!(o.status.code(), Some(1), "a breach exits 1");
    let md = std::fs::read_to_string(out.join("gate.md")).unwrap();
    assert!(md.contains("6 of 7 checks passed; FAILED"), "{md}");
    let failed: Vec<&str> = md.lines().filter(|l| l.ends_with("| FAIL |")).collect();
    assert_eq!(failed.len(), 1, "{md}");
    assert!(failed[0].starts_with("| gate_regular | surface_rms | 0.19 s |"), "{md}");
    let xml = std::fs::read_to_string(out.join("gate.xml")).unwrap();
    assert_balanced(&xml);
    assert_eq!(xml.matches("<testcase ").count(), 7);
    assert_eq!(xml.matches("<failure ").count(), 1);
    assert!(xml.contains("tests=\"7\" failures=\"1\""), "{xml}");
    let case = xml.find("name=\"surface_rms at 0.19 s, whole tank\"").unwrap();
    assert!(xml[case..].find("<failure ").unwrap() < xml[case..].find("</testcase>").unwrap());
}

#[test]
fn bad_input_exits_2_naming_it() {
    let dir = scratch("bad");
    let shipped = std::fs::read_to_string(data().join("gate_limits.toml")).unwrap();
    let bad = dir.join("limits.toml");
    std::fs::write(&bad, shipped.replacen("limit = 0.003\n", "limit = -0.003\n", 1)).unwrap();
    let out = dir.join("out");
    let o = gate(&["--limits", path(&bad), "--out", path(&out)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("limit[2]") && stderr.contains("\"gate_regular\""),
        "{stderr}"
    );
    assert!(
        stderr.contains(".limit: -0.003") && stderr.contains("a finite number >= 0"),
        "{stderr}"
    );
    assert!(!out.join("gate.md").exists(), "nothing is run or written");

    std::fs::write(&bad, shipped.replacen("why = ", "because = ", 1)).unwrap();
    let o = gate(&["--limits", path(&bad), "--out", path(&out)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("because"), "{stderr}");

    let o = gate(&["--references", path(&dir), "--out", path(&out)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no reference for scene gate_submerged"), "{stderr}");

    let o = gate(&["--results", path(&dir), "--out", path(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("summary.json"));
}
