//! The closed loop on what the vehicle knows (`navigation.mode =
//! "estimated"`): the truth mode unchanged, the estimate fed to every
//! controller on both vehicles, the metrics kept on the truth, the
//! estimate and its σ in the log, determinism and independence of the
//! sensors' draws, the sensor factors of sweeps, and the refusals of bad
//! sensor tables.

use hmauv_nav::SensorsSpec;
use hmauv_scenarios::{
    ControllerSpec, Draw, LogRow, NavigationMode, RunResult, Scenario, Setup, Uncertainty, draw,
    run, run_draw,
};

use crate::kit::load::{scenario, setup};

/// `name` with the autopilot on the estimate, shortened to `duration_s`
/// (a whole number of control periods; transient half of it).
fn estimated(name: &str, duration_s: f64) -> Scenario {
    let mut sc = scenario(name);
    sc.spec.navigation.mode = NavigationMode::Estimated;
    sc.spec.scenario.set_duration(duration_s);
    // A fault scenario's faults come after the shortened run.
    sc.spec.faults.retain(|f| f.t_s < duration_s);
    sc.spec.scenario.transient_s = 0.5 * duration_s;
    sc.validate()
        .unwrap_or_else(|e| panic!("{name} on the estimate: {e}"));
    sc
}

fn fly(sc: &Scenario, log: Option<&mut Vec<LogRow>>) -> RunResult {
    run(&setup(sc), log).unwrap_or_else(|e| panic!("{}: {e}", sc.file))
}

/// The bundled scenario files that fly a controller.
fn controlled_scenarios() -> Vec<String> {
    let dir = hmauv_testkit::paths::scenario("");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.ends_with(".toml").then_some(name)
        })
        .filter(|n| !matches!(scenario(n).spec.controller, ControllerSpec::None))
        .collect();
    names.sort();
    names
}

/// A scenario with a `[navigation]` table in truth mode and every sensor
/// listed gives the results of the file without them, bit for bit (the
/// truth mode builds no sensors and no filter). Would catch a truth-mode
/// run that starts the navigation or reads anything of it.
#[test]
fn val_truth_mode_ignores_the_sensors() {
    let plain = scenario("spiral.toml");
    let mut listed = plain.clone();
    listed.spec.navigation.mode = NavigationMode::Truth;
    listed.spec.navigation.seed = 99;
    listed.spec.sensors = Some(SensorsSpec::all_defaults().scaled(3.0, 3.0));
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let ra = fly(&plain, Some(&mut a));
    let rb = fly(&listed, Some(&mut b));
    assert!(rb.navigation.is_none() && b.iter().all(|r| r.estimate.is_none()));
    assert_eq!(format!("{:?}", ra.metrics), format!("{:?}", rb.metrics));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.eta.0, y.eta.0);
        assert_eq!(x.tau_cmd.0, y.tau_cmd.0);
    }
}

