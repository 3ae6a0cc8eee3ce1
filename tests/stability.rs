//! The stability suite (issue 7) at the quick resolution: every case of data/scenes/stability/
//! meets every criterion (docs/stability.md has the full-resolution table and what each case
//! teaches). The criteria and their tolerances are stated and justified in compare::stability.

use e2e::{data, scratch};

#[test]
fn every_stability_case_meets_its_criteria() {
    let opts = compare::stability::Options {
        out: scratch("stability"),
        data: data(),
        quick: true,
        quiet: true,
    };
    let r = compare::stability::run(&opts).expect("the suite runs");
    let failed: Vec<String> = r
        .rows
        .iter()
        .filter(|x| !x.pass)
        .map(|x| format!("{}: {} ({})", x.case, x.criterion, x.measured))
        .collect();
    assert!(failed.is_empty(), "failed criteria:\n{}", failed.join("\n"));
    // every case is there: 10 scenes (issue 7's eight, issue 20's impact fall-back and issue 22's
    // wall function through an impact) plus the refused double step
    let cases: std::collections::BTreeSet<&str> = r.rows.iter().map(|x| x.case.as_str()).collect();
    assert_eq!(cases.len(), 11, "{cases:?}");
    assert!(r
        .rows
        .iter()
        .any(|x| x.case == "adaptive_twice" && x.measured.starts_with("refused")));
    assert!(r.table.exists());
}
