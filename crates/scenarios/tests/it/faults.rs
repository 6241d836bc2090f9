//! Thruster faults in the closed loop and the loss-of-control monitor:
//! the researcher's tumble flagged, every bundled scenario that passes
//! claim 3 left quiet, faults refused by name, reported faults
//! reconfiguring the autopilot, and a sweep that draws the failed thruster
//! and its time counting four outcomes.

use hmauv_scenarios::{
    LossCause, RunResult, Scenario, Setup, SpheroidInputs, design_spheroid, run, spheroid_toml,
};
use hmauv_testkit::paths;

use crate::kit::load::{scenario, setup};
use crate::kit::sweep::{fresh_dir, quietly};

/// The paper's claim 3 threshold on the rotational NRMSE(range).
const CLAIM3: f64 = 0.05;

fn run_ok(sc: &Scenario) -> RunResult {
    run(&setup(sc), None).unwrap_or_else(|e| panic!("{}: {e}", sc.file))
}

/// The researcher's case as it was reported: a 1.6 m × 0.22 m spheroid of
/// their own (`hmauv vehicle spheroid`) on a 4 × 30 m lawnmower at 10 m
/// depth for 305 s, with the bundled survey's PID and `allocator`.
fn researchers_case(dir: &std::path::Path, allocator: &str) -> Scenario {
    let design = design_spheroid(SpheroidInputs {
        length_m: 1.6,
        diameter_m: 0.22,
        density_kg_m3: 1025.0,
        name: "spheroid".into(),
        description: None,
    })
    .expect("a prolate spheroid");
    std::fs::write(dir.join("spheroid.toml"), spheroid_toml(&design, "test")).unwrap();
    let mut waypoints = String::new();
    // Four 30 m lanes 4 m apart, joined by half-circle turns of radius 2 m
    // (the bundled survey's turn, three points per turn).
    let s = std::f64::consts::FRAC_1_SQRT_2 * 2.0;
    for lane in 0..4 {
        let y = 4.0 * lane as f64;
        let (from, to, turn) = if lane % 2 == 0 {
            (0.0, 30.0, 1.0)
        } else {
            (30.0, 0.0, -1.0)
        };
        for k in 0..4 {
            let x = from + (to - from) * k as f64 / 3.0;
            waypoints.push_str(&format!("  {{ position_m = [{x}, {y}, 10.0] }},\n"));
        }
        if lane < 3 {
            let xe = to;
            for (dx, dy) in [(s, 2.0 - s), (2.0, 2.0), (s, 2.0 + s)] {
                let x = xe + turn * dx;
                waypoints.push_str(&format!("  {{ position_m = [{x}, {}, 10.0] }},\n", y + dy));
            }
        }
    }
    let text = format!(
        r#"[scenario]
name = "spheroid_lawnmower"
vehicle = "spheroid.toml"
duration_s = 305.0
transient_s = 10.0

[trajectory]
kind = "waypoints"
speed_m_s = 0.5
heading = "along_path"
waypoints = [
{waypoints}]

[simulation]
integrator = "rk4"
dt_s = 0.001
control_period_s = 0.01
attitude = "quaternion"

[controller]
kind = "pid"
law = "corrected"
derivative = "tracking"
anti_windup = "authority"
gains = {{ source = "pole_placement", omega_n_rad_s = 2.0, zeta = 1.0, integral_ratio = 5.0 }}

[allocation]
allocator = "{allocator}"
actuators = "dynamic"
"#
    );
    let path = dir.join(format!("lawnmower_{allocator}.toml"));
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The researcher's spheroid tumbles in its first turn with the exact
/// allocation (a tail servo reverses against its rate limit when the force
/// it must give reverses): the monitor flags it as an attitude loss with
/// the remedy of trying the constrained allocator, and the same run with
/// `constrained` flies quietly. Would catch a monitor that misses a
/// vehicle on its side (its limit raised past the 75° it reaches), a
/// remedy that stops naming the allocator, or one that flags the
/// constrained run.
#[test]
fn val_researchers_tumble_is_flagged() {
    let dir = fresh_dir("researcher");
    let exact = run_ok(&researchers_case(&dir, "exact"));
    let l = exact
        .loss_of_control
        .as_ref()
        .expect("the exact allocation's tumble is flagged");
    assert_eq!(l.cause, LossCause::Attitude, "{l}");
    assert!(
        (60.0..70.0).contains(&l.t_s),
        "in the first turn (62.5 s): {l}"
    );
    assert!(
        l.remedy.contains("allocation.allocator = \"constrained\""),
        "{l}"
    );
    // The tilt error it reaches, as `MonitorSpec`'s docs state it.
    let peak = exact.monitor.unwrap().tilt_error_max_deg;
    assert!((82.45..82.55).contains(&peak), "{peak}°");
    assert!(exact.metrics.rotational_nrmse_range_max() > CLAIM3);
    let constrained = run_ok(&researchers_case(&dir, "constrained"));
    assert!(
        constrained.loss_of_control.is_none(),
        "{:?}",
        constrained.loss_of_control
    );
    assert!(constrained.metrics.rotational_nrmse_range_max() < CLAIM3);
}

/// The bundled scenarios the monitor flags with its defaults. Every one
/// fails claim 3 after its transient (checked below): the transient and
/// the defaults tell a vehicle that starts from rest from one that
/// tumbles.
const FLAGGED_BUNDLED: [&str; 3] = [
    "hm_auv_tail_loss",
    "open_loop_model_check",
    "spiral_as_published",
];

/// Every bundled scenario: none whose after-transient rotational
/// NRMSE(range) passes claim 3 loses control by the monitor's defaults,
/// and the ones that do are exactly [`FLAGGED_BUNDLED`]. Would catch a
/// default that flags a vehicle tracking well (the spiral's start from
/// rest, the figure eight's long saturation, the BlueROV2's heading lag)
/// or one that stops flagging the as-published spiral's tumble.
#[test]
fn val_no_bundled_scenario_that_passes_claim3_loses_control() {
    let mut flagged = Vec::new();
    let mut failing_tilt: f64 = 0.0;
    for path in paths::bundled_scenarios() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = run_ok(&sc);
        let rot = r.metrics.rotational_nrmse_range_max();
        // A vehicle steered by fins holds only what its layout controls:
        // the monitor does not watch it (its torpedo metrics do).
        let Some(p) = r.monitor else {
            assert!(r.torpedo.is_some(), "{name}: the monitor is on by default");
            continue;
        };
        if rot < CLAIM3 {
            // The margins `MonitorSpec`'s docs state for the scenarios
            // that pass claim 3.
            assert!(p.tilt_error_max_deg <= 29.2, "{name}: {p:?}");
            assert!(p.position_error_max_m < 0.1975, "{name}: {p:?}");
            assert!(p.limited_share_max < 0.695, "{name}: {p:?}");
            assert!(p.servo_reversal_longest_s < 0.765, "{name}: {p:?}");
        } else {
            failing_tilt =
                failing_tilt.max(p.tilt_error_max_deg * f64::from(r.loss_of_control.is_none()));
        }
        if let Some(l) = &r.loss_of_control {
            assert!(
                rot >= CLAIM3 || rot.is_nan(),
                "{name} passes claim 3 ({rot}) and loses control: {l}"
            );
            flagged.push(name);
        }
    }
    assert_eq!(flagged, FLAGGED_BUNDLED, "the flagged bundled scenarios");
    // The largest tilt error of a quiet scenario that fails claim 3 (the
    // BlueROV2's untuned spiral), as the docs state it.
    assert!((59.9..=60.0).contains(&failing_tilt), "{failing_tilt}");
}

