//! Hardening: every loader fed arbitrary TOML text and arbitrary numbers
//! returns a value or a clear error, and never panics; a NaN injected into
//! the wrench mid-run is caught at that step with the time named.

use hmauv_alloc::Layout;
use hmauv_control::GainsFile;
use hmauv_model::VehicleParams;
use hmauv_scenarios::OpenLoopSpec;
use hmauv_scenarios::Scenario;
use hmauv_scenarios::Sweep;
use hmauv_scenarios::{ControllerBox, RunError, Setup, run};
use proptest::prelude::*;

use hmauv_testkit::paths::workspace_root as root;

/// Feeds `text` to every loader; each must return (Ok or Err), not panic,
/// and an error must name its source.
fn all_loaders(text: &str) {
    let dir = root().join("scenarios");
    if let Err(e) = VehicleParams::from_toml_str(text, "f.toml") {
        assert!(e.to_string().starts_with("f.toml"), "{e}");
    }
    if let Err(e) = Scenario::from_toml_str(text, "f.toml", &dir) {
        let s = e.to_string();
        assert!(s.contains(".toml"), "{s}");
    }
    let _ = Sweep::from_toml_str(text, "f.toml", &dir);
    let _ = Layout::from_toml_str(text, "f.toml");
    let _ = GainsFile::from_toml_str(text, "f.toml");
}

/// The real files with one number replaced by an arbitrary value
/// (NaN, ±inf, 0, negatives, huge), at every numeric position.
fn mutate_numbers(text: &str, pick: usize, value: f64) -> String {
    let mut count = 0;
    let mut out = String::new();
    for line in text.lines() {
        let mut l = line.to_owned();
        if let Some((k, v)) = line.split_once('=') {
            let v = v.trim();
            if v.parse::<f64>().is_ok() {
                if count == pick {
                    l = format!("{k}= {}", toml_float(value));
                }
                count += 1;
            }
        }
        out.push_str(&l);
        out.push('\n');
    }
    out
}

fn toml_float(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v:?}")
    }
}

fn numbers() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1.0),
        Just(1e300),
        -1e6..1e6_f64,
    ]
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(512))]

    /// Arbitrary text (mostly not TOML) never panics a loader.
    #[test]
    fn prop_arbitrary_text_never_panics(text in "\\PC{0,200}") {
        all_loaders(&text);
    }

    /// TOML-shaped text with random keys and values never panics a loader.
    #[test]
    fn prop_toml_shaped_text_never_panics(
        sections in prop::collection::vec(("[a-z_]{1,12}", prop::collection::vec(("[a-z_]{1,12}", numbers()), 0..5)), 0..5)
    ) {
        let mut text = String::new();
        for (name, kvs) in &sections {
            text.push_str(&format!("[{name}]\n"));
            for (k, v) in kvs {
                text.push_str(&format!("{k} = {}\n", toml_float(*v)));
            }
        }
        all_loaders(&text);
    }

    /// Real vehicle and scenario files with one number replaced: the loaders
    /// either accept the value or name the field; building and (briefly)
    /// running never panics.
    #[test]
    fn prop_mutated_real_files_never_panic(pick in 0usize..60, value in numbers()) {
        let vehicle = std::fs::read_to_string(root().join("vehicles/hm_auv.toml")).unwrap();
        let v = mutate_numbers(&vehicle, pick, value);
        match VehicleParams::from_toml_str(&v, "v.toml") {
            Ok(p) => { let _ = Layout::from_vehicle(&p, "v.toml"); }
            Err(e) => prop_assert!(e.to_string().starts_with("v.toml: "), "{e}"),
        }
        let scenario = std::fs::read_to_string(root().join("scenarios/spiral.toml")).unwrap();
        let s = mutate_numbers(&scenario, pick % 12, value);
        if let Ok(mut sc) = Scenario::from_toml_str(&s, "s.toml", &root().join("scenarios")) {
            let d = sc.spec.scenario.duration_s.min(0.2);
            sc.spec.scenario.set_duration(d);
            if let Ok(setup) = Setup::from_scenario(&sc) {
                let _ = run(&setup, None);
            }
        }
    }
}

/// A NaN in the wrench at t = 0.5 s is caught at that control step, with
/// the time and the component named, before it reaches the state.
#[test]
fn val_nan_wrench_mid_run_is_caught() {
    let sc = Scenario::load(&root().join("scenarios/open_loop_model_check.toml")).unwrap();
    let mut setup = Setup::from_scenario(&sc).unwrap();
    let mut ol = match setup.autopilot().controller() {
        ControllerBox::OpenLoop(ol) => ol.clone(),
        _ => unreachable!(),
    };
    ol.schedule.push(hmauv_scenarios::WrenchSegment {
        start_s: 0.5,
        tau: [1.0, 0.0, f64::NAN, 0.0, 0.0, 0.0],
    });
    *setup.controller_mut() = ControllerBox::OpenLoop(OpenLoopSpec {
        schedule: ol.schedule,
    });
    match run(&setup, None) {
        Err(RunError::NonFiniteWrench { t_s, index, .. }) => {
            approx::assert_relative_eq!(t_s, 0.5, epsilon = 1e-12);
            assert_eq!(index, 2);
        }
        other => panic!("expected NonFiniteWrench, got {other:?}"),
    }
}

/// The NMPC's sizes are refused before its solver is built: a horizon of
/// 1e6 s once grew the prediction workspace until the OOM killer ended the
/// process (24 GB, no message), and `substeps = 100000000` aborted on a
/// 352 GB allocation. Each is now one line naming the field and the limit
/// that raises it; raising `controller.max_prediction_steps` admits a
/// longer horizon. Mutation: dropping the prediction-step check makes the
/// first case load (and the test fail on `unwrap_err`).
#[test]
fn val_nmpc_sizes_are_capped_before_allocation() {
    let dir = root().join("scenarios");
    let text = std::fs::read_to_string(dir.join("spiral_nmpc.toml")).unwrap();
    let with = |key: &str, value: &str| {
        let replaced: Vec<String> = text
            .lines()
            .map(|l| {
                if l.starts_with(&format!("{key} = ")) {
                    format!("{key} = {value}")
                } else {
                    l.to_owned()
                }
            })
            .collect();
        let mut t = replaced.join("\n");
        if !text.lines().any(|l| l.starts_with(&format!("{key} = "))) {
            t = t.replace(
                "[controller]\n",
                &format!("[controller]\n{key} = {value}\n"),
            );
        }
        t
    };
    for (key, value, words) in [
        ("horizon_s", "1e6", "controller.horizon_s: 1000000 s"),
        ("substeps", "100000000", "1000000000 prediction steps"),
    ] {
        let e = Scenario::from_toml_str(&with(key, value), "n.toml", &dir)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(words) && e.contains("controller.max_prediction_steps = 100000"),
            "{e}"
        );
    }
    let e = Scenario::from_toml_str(&with("lbfgs_memory", "1000000000"), "n.toml", &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller.lbfgs_memory: must be between 1 and 1000"),
        "{e}"
    );
    // 1e4 s is 200000 steps: refused by default, admitted by a raised limit.
    assert!(Scenario::from_toml_str(&with("horizon_s", "10000.0"), "n.toml", &dir).is_err());
    let longer = with("horizon_s", "10000.0").replace(
        "[controller]\n",
        "[controller]\nmax_prediction_steps = 300000\n",
    );
    Scenario::from_toml_str(&longer, "n.toml", &dir).expect("a raised limit admits it");
}
