//! Water dam breaks against Koshizuka & Oka (1996), Martin & Moyce (1952) and the SPH consensus
//! (issue 2), at coarse spacing so the test stays fast.

use compare::cases::{water_front_cases, KO_CONSENSUS};
use compare::data::Dataset;
use compare::front::{compare_points, read_front};
use e2e::{assert_sane, data, run_scene};

fn experiment(file: &str) -> Vec<(f64, f64)> {
    Dataset::read(&data().join("experiments").join(file))
        .unwrap()
        .rows
        .iter()
        .map(|r| (r[0], r[1]))
        .collect()
}

#[test]
fn koshizuka_oka_front_matches_experiment_and_sph_consensus() {
    // dx = L/30 (1,800 particles) to T = 2.57
    let (s, sim, out) = run_scene("dambreak_water_ko.toml", Some(1.0 / 30.0), Some(0.57));
    assert_sane(&s, &sim, 0.0, 4.0, 0.0);
    let case = &water_front_cases()[0];
    let z = case.nondim(&read_front(&out).unwrap());
    // Both experiments lag inviscid SPH by 10-20 % (gate lifting, bed friction): within 20 %
    // over 1 <= T <= 2.5. Measured here: +9.7 % to +17.3 % (cfl 0.3 since issue 19; +10 % to
    // +17.5 % at the default 0.2).
    let e = compare_points("K-O", &z, &experiment("koshizuka_oka_1996_surge.csv"), (1.0, 2.5));
    assert_eq!(e.len(), 4);
    for p in &e {
        assert!(p.relative_error.abs() <= 0.20, "{p:?}");
    }
    // The consensus of PySPH and SPlisHSPlasH IISPH at ~4,000 particles: within 5 %.
    // Measured here: -3.1 %, -0.0 %, -0.6 % (cfl 0.3; -3.0 %, +0.3 %, -0.4 % at 0.2).
    let c = compare_points("consensus", &z, &KO_CONSENSUS, (0.0, 10.0));
    assert_eq!(c.len(), 3);
    for p in &c {
        assert!(p.relative_error.abs() <= 0.05, "{p:?}");
    }
}

#[test]
fn martin_moyce_front_matches_experiment() {
    // dx = a/15 (450 particles) to T = 2.6
    let (s, sim, out) = run_scene("dambreak_water_mm.toml", Some(0.05715 / 15.0), Some(0.14));
    assert_sane(&s, &sim, 0.0, 1.0, 0.0);
    let case = &water_front_cases()[1];
    let z = case.nondim(&read_front(&out).unwrap());
    // Within 20 % over 1 <= T <= 2.5 (measured +13 % and +14 %).
    let e = compare_points(
        "M-M",
        &z,
        &experiment("martin_moyce_1952_surge_n2_2_a2p25in.csv"),
        (1.0, 2.5),
    );
    assert_eq!(e.len(), 2);
    for p in &e {
        assert!(p.relative_error.abs() <= 0.20, "{p:?}");
    }
}