/// The two fault scenarios: the BlueROV2 Heavy loses t1 and keeps rank 6
/// (two spare thrusters), tracking within claim 3 quietly; the HM-AUV
/// loses its tail and two wrench directions (rank 4: the side thrusters'
/// four components), the PID stops integrating along them, and the
/// monitor names the lost directions as the cause's remedy. Would catch a
/// report that does not reconfigure (rank and directions unset), an
/// allocator that keeps using the lost thruster (the BlueROV2 would then
/// see no change, the delivered thrust would not be zero), or a remedy
/// that blames the gains.
#[test]
fn val_fault_scenarios_reconfigure_as_stated() {
    let rov = scenario("bluerov2_thruster_loss.toml");
    let mut log = Vec::new();
    let r = run(&setup(&rov), Some(&mut log)).unwrap();
    let f = &r.faults[0];
    assert_eq!((f.struck_s, f.reported_s), (Some(40.0), Some(40.5)));
    assert_eq!(f.rank_after_report, Some(6));
    assert!(f.lost_directions.is_empty());
    assert!(r.loss_of_control.is_none(), "{:?}", r.loss_of_control);
    assert!(r.metrics.rotational_nrmse_range_max() < CLAIM3);
    // t1 delivers nothing once struck (its lag is 0.05 s: 0.5 s later it
    // is below e^-10 of any thrust).
    for row in log.iter().filter(|row| row.t_s > 40.5) {
        assert!(
            row.actuators.thrust_n[0].abs() < 1e-3,
            "t1 at {} s",
            row.t_s
        );
    }
    let hm = run_ok(&scenario("hm_auv_tail_loss.toml"));
    let f = &hm.faults[0];
    assert_eq!(f.rank_after_report, Some(4));
    assert_eq!(f.lost_directions.len(), 2);
    let l = hm
        .loss_of_control
        .as_ref()
        .expect("the HM-AUV without its tail");
    assert!(l.t_s > 40.0, "after the fault: {l}");
    assert!(
        l.remedy.contains("cannot produce 2 wrench direction"),
        "{l}"
    );
}

