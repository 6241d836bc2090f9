//! Sweeps: determinism, sharding, failure recording.

use std::path::Path;

use hmauv_scenarios::{Sweep, rows_csv, run_indices, shard_range, summarize};

fn sweep(runs: usize) -> Sweep {
    let text = format!(
        "[sweep]\nname = \"t\"\nscenario = \"step_yaw.toml\"\nruns = {runs}\nseed = 9\n\n[uncertainty]\nadded_mass_rel = 0.2\ndamping_rel = 0.2\ncg_offset_m = 0.01\nthrust_limit_rel = 0.3\ncurrent_speed_m_s = [0.0, 0.3]\ncurrent_direction_rad = [0.0, 6.28]\n"
    );
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    Sweep::from_toml_str(&text, "test-sweep.toml", &dir).unwrap()
}

/// The shards' CSVs (header only in shard 0) concatenate to exactly the
/// bytes of the unsharded sweep, for several shard counts, including more
/// shards than runs.
#[test]
fn regress_shards_concatenate_to_whole_sweep() {
    let s = sweep(7);
    let thr = s.spec().sweep.claim_threshold;
    let whole = rows_csv(
        &run_indices(&s, 0..7, &|| ()).unwrap(),
        &s.columns(),
        &hmauv_scenarios::Judge::claim(thr),
        true,
    );
    for n in [2, 3, 7, 9] {
        let mut cat = Vec::new();
        for i in 0..n {
            let r = shard_range(7, i, n);
            cat.extend(rows_csv(
                &run_indices(&s, r, &|| ()).unwrap(),
                &s.columns(),
                &hmauv_scenarios::Judge::claim(thr),
                i == 0,
            ));
        }
        assert!(cat == whole, "{n} shards differ from the whole sweep");
    }
    // Covering and disjoint.
    let covered: Vec<usize> = (0..3).flat_map(|i| shard_range(7, i, 3)).collect();
    assert_eq!(covered, (0..7).collect::<Vec<_>>());
}

/// Impossible plants are recorded with their reason and the sweep goes on.
#[test]
fn val_failures_are_recorded_not_fatal() {
    let mut s = sweep(4);
    s.scenario_mut().spec.simulation.max_speed = 0.3; // the yaw step exceeds this
    let rows = run_indices(&s, 0..4, &|| ()).unwrap();
    let summary = summarize("t", &rows, &hmauv_scenarios::Judge::claim(0.05));
    assert_eq!(summary.runs, 4);
    assert_eq!(summary.failures.len(), 4);
    // Failures count as fails: 0 of 4, Wilson [0, z²/(4 + z²)].
    assert_eq!(summary.passes, 0);
    let z2 = hmauv_scenarios::Z95.powi(2);
    let [lo, hi] = summary.pass_rate_ci95.unwrap();
    assert_eq!(lo.to_bits(), 0.0f64.to_bits());
    approx::assert_relative_eq!(hi, z2 / (4.0 + z2), max_relative = 1e-12);
    assert!(
        summary.failures[0].1.contains("max_speed"),
        "{:?}",
        summary.failures[0]
    );
    let csv = String::from_utf8(rows_csv(
        &rows,
        &s.columns(),
        &hmauv_scenarios::Judge::claim(0.05),
        true,
    ))
    .unwrap();
    assert_eq!(csv.lines().count(), 5);
    assert!(csv.lines().nth(1).unwrap().contains(",failed,"));
}

/// Bad sweep files name the field.
#[test]
fn val_bad_sweep_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let cases = [
        ("runs = 0", "sweep.runs"),
        (
            "runs = 3\n[uncertainty]\nadded_mass_rel = -0.1",
            "uncertainty.added_mass_rel",
        ),
        (
            "runs = 3\n[uncertainty]\ncurrent_speed_m_s = [0.3, 0.1]",
            "uncertainty.current_speed_m_s",
        ),
        ("runs = 3\nbogus = 1", "bogus"),
        ("runs = 100000000000", "sweep.runs"),
        (
            "runs = 3\n[uncertainty]\ncg_offset_m = 0.01\ncb_offset_m = 0.005\ncg_cb_stability = \"top_heavy\"",
            "uncertainty.cg_cb_stability",
        ),
    ];
    for (body, needle) in cases {
        let text = format!("[sweep]\nname = \"t\"\nscenario = \"step_yaw.toml\"\n{body}\n");
        let e = Sweep::from_toml_str(&text, "s.toml", &dir)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("s.toml") && e.contains(needle),
            "{needle}: {e}"
        );
    }
}

/// A sweep whose base scenario is too long to run is refused when it is
/// loaded, naming the scenario's field, instead of running "forever".
#[test]
fn val_sweep_of_an_absurd_scenario_is_refused() {
    let dir = std::env::temp_dir().join(format!("hmauv-sweep-absurd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/step_yaw.toml");
    let text = std::fs::read_to_string(&src).unwrap().replace(
        "../vehicles/",
        &format!("{}/", src.parent().unwrap().join("../vehicles").display()),
    );
    let long = text.replacen("duration_s = 20.0", "duration_s = 1e9", 1);
    assert_ne!(long, text, "step_yaw.toml sets duration_s = 20.0");
    std::fs::write(dir.join("long.toml"), long).unwrap();
    let sweep = "[sweep]\nname = \"t\"\nscenario = \"long.toml\"\nruns = 3\n";
    let e = Sweep::from_toml_str(sweep, "s.toml", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("long.toml") && e.contains("scenario.duration_s"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
