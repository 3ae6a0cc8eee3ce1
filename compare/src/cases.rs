//! The validation cases the harness knows: which scene, which length scale makes it
//! dimensionless, and which references it is compared with.

use std::path::{Path, PathBuf};

/// A dam break compared by its surge front, Z = x / L against T = t sqrt(2 g / L).
#[derive(Debug, Clone)]
pub struct FrontCase {
    /// Scene file name in `data/scenes/`.
    pub scene: &'static str,
    pub title: &'static str,
    /// Length scale L [m]: the initial column width.
    pub length_m: f64,
    /// Digitised experiments: (label, file in `data/experiments/`).
    pub experiments: Vec<(&'static str, &'static str)>,
    /// Points of other SPH solvers (T, Z), with their spread in Z.
    pub consensus: Vec<(f64, f64)>,
    pub consensus_spread: f64,
    /// The window of T over which experiments are compared.
    pub window: (f64, f64),
}

/// SPH consensus for the Koshizuka & Oka geometry: PySPH IISPH and SPlisHSPlasH IISPH at about
/// 4,000 particles agree with each other within 0.05 L at these points (issue 2).
pub const KO_CONSENSUS: [(f64, f64); 3] = [(0.77, 1.36), (1.54, 2.08), (2.32, 3.08)];

/// Gravity used to make times dimensionless [m/s^2].
pub const G: f64 = 9.81;

pub fn water_front_cases() -> Vec<FrontCase> {
    vec![
        FrontCase {
            scene: "dambreak_water_ko.toml",
            title: "Dam break, Koshizuka & Oka (1996) geometry",
            length_m: 1.0,
            experiments: vec![("Koshizuka & Oka (1996)", "koshizuka_oka_1996_surge.csv")],
            consensus: KO_CONSENSUS.to_vec(),
            consensus_spread: 0.05,
            window: (1.0, 2.5),
        },
        FrontCase {
            scene: "dambreak_water_mm.toml",
            title: "Dam break, Martin & Moyce (1952), n^2 = 2",
            length_m: 0.05715,
            experiments: vec![
                (
                    "Martin & Moyce (1952), a = 2.25 in",
                    "martin_moyce_1952_surge_n2_2_a2p25in.csv",
                ),
                (
                    "Martin & Moyce (1952), a = 1.125 in",
                    "martin_moyce_1952_surge_n2_2_a1p125in.csv",
                ),
            ],
            consensus: vec![],
            consensus_spread: 0.0,
            window: (1.0, 2.5),
        },
    ]
}

impl FrontCase {
    /// Makes a front history (t [s], x [m]) dimensionless.
    pub fn nondim(&self, front: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let s = (2.0 * G / self.length_m).sqrt();
        front.iter().map(|&(t, x)| (t * s, x / self.length_m)).collect()
    }
}

/// The project's `data/` directory (next to this crate), unless overridden.
pub fn data_dir(overridden: Option<&Path>) -> PathBuf {
    overridden
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("data"))
}
