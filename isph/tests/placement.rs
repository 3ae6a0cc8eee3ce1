//! What the initial particles represent of a scene's geometry (issue 18 item 1): the gate
//! opening, the tailwater depth and the reservoir volume of the submerged gate, measured from
//! the placed particles at four spacings that do not divide the scene's lengths.
//!
//! - opening: from the bed's face to the plate's lower face, each a half layer spacing in
//!   front of its first wall row (the face the wall's particles stand for, Adami et al. 2012);
//! - tailwater depth: the tailwater's particles times dx^2 (the area each holds at rest: the
//!   kernel density is a number density), over its length;
//! - reservoir volume: the reservoir's particles times dx^2.
//!
//! Bounds, the issue's: 0.1 dx for a length, 1 % for a volume. Under `placement = "lattice"`
//! the same measures are off by up to half a spacing, which the test checks too, so that it
//! cannot pass on the old placement.

use isph::boundary::Walls;
use isph::placement::Placement;
use isph::Scene;
use std::path::Path;

const OPENING_M: f64 = 0.031;
const TAILWATER_M: f64 = 0.027;
const RESERVOIR_M2: f64 = 0.15 * 0.15;

struct Represented {
    opening_m: f64,
    tailwater_m: f64,
    reservoir_m2: f64,
}

fn represented(dx: f64, placement: Placement) -> Represented {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut scene = Scene::from_file(&root.join("data/scenes/gate_submerged.toml")).unwrap();
    scene.numerics.dx_m = dx;
    scene.numerics.placement = placement;
    scene.validate().unwrap();
    let walls = Walls::new(&scene.walls, dx, scene.h());
    let p = scene.initial_particles(&walls);
    let (fluid, wall) = p.pos.split_at(p.n_fluid);
    // the plate's particles: inside its 6 mm about x = 0.153 m, above the bed
    let plate: Vec<f64> = wall
        .iter()
        .filter(|q| (q.x - 0.153).abs() < 0.003 && q.y > 0.0)
        .map(|q| q.y)
        .collect();
    let mut rows: Vec<f64> = plate.clone();
    rows.sort_by(|a, b| a.total_cmp(b));
    rows.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let plate_face = rows[0] - 0.5 * (rows[1] - rows[0]);
    // the bed's particles under the tailwater
    let bed_top = wall
        .iter()
        .filter(|q| q.x > 0.3 && q.x < 0.6 && q.y < 0.0)
        .map(|q| q.y)
        .fold(f64::NEG_INFINITY, f64::max);
    let bed_face = bed_top + 0.5 * dx;
    let area = |f: &dyn Fn(&nalgebra::Vector2<f64>) -> bool| fluid.iter().filter(|q| f(q)).count() as f64 * dx * dx;
    Represented {
        opening_m: plate_face - bed_face,
        tailwater_m: area(&|q| q.x > 0.156) / (0.7 - 0.156),
        reservoir_m2: area(&|q| q.x < 0.15),
    }
}

#[test]
fn conforming_placement_keeps_the_gates_opening_tailwater_and_reservoir_at_any_spacing() {
    let mut lattice_worst = 0.0f64;
    // none of these divides 31, 27 or 150 mm
    for dx in [0.0059, 0.0041, 0.0029, 0.0021] {
        let r = represented(dx, Placement::Conforming);
        eprintln!(
            "conforming dx {:.1} mm: opening {:.3} mm, tailwater {:.3} mm, reservoir {:.4} % off",
            dx * 1e3,
            r.opening_m * 1e3,
            r.tailwater_m * 1e3,
            100.0 * (r.reservoir_m2 / RESERVOIR_M2 - 1.0)
        );
        assert!(
            (r.opening_m - OPENING_M).abs() <= 0.1 * dx,
            "dx {dx}: opening {}",
            r.opening_m
        );
        assert!(
            (r.tailwater_m - TAILWATER_M).abs() <= 0.1 * dx,
            "dx {dx}: tailwater {}",
            r.tailwater_m
        );
        assert!(
            (r.reservoir_m2 / RESERVOIR_M2 - 1.0).abs() <= 0.01,
            "dx {dx}: reservoir {}",
            r.reservoir_m2
        );
        let l = represented(dx, Placement::Lattice);
        eprintln!(
            "lattice    dx {:.1} mm: opening {:.3} mm, tailwater {:.3} mm, reservoir {:.4} % off",
            dx * 1e3,
            l.opening_m * 1e3,
            l.tailwater_m * 1e3,
            100.0 * (l.reservoir_m2 / RESERVOIR_M2 - 1.0)
        );
        lattice_worst = lattice_worst
            .max((l.opening_m - OPENING_M).abs() / dx)
            .max((l.tailwater_m - TAILWATER_M).abs() / dx);
    }
    // the square lattice rounds these lengths by up to dx/2
    assert!(
        lattice_worst > 0.1,
        "the lattice placement came within 0.1 dx too: {lattice_worst}"
    );
}