/// The bundled estimated-state scenarios run, their log holds the
/// estimate beside the truth, the metrics are the truth's (recomputed from
/// the logged truth they agree; from the logged estimate they would not),
/// and the summary's estimation error is the log's. Would catch metrics
/// taken on the estimate, a log that writes the estimate in the truth's
/// columns, or statistics of another quantity.
#[test]
fn val_estimated_runs_measure_the_truth_and_log_the_estimate() {
    for name in ["spiral_estimated.toml", "station_keeping_estimated.toml"] {
        let sc = scenario(name);
        let mut log = Vec::new();
        let r = fly(&sc, Some(&mut log));
        let nav = r.navigation.expect("an estimated run reports its estimate");
        let mut sq = 0.0;
        let mut differs = false;
        for row in &log {
            let e = row
                .estimate
                .expect("every row of an estimated run has the estimate");
            let d: f64 = (0..3).map(|i| (e.eta.0[i] - row.eta.0[i]).powi(2)).sum();
            sq += d;
            differs |= d > 0.0;
            assert!(e.sigma.iter().all(|s| s.is_finite() && *s > 0.0), "σ > 0");
        }
        assert!(differs, "{name}: the estimate is not the truth");
        let rms = (sq / log.len() as f64).sqrt();
        // The summary's RMS is over the same control instants: equal to
        // rounding of the summation order.
        assert!(
            (rms - nav.position_error_rms_m).abs() <= 1e-12 * rms.max(1e-300),
            "{name}: log's RMS {rms} vs summary's {}",
            nav.position_error_rms_m
        );
        // The after-transient RMS of x from the logged truth is the metric.
        let t0 = r.metrics.transient_s;
        let after: Vec<&LogRow> = log.iter().filter(|row| row.t_s >= t0).collect();
        let x_rms = |f: &dyn Fn(&LogRow) -> f64| {
            (after.iter().map(|row| f(row).powi(2)).sum::<f64>() / after.len() as f64).sqrt()
        };
        let truth = x_rms(&|row| row.eta.0[0] - row.eta_d.0[0]);
        let est = x_rms(&|row| row.estimate.unwrap().eta.0[0] - row.eta_d.0[0]);
        let metric = r.metrics.after_transient[hmauv_model::Dof::X].rms;
        // The metric also counts the final state; 1 % covers one sample in
        // thousands.
        assert!(
            (truth - metric).abs() <= 0.01 * metric,
            "{name}: truth RMS {truth} vs metric {metric}"
        );
        assert!(
            (est - metric).abs() > 0.01 * metric,
            "{name}: the estimate's RMS {est} is the metric {metric}"
        );
        // The filter's own 3σ holds the position error nearly always (a
        // consistent Gaussian estimate: 99.7 %; 95 % leaves room for the
        // unmodelled: the depth latency, the IMU's rate sampled at the
        // control instants).
        assert!(
            nav.position_within_3sigma > 0.95,
            "{name}: {}",
            nav.position_within_3sigma
        );
    }
}

/// Every bundled controller flies on the estimate, on both vehicles
/// (every bundled scenario with a controller, 4 s of it). Would catch a
/// controller, observer or NMPC that cannot take the estimate (e.g. a ν
/// without angular rate, NaN before the first IMU sample).
#[test]
fn val_every_controller_flies_on_the_estimate() {
    let names = controlled_scenarios();
    let vehicles: std::collections::BTreeSet<String> = names
        .iter()
        .map(|n| scenario(n).spec.scenario.vehicle.display().to_string())
        .collect();
    assert!(
        vehicles.iter().any(|v| v.contains("hm_auv"))
            && vehicles.iter().any(|v| v.contains("bluerov2")),
        "both vehicles are among the bundled scenarios: {vehicles:?}"
    );
    for name in &names {
        let sc = estimated(name, 4.0);
        let r = fly(&sc, None);
        let nav = r.navigation.expect("estimated");
        assert!(nav.updates > 0, "{name}: the filter took no aiding update");
        assert!(
            r.metrics.translational_rms_max_m().is_finite(),
            "{name}: {:?}",
            r.metrics
        );
    }
}

/// The same file and seed give the same run, bit for bit; another seed
/// gives other sensor draws (another estimate, other metrics); the
/// estimate is not the truth. Would catch sensors drawing from a stream
/// shared across runs, or an unseeded generator.
#[test]
fn val_estimated_runs_are_deterministic_and_seeded() {
    let sc = estimated("spiral.toml", 10.0);
    let a = fly(&sc, None);
    let b = fly(&sc, None);
    // No solver in this run: the whole result is deterministic.
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let mut other = sc.clone();
    other.spec.navigation.seed += 1;
    let c = fly(&other, None);
    assert_ne!(a.navigation, c.navigation);
    assert_ne!(
        a.metrics.translational_rms_max_m().to_bits(),
        c.metrics.translational_rms_max_m().to_bits()
    );
}

