//! Fuzzing the scene and checkpoint readers (issues 7 and 20): scenes mutated at random from a
//! seed corpus (every shipped scene, `data/scenes/**` including `multiphase/`, and
//! `tests/fuzz_corpus/`) and checkpoints mutated from ones written by small runs must never
//! panic. Each scene mutant is parsed and validated; one that passes is built into a
//! `Simulation` and, if small, stepped once. Each checkpoint mutant is read and, if its scene is
//! small, restored and stepped once. Errors are fine, panics are not (proptest reports one with
//! the shrunken mutant, and keeps it in `tests/fuzz_scene.proptest-regressions` so that it is
//! replayed first ever after).
//!
//! The random seed is printed at the start; it is fixed (`FIXED_SEED`) when CI=true, so a CI run
//! is reproducible, and FUZZ_SEED=N sets it. The default run makes 300 scene mutants and 100
//! checkpoint mutants (about 15 s). A longer fuzz:
//!   PROPTEST_CASES=20000 cargo test --release -p isph --test fuzz_scene

use isph::checkpoint::Checkpoint;
use isph::{Scene, Simulation};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The seed of a CI run (any fixed number: the point is that a CI failure replays).
const FIXED_SEED: u64 = 20_261_217;

/// FUZZ_SEED if set, else `FIXED_SEED` in CI, else one from the clock; printed, for replay.
fn rng_seed() -> u64 {
    static SEED: OnceLock<u64> = OnceLock::new();
    *SEED.get_or_init(|| {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        let seed = std::env::var("FUZZ_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| {
                if ci {
                    FIXED_SEED
                } else {
                    std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map_or(FIXED_SEED, |d| d.as_nanos() as u64)
                }
            });
        eprintln!("fuzz seed {seed} (replay: FUZZ_SEED={seed} cargo test --release -p isph --test fuzz_scene)");
        seed
    })
}

fn seeds() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = Vec::new();
    for d in [
        "../data/scenes",
        "../data/scenes/multiphase",
        "../data/scenes/stability",
        "tests/fuzz_corpus",
    ] {
        let mut files: Vec<_> = std::fs::read_dir(root.join(d))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        v.extend(files.iter().map(|f| std::fs::read_to_string(f).unwrap()));
    }
    assert!(v.len() >= 10, "seed corpus too small: {}", v.len());
    v
}

/// Values that break numeric code: zero, signs, the ends of f64 and i64, NaN, infinities, and
/// values of the wrong type.
const EXTREMES: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1",
    "2",
    "0.5",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "1e30",
    "-1e-30",
    "18446744073709551616",
    "-9223372036854775808",
    "\"x\"",
    "[]",
    "{}",
    "true",
    "[0.0]",
    "[[0.0, 0.0]]",
    "1e-7",
];

/// One mutation of a seed.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the k-th number of the text with an extreme value.
    Number {
        k: usize,
        value: usize,
    },
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    /// Cut the text after this many characters.
    Truncate(usize),
    /// Insert a string at a character position.
    Insert(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..EXTREMES.len()).prop_map(|(k, value)| Mutation::Number { k, value }),
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => (any::<usize>(), "[ -~\n\t\u{0}-\u{7f}\u{e9}]{0,12}").prop_map(|(k, s)| Mutation::Insert(k, s)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len().max(1);
    match m {
        Mutation::Number { k, value } => {
            // spans of the numbers in the text
            let bytes = text.as_bytes();
            let mut spans = Vec::new();
            let mut i = 0;
            while i < bytes.len() {
                if bytes[i].is_ascii_digit() {
                    let s = i;
                    while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || b".-+".contains(&bytes[i])) {
                        i += 1;
                    }
                    spans.push((s, i));
                } else {
                    i += 1;
                }
            }
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[k % spans.len()];
            format!("{}{}{}", &text[..a], EXTREMES[*value], &text[b..])
        }
        Mutation::DeleteLine(k) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.remove(k % n);
            }
            l.join("\n")
        }
        Mutation::DuplicateLine(k) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.insert(k % n, lines[k % n]);
            }
            l.join("\n")
        }
        Mutation::SwapLines(a, b) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.swap(a % n, b % n);
            }
            l.join("\n")
        }
        Mutation::Truncate(k) => text.chars().take(k % (text.chars().count() + 1)).collect(),
        Mutation::Insert(k, s) => {
            let chars: Vec<char> = text.chars().collect();
            let at = k % (chars.len() + 1);
            chars[..at]
                .iter()
                .chain(s.chars().collect::<Vec<_>>().iter())
                .chain(chars[at..].iter())
                .collect()
        }
    }
}

