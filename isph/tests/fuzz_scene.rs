//! Fuzzing the scene reader (issue 7): scenes mutated at random from a seed corpus (every shipped
//! scene, `data/scenes/**`, and `tests/fuzz_corpus/`) must never panic. Each mutant is parsed and
//! validated; one that passes is built into a `Simulation` and, if small, stepped once. Errors
//! are fine, panics are not (proptest reports one with the shrunken mutant, and keeps it in
//! `tests/fuzz_scene.proptest-regressions` so that it is replayed first ever after).
//!
//! The default run makes 300 mutants (about 10 s). A longer fuzz:
//!   PROPTEST_CASES=20000 cargo test --release -p isph --test fuzz_scene

use isph::{Scene, Simulation};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};
use std::path::Path;

fn seeds() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = Vec::new();
    for d in ["../data/scenes", "../data/scenes/stability", "tests/fuzz_corpus"] {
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

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300)
}

proptest! {
    #![proptest_config(Config {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        ..Config::default()
    })]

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
fn every_seed_is_a_valid_scene() {
    for s in seeds() {
        Scene::from_toml_str(&s).unwrap_or_else(|e| panic!("seed does not parse: {e}\n{s}"));
    }
}