/// A fault the autopilot is not told of: the allocator keeps asking the
/// lost thruster, and the monitor's remedy says to report it. Would catch
/// a plant that ignores an unreported fault or a remedy that does not
/// name it.
#[test]
fn val_unreported_fault_is_named_in_the_remedy() {
    let mut sc = scenario("hm_auv_tail_loss.toml");
    sc.spec.faults[0].reported = false;
    let r = run_ok(&sc);
    let f = &r.faults[0];
    assert_eq!((f.struck_s, f.reported_s), (Some(40.0), None));
    let l = r.loss_of_control.as_ref().expect("lost without its tail");
    assert!(l.remedy.contains("reported = true"), "{l}");
}

/// Bad `[[faults]]` entries: each refused in one line naming the file and
/// the key. Would catch a check that lets any of them through to the run.
#[test]
fn val_bad_faults_are_refused_by_name() {
    let base = std::fs::read_to_string(paths::scenario("hm_auv_tail_loss.toml")).unwrap();
    let fault = |lines: &str| {
        let (head, _) = base.split_once("[[faults]]").unwrap();
        format!("{head}[[faults]]\n{lines}\n")
    };
    let cases = [
        (
            fault("thruster = \"nose\"\nkind = \"lost\"\nt_s = 40.0"),
            "faults[0].thruster",
            "not a thruster",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"lost\"\nt_s = 80.0"),
            "faults[0].t_s",
            "outside the run",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"lost\"\nt_s = -1.0"),
            "faults[0].t_s",
            "outside the run",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"degraded\"\nt_s = 40.0\nefficiency = 1.5"),
            "faults[0].efficiency",
            "",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"degraded\"\nt_s = 40.0"),
            "faults[0].efficiency",
            "missing",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"lost\"\nt_s = 40.0\nefficiency = 0.5"),
            "faults[0].efficiency",
            "does not apply",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"servo_slowed\"\nt_s = 40.0\nrate_scale = 0.0"),
            "faults[0].rate_scale",
            "(0, 1]",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"stuck\"\nt_s = 40.0\nthrust_n = 1e6"),
            "faults[0].thrust_n",
            "limits",
        ),
        (
            fault("thruster = \"tail\"\nkind = \"lost\"\nt_s = 40.0\ndetection_delay_s = -1"),
            "faults[0].detection_delay_s",
            "",
        ),
    ];
    let dir = paths::workspace_root().join("scenarios");
    for (text, key, why) in cases {
        let e = Scenario::from_toml_str(&text, "bad.toml", &dir)
            .and_then(|sc| Setup::from_scenario(&sc).map(|_| ()))
            .expect_err(key)
            .to_string();
        assert!(e.starts_with("bad.toml"), "{e}");
        assert!(e.contains(key) && e.contains(why), "{key}: {e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

/// A servo fault on a fixed thruster (the BlueROV2's), and a stuck angle
/// outside a limited servo's range, are refused naming the file and the
/// key.
#[test]
fn val_servo_faults_are_checked_against_the_vehicle() {
    let base = std::fs::read_to_string(paths::scenario("bluerov2_thruster_loss.toml")).unwrap();
    let (head, _) = base.split_once("[[faults]]").unwrap();
    let text = format!("{head}[[faults]]\nthruster = \"t1\"\nkind = \"servo_stuck\"\nt_s = 40.0\n");
    let dir = paths::workspace_root().join("scenarios");
    let e = Scenario::from_toml_str(&text, "rov.toml", &dir)
        .and_then(|sc| Setup::from_scenario(&sc).map(|_| ()))
        .expect_err("a fixed thruster has no servo")
        .to_string();
    assert!(
        e.contains("faults[0].kind") && e.contains("no servo"),
        "{e}"
    );
    // A limited servo (the HM-AUV's tail given a range of ±1 rad) refuses
    // a stuck angle beyond it, naming the key.
    let dir = fresh_dir("limited-servo");
    let vehicle =
        std::fs::read_to_string(paths::workspace_root().join("vehicles/hm_auv.toml")).unwrap();
    let tail = vehicle.rfind("[[thrusters.thruster]]").unwrap();
    let marker = "[[thrusters.thruster]]";
    let limited = format!(
        "{}{marker}\ntilt_range_rad = [-1.0, 1.0]{}",
        &vehicle[..tail],
        &vehicle[tail + marker.len()..]
    );
    std::fs::write(dir.join("limited.toml"), limited).unwrap();
    let base = std::fs::read_to_string(paths::scenario("hm_auv_tail_loss.toml")).unwrap();
    let (head, _) = base.split_once("[[faults]]").unwrap();
    let gains = format!("{}/gains/", paths::workspace_root().display());
    let text = format!(
        "{}[[faults]]\nthruster = \"tail\"\nkind = \"servo_stuck\"\nt_s = 40.0\ntilt_rad = 1.5\n",
        head.replace("../vehicles/hm_auv.toml", "limited.toml")
            .replace("../gains/", &gains)
    );
    let e = Scenario::from_toml_str(&text, "limited_scenario.toml", &dir)
        .and_then(|sc| Setup::from_scenario(&sc).map(|_| ()))
        .expect_err("beyond the range")
        .to_string();
    assert!(
        e.starts_with("limited_scenario.toml")
            && e.contains("faults[0].tilt_rad")
            && e.contains("range"),
        "{e}"
    );
}

/// A sweep that draws the failed thruster and its time: every run's
/// outcome is one of pass, fail, loss of control, aborted, the four counts
/// add up to the runs and each has its Wilson interval; the CSV names the
/// drawn thruster and time; the plants are those of the same sweep without
/// the fault (the fault's own stream); and shards merge to the whole.
/// Would catch the fault drawn inside the plant's draw (every parameter
/// drawn after it would move), an outcome counted twice or not at all, or
/// a `lost` row the merge refuses.
#[test]
fn val_fault_sweep_counts_four_outcomes() {
    let dir = fresh_dir("fault-sweep");
    let scenario = paths::scenario("spiral_tuned_quaternion.toml");
    let body = |fault: &str| {
        format!(
            "[sweep]\nname = \"f\"\nscenario = \"{}\"\nruns = 12\nseed = 4\n\n[uncertainty]\ndamping_rel = 0.1\n{fault}",
            scenario.display()
        )
    };
    let with = dir.join("with.toml");
    std::fs::write(
        &with,
        body("\n[fault]\nkind = \"lost\"\nt_s = [20.0, 60.0]\nreported = true\ndetection_delay_s = 0.5\n"),
    )
    .unwrap();
    let without = dir.join("without.toml");
    std::fs::write(&without, body("")).unwrap();
    let out = dir.join("out");
    hmauv_scenarios::run_to_dir(&with, &out, &quietly(None)).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let o = &summary["outcomes"];
    let count = |k: &str| o[k]["count"].as_u64().unwrap();
    let total = count("pass") + count("fail") + count("loss_of_control") + count("aborted");
    assert_eq!(total, 12);
    for k in ["pass", "fail", "loss_of_control", "aborted"] {
        assert!(o[k]["ci95"].is_array(), "{k}: {o}");
    }
    assert!(
        count("loss_of_control") > 0,
        "an HM-AUV losing a thruster: {o}"
    );
    let rows = |path: &std::path::Path| {
        let mut r = csv::Reader::from_path(path).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
        let rows: Vec<Vec<String>> = r
            .records()
            .map(|rec| rec.unwrap().iter().map(str::to_owned).collect())
            .collect();
        (header, rows)
    };
    let (header, csv) = rows(&out.join("runs.csv"));
    let col = |h: &[String], name: &str| h.iter().position(|x| x == name).unwrap();
    let (ti, si, status) = (
        col(&header, "fault_thruster"),
        col(&header, "fault_t_s"),
        col(&header, "status"),
    );
    let mut lost_rows = 0;
    for f in &csv {
        let thruster: f64 = f[ti].parse().unwrap();
        let t: f64 = f[si].parse().unwrap();
        assert!(
            [0.0, 1.0, 2.0].contains(&thruster) && (20.0..60.0).contains(&t),
            "{f:?}"
        );
        lost_rows += usize::from(f[status] == "lost");
    }
    assert_eq!(lost_rows as u64, count("loss_of_control"));
    // The same plants: every parameter column but the fault's agrees with
    // the same sweep without its `[fault]`, row by row.
    let plain_out = dir.join("plain");
    hmauv_scenarios::run_to_dir(&without, &plain_out, &quietly(None)).unwrap();
    let (plain_header, plain_csv) = rows(&plain_out.join("runs.csv"));
    for (a, b) in csv.iter().zip(&plain_csv) {
        for (j, name) in plain_header.iter().enumerate() {
            if name.contains("scale") || name.contains("offset") || name.starts_with("current") {
                assert_eq!(a[col(&header, name)], b[j], "{name}");
            }
        }
    }
    crate::kit::sweep::assert_shards_merge_to_whole(&with, &out, &dir.join("shards"), 3);
}

/// README.md's paragraph on the monitor states its defaults: the tilt
/// error's two bounds, the position bound and the saturation window, as
/// `MonitorSpec::default()` has them. Would catch a default changed
/// without the README (or the reverse).
#[test]
fn val_readme_states_the_monitors_defaults() {
    let text = std::fs::read_to_string(paths::workspace_root().join("README.md")).unwrap();
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let m = hmauv_scenarios::MonitorSpec::default();
    for fragment in [
        format!(
            "stays beyond {}° or passes {}°",
            m.tilt_error_deg, m.tilt_error_limit_deg
        ),
        format!("stays beyond {} m", m.position_error_m),
        format!("every period of a {} s window", m.saturation_window_s),
    ] {
        assert!(flat.contains(&fragment), "README.md: `{fragment}`");
    }
    assert_eq!(
        m.saturated_share.to_bits(),
        1.0_f64.to_bits(),
        "README.md says every period"
    );
}

/// The single-failure analysis by hand: the HM-AUV without its tail keeps
/// its side thrusters' four components (rank 4, sway Y lost along with a
/// heave–pitch mix), with a stuck tail servo five (only the mix lost),
/// and the BlueROV2 Heavy keeps rank 6 whichever thruster it loses; an
/// axis a lost direction touches has no authority, the others keep theirs
/// (the intact vehicle's are `axis_authority`'s). `hmauv vehicle faults`
/// prints the same table, and refuses a vehicle without thrusters. Would
/// catch a failed thruster left in B (rank 6 for the tail), a stuck servo
/// treated as lost, or an authority claimed along a lost axis.
#[test]
fn val_single_failures_by_hand() {
    use hmauv_scenarios::{
        FailedPart, axis_authority, intact, single_failure_table, single_failures,
    };
    let layout = |file: &str| {
        let path = paths::workspace_root().join("vehicles").join(file);
        let v = hmauv_model::Vehicle::load(&path).unwrap();
        hmauv_alloc::Layout::from_vehicle(v.params(), file).unwrap()
    };
    let hm = layout("hm_auv.toml");
    let rows = single_failures(&hm);
    assert_eq!(rows.len(), 6, "three thrusters and three servos");
    let tail = rows
        .iter()
        .find(|r| r.thruster == "tail" && r.part == FailedPart::Thruster)
        .unwrap();
    assert_eq!(tail.rank, 4);
    // Exact: the canonical basis sets rounding below 1e-12 to 0.
    assert_eq!(
        tail.lost_directions[0].map(f64::to_bits),
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0].map(f64::to_bits)
    );
    assert!(tail.authority[1].is_none() && tail.authority[0].is_some());
    let servo = rows
        .iter()
        .find(|r| r.thruster == "tail" && r.part == FailedPart::Servo)
        .unwrap();
    assert_eq!(servo.rank, 5);
    assert_eq!(intact(&hm).authority, axis_authority(&hm).map(Some));
    let rov = layout("bluerov2_heavy.toml");
    let rows = single_failures(&rov);
    assert_eq!(rows.len(), 8, "eight fixed thrusters, no servo");
    assert!(
        rows.iter()
            .all(|r| r.rank == 6 && r.lost_directions.is_empty())
    );
    let out = crate::kit::cli::hmauv(&["vehicle", "faults", "vehicles/hm_auv.toml"]);
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains(&single_failure_table(&hm)), "{text}");
    let bare = fresh_dir("no-thrusters").join("bare.toml");
    let original =
        std::fs::read_to_string(paths::workspace_root().join("vehicles/hm_auv.toml")).unwrap();
    let cut = original.find("\n[[thrusters.thruster]]").unwrap();
    std::fs::write(&bare, &original[..cut]).unwrap();
    let out = crate::kit::cli::hmauv(&["vehicle", "faults", bare.to_str().unwrap()]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        !out.status.success() && err.contains("no [thrusters]"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