/// What a user's input goes through: parse, validate, build, and one step if small.
fn exercise(text: &str) {
    let scene = match Scene::from_toml_str(text) {
        Ok(s) => s,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    // building a large scene is slow but not wrong; the fuzz keeps to ones built in milliseconds
    if scene.estimated_particles().0 > 3e4 {
        return;
    }
    let t_end = scene.numerics.t_end_s;
    if let Ok(mut sim) = Simulation::new(scene) {
        let _ = sim.step(t_end);
    }
}

fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Checkpoint files written by two small runs (one phase, and two phases, whose walls carry
/// their own rest density): the seeds of the checkpoint fuzz, as (text, directory).
fn checkpoint_seeds() -> &'static [String] {
    static SEEDS: OnceLock<Vec<String>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes");
        let out = std::env::temp_dir().join(format!("isph_fuzz_checkpoints_{}", std::process::id()));
        let mut seeds = Vec::new();
        for (file, dx) in [
            ("hydrostatic.toml", 0.05),
            ("multiphase/two_layer_hydrostatic.toml", 0.025),
        ] {
            let scene = Scene::from_file(&root.join(file)).unwrap();
            let opts = isph::run::RunOptions {
                dx_m: Some(dx),
                t_end_s: Some(0.02),
                quiet: true,
            };
            let mut scene = isph::run::apply_overrides(scene, &opts).unwrap();
            scene.output.checkpoint_interval_s = Some(0.01);
            scene.output.vtu = false;
            scene.output.surface = false;
            let dir = out.join(file.replace('/', "_"));
            isph::run::run_with(scene, &dir, true).unwrap();
            let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("checkpoints"))
                .unwrap()
                .map(|e| e.unwrap().path())
                .collect();
            files.sort();
            seeds.extend(files.iter().map(|f| std::fs::read_to_string(f).unwrap()));
        }
        let _ = std::fs::remove_dir_all(&out);
        assert!(seeds.len() >= 2, "no checkpoint seeds written");
        seeds
    })
}

/// What a checkpoint given to `isph run --resume` goes through: read (format, parse, scene),
/// restore (lengths, finite values) and, if small, one step.
fn exercise_checkpoint(text: &str, case: u64) {
    let path = std::env::temp_dir().join(format!("isph_fuzz_{}_{case}.json", std::process::id()));
    std::fs::write(&path, text).unwrap();
    if let Ok(c) = Checkpoint::read(&path) {
        if c.scene.estimated_particles().0 <= 3e4 {
            if let Ok(mut sim) = c.restore(&path) {
                let t_end = sim.scene.numerics.t_end_s;
                let _ = sim.step(t_end);
            }
        }
    }
    let _ = std::fs::remove_file(&path);
}

fn config(default_cases: u32) -> Config {
    Config {
        cases: cases(default_cases),
        rng_seed: RngSeed::Fixed(rng_seed()),
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(100))]

    #[test]
    fn no_checkpoint_makes_the_reader_or_the_solver_panic(
        seed in any::<usize>(),
        case in any::<u64>(),
        mutations in proptest::collection::vec(mutation(), 1..4),
    ) {
        let seeds = checkpoint_seeds();
        let mut text = seeds[seed % seeds.len()].clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        exercise_checkpoint(&text, case);
    }
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn no_scene_makes_the_reader_or_the_solver_panic(
        seed in any::<usize>(),
        mutations in proptest::collection::vec(mutation(), 1..4),
    ) {
        let seeds = seeds();
        let mut text = seeds[seed % seeds.len()].clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        exercise(&text);
    }
}

#[test]
fn every_checkpoint_seed_resumes() {
    for (k, s) in checkpoint_seeds().iter().enumerate() {
        let path = std::env::temp_dir().join(format!("isph_fuzz_seed_{}_{k}.json", std::process::id()));
        std::fs::write(&path, s).unwrap();
        let c = Checkpoint::read(&path).unwrap();
        c.restore(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
    }
}

#[test]
fn every_seed_is_a_valid_scene() {
    for s in seeds() {
        Scene::from_toml_str(&s).unwrap_or_else(|e| panic!("seed does not parse: {e}\n{s}"));
    }
}
