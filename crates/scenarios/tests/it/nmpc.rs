//! The NMPC in the closed loop: limits held at every control instant,
//! tracking on a short spiral (the HM-AUV's three tilting thrusters) and
//! on the 80 s spiral (the BlueROV2 Heavy's eight fixed ones),
//! determinism, the scenario schema's checks, the refusal of a limited
//! tilt range and the summary's solver fields.

use crate::kit::load::scenario;
use hmauv_scenarios::{AllocatorChoice, ControllerSpec};
use hmauv_scenarios::{LogRow, Scenario, Setup, run};
use hmauv_scenarios::{Summary, timeseries_csv};

fn short(duration_s: f64) -> Scenario {
    let mut sc = scenario("spiral_nmpc.toml");
    sc.spec.scenario.set_duration(duration_s);
    sc
}

fn logged(sc: &Scenario) -> (Vec<LogRow>, hmauv_scenarios::RunResult) {
    let setup = Setup::from_scenario(sc).expect("setup");
    let mut log = Vec::new();
    let r = run(&setup, Some(&mut log)).expect("run");
    (log, r)
}

/// Invariant: the NMPC never commands beyond a limit. The check reads the
/// commands before the actuators clip them (`summary.json`'s
/// `commands_beyond_limits`: a thrust outside [f_min, f_max], a tilt
/// command farther than ω_max·T_c from the servo's angle), not the logged
/// actuator states, which are within the limits whatever is commanded.
/// Catches a planner that scales its thrust or tilt rate beyond the box
/// (commanding 1.5 f or 1.5 ω in `Nmpc::plan` fails it), which the
/// clipped log never shows.
#[test]
fn val_nmpc_commands_within_limits_at_every_control_instant() {
    let sc = short(20.0);
    let (log, r) = logged(&sc);
    assert_eq!(r.control_steps, 2000);
    assert_eq!(
        r.commands_beyond_limits,
        hmauv_alloc::CommandLimitCounts::default(),
        "commands beyond a limit"
    );
    // From rest the spiral asks for more than the thrusters give: the
    // limits are reached, so the check above is not vacuous.
    let max_thrust = log
        .iter()
        .flat_map(|row| row.actuators.thrust_n.iter().map(|f| f.abs()))
        .fold(0.0, f64::max);
    assert!(max_thrust > 39.0, "largest thrust {max_thrust} N");
    assert!(r.actuator_limited_periods > 0);
}

/// The NMPC tracks the spiral from rest. Measured on 20 s (RK4 1 kHz,
/// 100 Hz control, the scenario's settings): after 10 s rotational NRMSE
/// (range) max 0.105 % and translational RMS max 1.9 mm; asserted at
/// about 3× (0.3 %, 5 mm), a guard against a broken controller rather than
/// the targets, which are measured on the 80 s run.
#[test]
fn val_nmpc_tracks_short_spiral() {
    let (_, r) = logged(&short(20.0));
    let rot = r.metrics.rotational_nrmse_range_max();
    let trans = r.metrics.translational_rms_max_m();
    assert!(rot <= 0.003, "rotational NRMSE after 10 s = {rot}");
    assert!(trans <= 0.005, "translational RMS after 10 s = {trans} m");
    let stats = r.solver.expect("solver statistics");
    assert_eq!(stats.solves, 2000);
    let times = r.solve_time.expect("solve times");
    assert!(times.max_s >= times.p99_s && times.p99_s >= times.median_s && times.median_s > 0.0);
}

/// Same scenario, bit-identical log and iteration counts (the solver
/// stops on tolerance or iteration limit, never on time); a rerun of the
/// same set-up (controller reset) too. Solve times are the one field
/// that differs.
#[test]
fn regress_nmpc_is_deterministic() {
    let sc = short(3.0);
    let (a, ra) = logged(&sc);
    let (b, rb) = logged(&sc);
    assert!(timeseries_csv(&a) == timeseries_csv(&b), "two runs differ");
    assert_eq!(ra.solver, rb.solver);
    assert!(format!("{:?}", ra.metrics) == format!("{:?}", rb.metrics));
    let setup = Setup::from_scenario(&sc).unwrap();
    let r1 = run(&setup, None).unwrap();
    let r2 = run(&setup, None).unwrap();
    assert_eq!(r1.solver, r2.solver);
    assert!(format!("{:?}", r1.metrics) == format!("{:?}", r2.metrics));
    assert!(format!("{:?}", r1.metrics) == format!("{:?}", ra.metrics));
}