/// With a noiseless IMU and a nearly noiseless USBL (0.1 mm) and nothing
/// else, the estimate follows the truth to 1 mm over 20 s of the spiral
/// (the filter then trusts its own propagation: P stays tiny, so the fixes
/// barely correct it, and the 1 mm is the propagation's own accuracy): the
/// IMU's interval means and the filter's step agree with the plant. Tried
/// by hand: the IMU's mean specific force resolved at the interval's start
/// instead of its middle gives 0.15 m; the velocity difference taken in
/// body axes instead of NED gives 6.6 m; point samples of the rate and
/// specific force instead of interval means gave 3.9 cm.
#[test]
fn val_noiseless_sensors_give_the_truth() {
    let mut sc = estimated("spiral.toml", 20.0);
    let mut sensors = SensorsSpec::all_defaults();
    sensors.imu = sensors.imu.noiseless();
    sensors.dvl = None;
    sensors.depth = None;
    sensors.heading = None;
    if let Some(u) = &mut sensors.usbl {
        *u = u.noiseless();
        u.noise_std_at_zero_range_m = 1e-4;
    }
    sc.spec.sensors = Some(sensors);
    sc.spec.navigation.initial_position_std_m = 1e-4;
    sc.spec.navigation.initial_velocity_std_m_s = 1e-5;
    sc.spec.navigation.initial_attitude_std_rad = 1e-5;
    let r = fly(&sc, None);
    let nav = r.navigation.expect("estimated");
    assert!(
        nav.position_error_max_m < 1e-3,
        "position error max {} m",
        nav.position_error_max_m
    );
    assert!(
        nav.attitude_error_max_rad < 1e-3,
        "attitude error max {} rad",
        nav.attitude_error_max_rad
    );
}

/// A sweep's estimated runs: run i's sensors differ from run j's (their
/// own streams), the same run gives the same result in any order, and a
/// sensor noise factor of 4 makes the estimate worse than a factor of 1
/// on the same plant and draws. Would catch every run reusing run 0's
/// sensors, or a factor that is not applied.
#[test]
fn val_sweep_runs_draw_their_own_sensors() {
    let nominal: Setup = setup(&estimated("spiral.toml", 10.0));
    let u = Uncertainty::default();
    let d0 = draw(&u, 7, 0, 3);
    let d1 = draw(&u, 7, 1, 3);
    let nav = |d: &Draw| run_draw(&nominal, d).expect("runs").navigation.unwrap();
    let (a, b) = (nav(&d0), nav(&d1));
    assert_ne!(a, b, "runs 0 and 1 drew the same sensors");
    assert_eq!(a, nav(&d0), "run 0 again");
    let worse = Draw {
        sensor_noise_scale: 4.0,
        ..d0
    };
    let w = nav(&worse);
    assert!(
        w.position_error_rms_m > 1.5 * a.position_error_rms_m,
        "×4 noise: {} m against {} m",
        w.position_error_rms_m,
        a.position_error_rms_m
    );
}

/// One line naming the file and the key, for each bad table: a negative
/// and a NaN noise density, a rate above the integration rate, a latency
/// that is not a whole number of steps (hmauv-nav's `validate`, reached
/// through the scenario), no position source, a P₀ that is not positive
/// (this crate's checks: each broken once by hand, the USBL check made
/// always true and the P₀ check only `finite`, and the test failed).
#[test]
fn val_bad_sensor_tables_are_refused_by_name() {
    let base =
        std::fs::read_to_string(hmauv_testkit::paths::scenario("spiral_estimated.toml")).unwrap();
    let dir = hmauv_testkit::paths::scenario("");
    let cases: [(&str, &str, &str); 6] = [
        (
            "[sensors.imu]",
            "[sensors.imu]\ngyro_noise_density_rad_s_sqrt_hz = -1.0",
            "sensors.imu.gyro_noise_density_rad_s_sqrt_hz",
        ),
        (
            "[sensors.imu]",
            "[sensors.imu]\naccel_noise_density_m_s2_sqrt_hz = nan",
            "sensors.imu.accel_noise_density_m_s2_sqrt_hz",
        ),
        (
            "[sensors.dvl]",
            "[sensors.dvl]\nrate_hz = 2000.0",
            "sensors.dvl.rate_hz",
        ),
        (
            "[sensors.depth]",
            "[sensors.depth]\nlatency_s = 0.0005",
            "sensors.depth.latency_s",
        ),
        ("[sensors.usbl]", "", "sensors.usbl"),
        (
            "seed = 1",
            "seed = 1\ninitial_position_std_m = 0.0",
            "navigation.initial_position_std_m",
        ),
    ];
    for (find, replace, key) in cases {
        let text = base.replacen(find, replace, 1);
        assert_ne!(text, base, "the case edits the file");
        let err = Scenario::from_toml_str(&text, "bad.toml", &dir)
            .expect_err(key)
            .to_string();
        assert!(
            err.contains("bad.toml") && err.contains(key) && !err.contains('\n'),
            "{key}: {err}"
        );
    }
}
