//! The report's ISPH runs, made before any comparison, `--jobs` at a time (`crate::jobs`: each
//! run in its own pool of max(1, cores / N) threads, the results in the order of the scenes),
//! into `<out>/runs/<scene name>/`. The sections then read their run's summary; the tank at rest
//! is checked on its final state as it ends.

use super::{hydrostatic_check, load_scene, say, HydrostaticCheck, Options};
use crate::CompareError;
use isph::run::{run_with, Summary};
use std::path::Path;

/// The tank at rest's depth [m] (data/scenes/hydrostatic.toml).
pub const HYDROSTATIC_DEPTH_M: f64 = 0.5;

/// The scene files of the report's ISPH runs, in the report's order.
pub fn scene_files() -> Vec<&'static str> {
    let mut files = vec!["hydrostatic.toml"];
    files.extend(crate::cases::water_front_cases().iter().map(|c| c.scene));
    files.extend([
        "dambreak_mud.toml",
        "gate_submerged.toml",
        "gate_regular.toml",
        "multiphase/landslide.toml",
        "dambreak_water_lobovsky.toml",
    ]);
    files
}

/// The finished runs, by scene file.
pub struct Ran {
    runs: Vec<(&'static str, Summary)>,
    pub hydrostatic: HydrostaticCheck,
}

impl Ran {
    /// The summary of the run of `file` (one of [`scene_files`]).
    pub fn summary(&self, file: &str) -> Summary {
        self.runs
            .iter()
            .find(|r| r.0 == file)
            .map(|r| r.1.clone())
            .unwrap_or_else(|| panic!("{file} is not one of the report's runs"))
    }
}

/// Runs every scene of the report, `opts.jobs` at a time.
pub fn run_all(opts: &Options, data: &Path) -> Result<Ran, CompareError> {
    let files = scene_files();
    let scenes = files
        .iter()
        .map(|f| load_scene(data, f, opts.quick))
        .collect::<Result<Vec<_>, _>>()?;
    let quiet = opts.quiet || opts.jobs > 1;
    let results = crate::jobs::run_all(files.len(), opts.jobs, |k| {
        say(opts, &format!("running {}", files[k]));
        let dir = opts.out.join("runs").join(&scenes[k].name);
        run_with(scenes[k].clone(), &dir, quiet).map(|(s, sim)| {
            let check = (k == 0).then(|| hydrostatic_check(&sim, HYDROSTATIC_DEPTH_M));
            (s, check)
        })
    });
    let mut runs = Vec::new();
    let mut hydrostatic = None;
    for (file, r) in files.into_iter().zip(results) {
        let (s, check) = r?;
        hydrostatic = hydrostatic.or(check);
        runs.push((file, s));
    }
    Ok(Ran {
        runs,
        hydrostatic: hydrostatic.expect("the first run is the tank at rest"),
    })
}