/// The schema's checks: one line naming the file and the field.
#[test]
fn val_nmpc_bad_fields_are_named() {
    let text = std::fs::read_to_string(hmauv_testkit::paths::scenario("spiral_nmpc.toml")).unwrap();
    let dir = hmauv_testkit::paths::scenario("");
    let cases = [
        (
            "horizon_s = 1.0",
            "horizon_s = 1.05",
            "controller.horizon_s",
        ),
        ("stage_s = 0.1", "stage_s = -0.1", "controller.stage_s"),
        ("substeps = 2 ", "substeps = 0 ", "controller.substeps"),
        (
            "max_iterations = 60",
            "max_iterations = 0",
            "controller.max_iterations",
        ),
        (
            "tolerance = 1e-5",
            "tolerance = 0.0",
            "controller.tolerance",
        ),
        (
            "nu_weight = [10.0,",
            "nu_weight = [-10.0,",
            "controller.nu_weight[0]",
        ),
        (
            "terminal_factor = 1.0",
            "terminal_fctor = 1.0",
            "terminal_fctor",
        ),
        (
            "allocator = \"exact\"",
            "allocator = \"none\"",
            "allocation.allocator",
        ),
    ];
    for (from, to, field) in cases {
        assert!(text.contains(from), "the file has `{from}`");
        let bad = text.replace(from, to);
        let e = Scenario::from_toml_str(&bad, "spiral_nmpc.toml", &dir)
            .and_then(|sc| Setup::from_scenario(&sc).map(|_| ()))
            .expect_err(to)
            .to_string();
        assert!(
            e.contains(field) && e.contains("spiral_nmpc.toml"),
            "{to}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "{to}: one line: {e}");
    }
    let sc = scenario("spiral_nmpc.toml");
    assert!(matches!(sc.spec.controller, ControllerSpec::Nmpc { .. }));
    assert_eq!(sc.spec.allocation.allocator, AllocatorChoice::Exact);
}

/// `summary.json` carries the solver's iterations and, apart, the
/// wall-clock solve times for the NMPC, and neither for the other
/// controllers (whose summaries stay as they were, byte for byte).
#[test]
fn val_summary_solver_fields() {
    let sc = short(1.0);
    let (_, r) = logged(&sc);
    let json = Summary::new(&sc, &r).to_json();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in ["iterations_median", "iterations_p99", "iterations_max"] {
        assert!(v["solver"][key].is_number(), "solver.{key} in {json}");
    }
    for key in ["median_s", "p99_s", "max_s"] {
        assert!(v["solve_time_wall_clock"][key].is_number(), "{key}");
    }
    let mut pid = scenario("spiral.toml");
    pid.spec.scenario.set_duration(1.0);
    let (_, rp) = logged(&pid);
    let json = Summary::new(&pid, &rp).to_json();
    assert!(
        !json.contains("solver") && !json.contains("solve_time"),
        "{json}"
    );
}

/// The BlueROV2 Heavy's eight fixed thrusters on the 80 s spiral
/// (`scenarios/bluerov2_spiral_nmpc.toml`). Invariants: at every control
/// instant every logged thrust is within the file's limits (50.01 N
/// forward, 40.21 N reverse) and every tilt is exactly 0 (fixed thrusters have no
/// servo; their tilt command is 0 and ignored). Tracking, measured on this
/// file: after the 10 s transient the largest translational RMS is
/// 0.66 mm and the largest rotational NRMSE (range) 3.8e-4; asserted at
/// 2 mm and 1.2e-3 (3×): the run is deterministic, so the margin only
/// leaves room for a change of the solver's settings, while a broken
/// prediction (a sign, a column of B) or a layout mix-up gives errors of
/// centimetres (the PID of `bluerov2_spiral.toml`: 8.7 cm, 0.19).
#[test]
fn val_nmpc_flies_the_bluerov2_spiral() {
    let sc = scenario("bluerov2_spiral_nmpc.toml");
    let setup = Setup::from_scenario(&sc).expect("setup");
    let layout = setup.plant().layout().expect("thrusters").clone();
    assert_eq!(layout.len(), 8);
    assert!(layout.thrusters().iter().all(|t| !t.is_tilting()));
    let mut log = Vec::new();
    let r = run(&setup, Some(&mut log)).expect("run");
    assert_eq!(log.len(), 8000, "one row per control instant");
    // The commands, before the actuators clip them, within each T200's
    // forward and reverse limits.
    assert_eq!(
        r.commands_beyond_limits,
        hmauv_alloc::CommandLimitCounts::default()
    );
    let mut largest: f64 = 0.0;
    for row in &log {
        assert_eq!(row.actuators.thrust_n.len(), 8);
        for (i, _) in layout.thrusters().iter().enumerate() {
            largest = largest.max(row.actuators.thrust_n[i].abs());
            assert!(
                row.actuators.tilt_rad[i] == 0.0,
                "t = {}: tilt_{} = {}",
                row.t_s,
                i + 1,
                row.actuators.tilt_rad[i]
            );
        }
    }
    // From rest the start asks for most of the thrust (measured 45.7 N):
    // the limit check above is not vacuous.
    assert!(largest > 30.0, "largest thrust {largest} N");
    let rot = r.metrics.rotational_nrmse_range_max();
    let trans = r.metrics.translational_rms_max_m();
    assert!(rot <= 1.2e-3, "rotational NRMSE after 10 s = {rot}");
    assert!(trans <= 2e-3, "translational RMS after 10 s = {trans} m");
    assert_eq!(r.solver.expect("solver statistics").solves, 8000);
}

/// A tilting thruster with a limited tilt range is still refused (the
/// prediction's tilt is continuous), in one line naming the vehicle file
/// and the thruster's field.
#[test]
fn val_nmpc_refuses_a_limited_tilt_range_naming_the_field() {
    let vehicle = std::fs::read_to_string(hmauv_testkit::paths::vehicle("hm_auv.toml")).unwrap();
    let limited = vehicle.replace(
        "name = \"left\"\n",
        "name = \"left\"\ntilt_range_rad = [-1.5, 1.5]\n",
    );
    assert_ne!(limited, vehicle, "the table is there to change");
    let dir = std::env::temp_dir().join(format!("hmauv_nmpc_tilt_range_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("hm_auv_limited.toml");
    std::fs::write(&path, limited).unwrap();
    let text = std::fs::read_to_string(hmauv_testkit::paths::scenario("spiral_nmpc.toml"))
        .unwrap()
        .replace("../vehicles/hm_auv.toml", &path.display().to_string());
    let sc = Scenario::from_toml_str(
        &text,
        "spiral_nmpc.toml",
        &hmauv_testkit::paths::workspace_root().join("scenarios"),
    )
    .expect("the scenario itself is valid");
    let e = Setup::from_scenario(&sc).unwrap_err().to_string();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with(&path.display().to_string()), "{e}");
    assert!(e.contains("thrusters.thruster[1].tilt_range_rad"), "{e}");
}
