//! Sweep fixtures: an uncertainty with every spread drawn, a fresh folder
//! for a test's sweep files, a sweep file written from its parts, and the
//! check that shards merge to the unsharded run.

use std::path::{Path, PathBuf};

use hmauv_scenarios::merge_to_dir;
use hmauv_scenarios::{Stability, SweepOptions, Uncertainty, run_to_dir};

/// Every spread non-zero and distinct, so that every draw of the stream is
/// visible and each parameter is a random variable with its own stated law.
pub fn every_spread() -> Uncertainty {
    Uncertainty {
        added_mass_rel: 0.1,
        damping_rel: 0.2,
        cg_offset_m: 0.005,
        cb_offset_m: 0.007,
        cg_cb_stability: Stability::Any,
        thrust_time_constant_rel: 0.15,
        tilt_rate_rel: 0.3,
        thrust_limit_rel: 0.25,
        current_speed_m_s: [0.1, 0.4],
        current_direction_rad: [0.0, std::f64::consts::TAU],
        mass_rel: 0.12,
        inertia_rel: 0.22,
        payload_mass_kg: [0.5, 2.0],
        payload_offset_m: 0.08,
        sensor_noise_scale: [0.5, 3.0],
        sensor_bias_scale: [0.25, 2.0],
    }
}

/// How the tests run a sweep: shard `shard` (or all of it), without a
/// progress bar, not resuming.
pub fn quietly(shard: Option<(usize, usize)>) -> SweepOptions {
    SweepOptions {
        shard,
        progress: false,
        resume: false,
        ..Default::default()
    }
}

/// The files of a folder, by name, with their bytes.
pub fn contents(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// An empty folder `hmauv-<tag>-<process id>` under the temp folder (any
/// earlier one of that name removed), so that parallel test processes do
/// not share files.
pub fn fresh_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hmauv-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// Writes the sweep file `dir/<name>.toml`: `runs` runs of `scenario` from
/// `seed` with the `[uncertainty]` lines `uncertainty` (each ending in a
/// newline); returns its path.
pub fn write_sweep_file(
    dir: &Path,
    name: &str,
    scenario: &Path,
    runs: usize,
    seed: u64,
    uncertainty: &str,
) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    let text = format!(
        "[sweep]\nname = \"{name}\"\nscenario = \"{}\"\nruns = {runs}\nseed = {seed}\n\n[uncertainty]\n{uncertainty}",
        scenario.display()
    );
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    path
}

/// Runs the sweep file `path` in `shards` shards (into `root/shard-<i>`),
/// merges them into `root/merged` and asserts that the merged `runs.csv`
/// is byte for byte the unsharded one in `whole`.
pub fn assert_shards_merge_to_whole(path: &Path, whole: &Path, root: &Path, shards: usize) {
    let dirs: Vec<PathBuf> = (0..shards)
        .map(|i| {
            let dir = root.join(format!("shard-{i}"));
            run_to_dir(path, &dir, &quietly(Some((i, shards))))
                .unwrap_or_else(|e| panic!("shard {i} of {shards}: {e}"));
            dir
        })
        .collect();
    let merged = root.join("merged");
    merge_to_dir(&dirs, &merged, false).unwrap_or_else(|e| panic!("merge: {e}"));
    let read = |dir: &Path| {
        let csv = dir.join("runs.csv");
        std::fs::read(&csv).unwrap_or_else(|e| panic!("{}: {e}", csv.display()))
    };
    assert!(
        read(&merged) == read(whole),
        "merged CSV differs from the unsharded one"
    );
}
