//! The main job runs end to end and writes every file its report refers to.

use e2e::scratch;

#[test]
fn quick_reproduce_writes_report_figures_and_tables() {
    let out = scratch("reproduce");
    let r = compare::reproduce::reproduce(&compare::reproduce::Options {
        out: out.clone(),
        data: None,
        quick: true,
        quiet: true,
        // the committed references: this test checks the harness, not OpenFOAM
        vof: compare::vof::VofMode::Committed,
        np: 1,
    })
    .unwrap();
    let report = std::fs::read_to_string(&r.report).unwrap();
    assert!(report.contains("Koshizuka"), "report names the cases");
    for f in &r.figures {
        let len = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{} is missing or empty", f.display());
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        if name.ends_with(".png") {
            assert!(report.contains(&name), "report shows {name}");
        }
    }
    // water: two front figures, each as PNG and SVG; mud: front and density error (PNG and
    // SVG) and three particle panels (PNG); each gate: surface overlay and density error (PNG
    // and SVG)
    assert_eq!(r.figures.len(), 4 + 4 + 3 + 2 * 4);
    assert_eq!(r.profile_differences.len(), 4, "two gates at two times");
    for d in &r.profile_differences {
        assert!(d.rms_m.is_finite() && d.points > 100, "{d:?}");
    }
    assert!(r.vof_sources.iter().all(|(_, s)| *s == "committed"));
    assert!(report.contains("Mud dam break"), "report has the mud dam break");
    let csv = std::fs::read_to_string(out.join("front_errors.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + r.front_errors.len());
    // no half-written file is left behind
    for entry in std::fs::read_dir(out.join("figures")).unwrap() {
        let n = entry.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.contains("partial"), "{n}");
    }
}
