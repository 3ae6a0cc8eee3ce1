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
        // the runs two at a time (compare::jobs); the serial path is --jobs 1's plain loop
        jobs: 2,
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
    // water: two front figures, PNG and SVG (4). Mud (quick: to 0.5 s): front, density error and
    // the surface against VOF, PNG and SVG (6), velocity vectors, pressure and turbulence
    // parameter at 0.2 and 0.4 s (6 PNG). Each gate: surface overlay and density error, PNG and
    // SVG (4), and the three particle panels at 0.12 and 0.19 s (6 PNG). The landslide (quick:
    // to 0.5 s): slide front and thickness, gauges and surfaces, PNG and SVG (6), and snapshots
    // at 0, 0.25 and 0.5 s (3 PNG). Wall loads (issue 22): the mud's two probes, each gate's
    // plate force and the Lobovsky dam break's four sensors, PNG and SVG (4 + 2 x 2 + 8).
    assert_eq!(r.figures.len(), 4 + (6 + 6) + 2 * (4 + 6) + (6 + 3) + (4 + 2 * 2 + 8));
    assert_eq!(r.profile_differences.len(), 4, "two gates at two times");
    for d in &r.profile_differences {
        assert!(d.rms_m.is_finite() && d.points > 100, "{d:?}");
    }
    assert!(r.vof_sources.iter().all(|(_, s)| *s == "committed"));
    // the error table: one row per scene, reference, quantity and time
    let table = std::fs::read_to_string(out.join("errors.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + r.errors.len());
    let count = |scene: &str, quantity: &str| {
        r.errors
            .iter()
            .filter(|e| e.scene == scene && e.quantity == quantity)
            .count()
    };
    for gate in ["gate_submerged", "gate_regular"] {
        for q in [
            "surface_rms",
            "surface_max",
            "isoline_mean_distance",
            "isoline_hausdorff",
        ] {
            assert_eq!(count(gate, q), 2, "{gate} {q}: one row per profile time");
        }
    }
    // quick mode runs the mud to 0.5 s: fronts at 0.1-0.5 s against VOF, and the Ritter bound
    // at the four times before 0.48 s
    assert_eq!(count("dambreak_mud", "front_error_of_travel"), 5);
    assert_eq!(count("dambreak_mud", "bound_minus_front"), 4);
    // the landslide against its VOF reference: front and thickness over the history, four
    // gauges, the surfaces at 0, 0.25 and 0.5 s
    for q in [
        "slide_front_rms",
        "slide_front_max",
        "slide_thickness_rms",
        "gauge_x0.5m_surface_rms",
    ] {
        assert_eq!(count("landslide", q), 1, "landslide {q}");
    }
    assert_eq!(count("landslide", "surface_rms"), 3);
    assert!(r.errors.iter().all(|e| e.value.is_finite()), "every error is a number");
    // every row's quantity is one a stated bound can name, in its unit
    for e in &r.errors {
        assert_eq!(compare::quantity::reported_unit(&e.quantity), Some(e.unit), "{e:?}");
    }
    // the stated bounds on these rows: in the report and bounds.csv; a quick run reaches the
    // gates' times but not the mud's 0.6 s, which is reported as not computed, never passed
    use compare::reproduce::bounds::Verdict;
    assert!(report.contains("## Stated bounds") && report.contains("do not apply to it"));
    let csv = std::fs::read_to_string(out.join("bounds.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + r.bounds.len());
    let at = |scene: &'static str, t: f64| r.bounds.iter().filter(move |b| b.scene == scene && b.t == t);
    assert!(at("gate_regular", 0.19).all(|b| b.verdict != Verdict::NotComputed && b.value.is_finite()));
    assert!(at("dambreak_mud", 0.6).all(|b| b.verdict == Verdict::NotComputed));
    assert!(at("dambreak_mud", 0.6).count() >= 4);
    let mut keys: Vec<_> = r
        .errors
        .iter()
        .map(|e| (&e.scene, &e.reference, &e.quantity, e.t.to_bits()))
        .collect();
    keys.sort();
    let n = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), n, "no row twice");
    assert!(report.contains("Mud dam break"), "report has the mud dam break");
    let csv = std::fs::read_to_string(out.join("front_errors.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + r.front_errors.len());
    // no half-written file is left behind
    for entry in std::fs::read_dir(out.join("figures")).unwrap() {
        let n = entry.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.contains("partial"), "{n}");
    }
}
