//! The independent runs of a study (`--jobs`, `--plan`, `--gather`): run here N at a time, or
//! written out as a job list for GNU parallel or a SLURM array, or read back from the finished
//! run directories.
//!
//! `--jobs N` runs N runs at once, each inside its own rayon pool of max(1, T / N) threads, T
//! being the threads rayon would use (all cores, or `RAYON_NUM_THREADS`). The solver gives the
//! same bits on any thread count, and the results come back in the order of the runs whatever
//! order they finish in, so every table a study writes is byte-identical to a serial study's
//! (only the wall times and the `threads` of each summary.json differ). No scheduler of ours:
//! `std::thread::scope` workers take the next run from a shared counter.

use crate::CompareError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What a study does with its runs.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Mode {
    /// Runs them (N at a time with `--jobs N`) and builds the report.
    #[default]
    Run,
    /// Writes the job list to this file (and the scene files it needs), runs nothing.
    Plan(PathBuf),
    /// Builds the report from the run directories under this directory, runs nothing.
    Gather(PathBuf),
}

/// The threads each of `jobs` concurrent runs gets: max(1, available / jobs).
pub fn threads_per_job(jobs: usize) -> usize {
    (rayon::current_num_threads() / jobs.max(1)).max(1)
}

/// `f(0)`, ..., `f(n - 1)`, `jobs` at a time, each in a rayon pool of [`threads_per_job`]
/// threads; the results in the order of k. With one job, in the calling thread and its pool
/// (a serial study as before).
pub fn run_all<T, F>(n: usize, jobs: usize, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync,
{
    if jobs <= 1 || n <= 1 {
        return (0..n).map(&f).collect();
    }
    let threads = threads_per_job(jobs);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(n) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= n {
                    break;
                }
                let r = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
                    Ok(pool) => pool.install(|| f(k)),
                    // no pool (out of threads): the run still runs, in the global pool
                    Err(_) => f(k),
                };
                results.lock().expect("a run panicked")[k] = Some(r);
            });
        }
    });
    results
        .into_inner()
        .expect("a run panicked")
        .into_iter()
        .map(|r| r.expect("every run ran"))
        .collect()
}

/// A path as a job line gives it: absolute (a SLURM job may start in another directory), in
/// single quotes for the shell.
pub fn shell_path(p: &Path) -> String {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    format!("'{}'", abs.display().to_string().replace('\'', r"'\''"))
}

/// The `isph` command of a job line: the `isph` next to the running `compare` if there is one
/// (a cargo build puts both in target/release), else `isph` on PATH.
pub fn isph_command() -> String {
    let sibling = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(|d| d.join("isph")))
        .filter(|p| p.is_file());
    sibling.map_or_else(|| "isph".to_string(), |p| shell_path(&p))
}

/// The `openfoam_cases` command of a job line, found as [`isph_command`].
pub fn openfoam_cases_command() -> String {
    let sibling = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(|d| d.join("openfoam_cases")))
        .filter(|p| p.is_file());
    sibling.map_or_else(|| "openfoam_cases".to_string(), |p| shell_path(&p))
}

/// Writes `scene` as a scene file at `path` (TOML, read back and checked: the file must give
/// the same scene).
pub fn write_scene(scene: &isph::Scene, path: &Path) -> Result<(), CompareError> {
    let text = toml::to_string(scene).map_err(|e| CompareError::Read {
        path: path.display().to_string(),
        message: format!("cannot write the scene as TOML: {e}"),
    })?;
    let back = isph::Scene::from_toml_str(&text)?;
    let same = serde_json::to_string(&back).ok() == serde_json::to_string(scene).ok();
    if !same {
        return Err(CompareError::Read {
            path: path.display().to_string(),
            message: "the scene written as TOML does not read back the same".into(),
        });
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| CompareError::Read {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok(isph::output::write_atomic(path, text.as_bytes())?)
}

/// Writes the job list `lines` to `file`, one command a line.
pub fn write_plan(file: &Path, lines: &[String]) -> Result<(), CompareError> {
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| CompareError::Read {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(isph::output::write_atomic(file, text.as_bytes())?)
}

/// The summary.json of a finished isph run in `dir`, or an error saying which run is missing
/// or did not complete (for `--gather`).
pub fn finished_summary(dir: &Path) -> Result<serde_json::Value, CompareError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CompareError::BadInput(format!(
            "--gather: no finished run in {} ({}: {e}); run the plan's line for it first",
            dir.display(),
            path.display()
        ))
    })?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| CompareError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    match v["status"].as_str() {
        Some("completed") => Ok(v),
        other => Err(CompareError::BadInput(format!(
            "--gather: the run in {} has status {:?}, not completed",
            dir.display(),
            other.unwrap_or("(none)")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_run_order_whatever_order_they_finish() {
        // the early runs sleep longest, so they finish last
        let got = run_all(6, 3, |k| {
            std::thread::sleep(std::time::Duration::from_millis(30 * (6 - k as u64)));
            (k, rayon::current_num_threads())
        });
        assert_eq!(got.iter().map(|g| g.0).collect::<Vec<_>>(), [0, 1, 2, 3, 4, 5]);
        assert!(got.iter().all(|g| g.1 == threads_per_job(3)), "{got:?}");
        assert_eq!(run_all(0, 4, |k| k), Vec::<usize>::new());
        assert_eq!(run_all(3, 1, |k| k * 2), [0, 2, 4]);
    }

    #[test]
    fn a_shipped_scene_written_as_toml_reads_back_the_same() {
        for name in ["dambreak_mud", "dambreak_mud_arrest", "gate_regular"] {
            let s = crate::testdata::scene(name);
            let path = std::env::temp_dir().join(format!("jobs-scene-{name}-{}.toml", std::process::id()));
            write_scene(&s, &path).unwrap();
            let back = isph::Scene::from_file(&path).unwrap();
            assert_eq!(
                serde_json::to_string(&back).unwrap(),
                serde_json::to_string(&s).unwrap()
            );
            let _ = std::fs::remove_file(&path);
        }
    }
}
