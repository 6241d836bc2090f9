//! The REMUS 100 (vehicles/remus100.toml): its open-loop response to rpm,
//! rudder and stern-plane steps against the independent numpy reference
//! (bench/python/remus100_reference.py, through remus100_check.py), the
//! file's numbers against the reference's table, both bundled scenarios
//! flown by both autopilot types, and the refusals of bad torpedo input.
//! The numpy checks skip, saying so, when python3 or numpy is missing —
//! unless `HMAUV_REQUIRE_NUMPY=1` (set by `.ci/run`).

use std::io::Write;
use std::path::PathBuf;
use std::process::Command;

use hmauv_alloc::{Demand, SurfaceCommand};
use hmauv_model::PerThruster;
use hmauv_scenarios::{EulerLoop, Overrides, Scenario, Setup, TorpedoMetrics};
use hmauv_testkit::paths;

use crate::kit::load::{scenario, setup};

/// The open-loop cases: (name, duration s, the commands at time t:
/// rudder rad, stern planes rad, rpm).
type Case = (&'static str, f64, fn(f64) -> [f64; 3]);

const CASES: [Case; 4] = [
    // From rest, the propeller to its limit: the surge speed builds up.
    ("rpm_step", 60.0, |_| [0.0, 0.0, 1525.0]),
    // At speed, a 10° rudder step: the turn to starboard.
    ("rudder_step", 60.0, |t| {
        [
            if t >= 30.0 { 10f64.to_radians() } else { 0.0 },
            0.0,
            1525.0,
        ]
    }),
    // At speed, a 5° stern-plane step: the dive.
    ("stern_plane_step", 60.0, |t| {
        [0.0, if t >= 30.0 { 5f64.to_radians() } else { 0.0 }, 1525.0]
    }),
    // Commands beyond the limits (20° rudder, 2000 rpm), then the propeller
    // reversed: both clipped, the reverse law's branch.
    ("beyond_limits_and_reverse", 60.0, |t| {
        if t < 40.0 {
            [20f64.to_radians(), -3f64.to_radians(), 2000.0]
        } else {
            [0.0, 0.0, -800.0]
        }
    }),
];

/// The REMUS 100 scenario with `duration_s`, its autopilot unused: the run
/// is driven open loop through `ClosedLoop::step_with`.
fn open_loop_setup(duration_s: f64) -> Setup {
    let mut sc = scenario("remus100_depth_heading.toml");
    sc.spec.scenario.duration_s = duration_s;
    setup(&sc)
}

/// One case flown open loop: the CSV the numpy check re-flies (the state at
/// each control instant, the actuators' states, the command held over the
/// period that starts there).
fn fly_open_loop(case: &Case) -> String {
    let (name, duration_s, command) = *case;
    let s = open_loop_setup(duration_s);
    let mut cl = EulerLoop::new(&s).expect("closed loop");
    let mut out = String::from(
        "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,delta_r,delta_s,n,delta_r_c,delta_s_c,n_c\n",
    );
    while !cl.is_done() {
        let t = cl.time_s();
        let m = cl.measurement();
        let act = cl.surface_state().expect("the REMUS 100 has fins");
        let [dr, ds, n] = command(t);
        let cmd = SurfaceCommand {
            angle_rad: PerThruster::from_slice(&[dr, ds]).expect("two fins"),
            rpm: PerThruster::from_slice(&[n]).expect("one propeller"),
        };
        let row: Vec<f64> = [t]
            .into_iter()
            .chain(m.eta().0.iter().copied())
            .chain(m.nu().0.iter().copied())
            .chain(act.angle_rad.iter().copied())
            .chain(act.rpm.iter().copied())
            .chain([dr, ds, n])
            .collect();
        let text: Vec<String> = row.iter().map(|x| format!("{x:?}")).collect();
        out.push_str(&text.join(","));
        out.push('\n');
        cl.step_with(&Demand::Surfaces(cmd))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    out
}

/// The skip rule of the numpy checks, under this check's name.
fn skip(why: &str) {
    crate::kit::numpy::skip("REMUS 100 numpy check", why);
}

/// Runs remus100_check.py with `args`; `None` when it was skipped.
fn check_script(args: &[&str]) -> Option<(bool, String)> {
    let root = paths::workspace_root();
    let out = Command::new("python3")
        .arg(root.join("bench/python/remus100_check.py"))
        .args(args)
        .current_dir(&root)
        .output();
    let out = match out {
        Ok(o) => o,
        Err(e) => {
            skip(&format!("no python3 ({e})"));
            return None;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    println!("{stdout}");
    if stdout.contains("SKIPPED") {
        skip(stdout.trim());
        return None;
    }
    Some((
        out.status.success(),
        format!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr)),
    ))
}

fn temp_file(tag: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hmauv-torpedo-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{tag}.csv"));
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .expect("write CSV");
    path
}

/// The Rust plant's fin, rpm and combined steps agree with the numpy
/// reference's to 1e-12 of each state's range (measured 1.9e-14; why that
/// tolerance: remus100_check.py's docs). It would catch a wrong sign or coefficient
/// in any hull, fin or propeller term, a lost term, a changed actuator
/// discretisation, or the fin wrench taken at another instant than the
/// step's start.
#[test]
fn val_remus100_open_loop_steps_agree_with_the_numpy_reference() {
    for case in &CASES {
        let csv = fly_open_loop(case);
        let path = temp_file(case.0, &csv);
        let p = path.display().to_string();
        let Some((ok, text)) = check_script(&[
            "--compare",
            &p,
            "--h",
            "0.01",
            "--substeps",
            "2",
            "--rtol",
            "1e-12",
        ]) else {
            return;
        };
        assert!(ok, "{}: Rust and numpy disagree:\n{text}", case.0);
    }
}

/// Every number of vehicles/remus100.toml is the reference's (it would
/// catch a number typed or rounded into the file, or a changed table).
#[test]
fn val_remus100_file_matches_the_numpy_parameters() {
    let file = paths::workspace_root().join("vehicles/remus100.toml");
    let f = file.display().to_string();
    if let Some((ok, text)) = check_script(&["--vehicle", &f]) {
        assert!(
            ok,
            "vehicles/remus100.toml disagrees with the reference:\n{text}"
        );
    }
}

/// A bundled torpedo scenario with the pitch and heading laws named.
fn with_laws(name: &str, pitch: &str, heading: &str) -> Scenario {
    let set = [
        format!("controller.pitch={{law=\"{pitch}\"}}"),
        format!("controller.heading={{law=\"{heading}\"}}"),
    ];
    let overrides = Overrides::parse(None, &set).expect("overrides");
    Scenario::load_with(
        &paths::scenario(name),
        &hmauv_model::Files::disk(),
        &overrides,
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn torpedo_metrics(sc: &Scenario) -> TorpedoMetrics {
    let s = setup(sc);
    hmauv_scenarios::run(&s, None)
        .unwrap_or_else(|e| panic!("{}: {e}", sc.file))
        .torpedo
        .expect("a finned vehicle's run has torpedo metrics")
}

const LAWS: [(&str, &str); 4] = [
    ("pid", "sliding_mode"),
    ("pid", "pid"),
    ("sliding_mode", "sliding_mode"),
    ("sliding_mode", "pid"),
];

/// The depth and heading steps, by each pairing of the PID and
/// sliding-mode laws: at the end (100 s after the last step) the depth is
/// within 5 cm of 15 m and the heading within 0.05 rad (3°) of −30°
/// (measured: within 1 cm and 0.02 rad; the bounds leave room for a
/// retuned law, not for a wrong sign or a lost loop, which miss by metres
/// and radians). Sway, heave and roll are named uncontrolled.
#[test]
fn val_remus100_depth_heading_by_both_autopilot_types() {
    for (pitch, heading) in LAWS {
        let sc = with_laws("remus100_depth_heading.toml", pitch, heading);
        let s = setup(&sc);
        let r = hmauv_scenarios::run(&s, None).expect("run");
        let eta = r.final_eta.0;
        let what = format!("pitch {pitch}, heading {heading}");
        assert!(
            (eta[2] - 15.0).abs() < 0.05,
            "{what}: final depth {}",
            eta[2]
        );
        let e_psi = hmauv_model::wrap_angle(eta[5] - (-30f64).to_radians());
        assert!(e_psi.abs() < 0.05, "{what}: final heading error {e_psi}");
        let t = r.torpedo.expect("torpedo metrics");
        assert_eq!(t.controlled, ["surge", "pitch", "yaw"], "{what}");
        assert_eq!(t.uncontrolled, ["sway", "heave", "roll"], "{what}");
        assert!(t.fins.iter().all(|f| f.angle_max_abs_rad > 0.0), "{what}");
    }
}

/// The stated bound of the lawnmower by ILOS in a 0.3 m/s cross current:
/// after each turn the cross-track error settles (the leg's third quarter)
/// below 1 m on the 200 m survey lanes and below 3 m on the 100 m legs
/// between them, for each pairing of the laws (measured: 0.21–0.80 m and
/// 2.16–2.55 m), and the whole path is flown. Without the integral term
/// the lanes keep the drift LOS leaves in a cross current (measured:
/// about 2.4 m), so the bound also holds the integral to its job.
#[test]
fn val_remus100_lawnmower_ilos_settles_after_each_turn() {
    for (pitch, heading) in LAWS {
        let what = format!("pitch {pitch}, heading {heading}");
        let t = torpedo_metrics(&with_laws("remus100_lawnmower_ilos.toml", pitch, heading));
        let p = t.path.expect("ILOS path metrics");
        assert!(
            (p.progress_m - p.path_length_m).abs() < 1e-9,
            "{what}: reached {} of {} m",
            p.progress_m,
            p.path_length_m
        );
        for l in &p.legs {
            let bound = if l.leg % 2 == 0 { 1.0 } else { 3.0 };
            assert!(
                l.settled_cross_track_max_m < bound,
                "{what}: leg {} settled at {} m, bound {bound} m",
                l.leg,
                l.settled_cross_track_max_m
            );
        }
        assert!(
            t.depth_error_max_m < 0.5,
            "{what}: depth {}",
            t.depth_error_max_m
        );
    }
    // Plain LOS (κ = 0) leaves the drift: the lanes' bound fails.
    let mut sc = scenario("remus100_lawnmower_ilos.toml");
    if let hmauv_scenarios::ControllerSpec::Torpedo(spec) = &mut sc.spec.controller
        && let hmauv_control::GuidanceSpec::Ilos { integral_gain, .. } = &mut spec.guidance
    {
        *integral_gain = 0.0;
    }
    let p = torpedo_metrics(&sc).path.expect("path");
    assert!(
        p.legs
            .iter()
            .step_by(2)
            .any(|l| l.settled_cross_track_max_m >= 1.0),
        "plain LOS settled every lane below 1 m: {:?}",
        p.legs
    );
}

/// A bad torpedo input is refused in one line naming the file and the key.
#[test]
fn val_torpedo_bad_input_names_the_file_and_key() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "controller.guidance={kind=\"ilos\", lookahead_m=0.0, acceptance_radius_m=10.0}",
            "controller.guidance.lookahead_m",
            "must be finite and > 0",
        ),
        (
            "controller.guidance={kind=\"ilos\", lookahead_m=-5.0, acceptance_radius_m=10.0}",
            "controller.guidance.lookahead_m",
            "must be finite and > 0",
        ),
        (
            "controller.rudder=\"tail\"",
            "controller.rudder",
            "does not have",
        ),
        (
            "allocation.allocator=\"exact\"",
            "allocation.allocator",
            "\"none\"",
        ),
        (
            "controller.heading={law=\"pid\", natural_frequency_rad_s=0.2}",
            "controller.heading.natural_frequency_rad_s",
            "negative derivative gain",
        ),
        (
            "controller.stern_planes=\"rudder\"",
            "controller.stern_planes",
            "same fin",
        ),
    ];
    for (set, key, why) in cases {
        let file = paths::scenario("remus100_lawnmower_ilos.toml");
        let err = Scenario::load_with(
            &file,
            &hmauv_model::Files::disk(),
            &Overrides::parse(None, &[set.to_owned()]).expect("override"),
        )
        .and_then(|sc| Setup::from_scenario(&sc).map(|_| ()))
        .expect_err(set)
        .to_string();
        assert!(
            err.contains("remus100_lawnmower_ilos.toml") && err.contains(key) && err.contains(why),
            "{set}: {err}"
        );
        assert!(!err.contains('\n'), "{set}: more than one line: {err}");
    }
}

/// A guidance leg of zero length is refused naming the waypoint.
#[test]
fn val_zero_length_leg_names_the_waypoint() {
    let text = std::fs::read_to_string(paths::scenario("remus100_lawnmower_ilos.toml"))
        .expect("bundled")
        .replace(
            "{ position_m = [200.0, 100.0, 10.0] },\n  { position_m = [0.0, 100.0, 10.0] },",
            "{ position_m = [200.0, 100.0, 10.0] },\n  { position_m = [200.0, 100.0, 10.5] },\n  { position_m = [0.0, 100.0, 10.0] },",
        )
        // The timed reference through a 0.5 m vertical leg overshoots the
        // surface; that guard is not what this test is about.
        .replace("max_speed = 10.0", "max_speed = 10.0\nallow_surface = true");
    let dir = paths::workspace_root().join("scenarios");
    let file = dir.join("zero_leg_in_memory.toml");
    let mut files = hmauv_model::Files::disk();
    files.insert(&file, text);
    let err = Scenario::load_with(&file, &files, &Overrides::default())
        .and_then(|sc| Setup::from_scenario(&sc).map(|_| ()))
        .expect_err("a zero-length leg")
        .to_string();
    assert!(
        err.contains("zero_leg_in_memory.toml")
            && err.contains("trajectory.waypoints[3].position_m")
            && err.contains("zero horizontal length"),
        "{err}"
    );
}

/// The facts the torpedo files' comments and descriptions state hold for
/// their own values: the lawnmower's three 200 m lanes 100 m apart at 10 m
/// depth, its 0.3 m/s current setting east and 1525 rpm; the steps' start
/// at 5 m, the depth step to 15 m at 20 s, the heading steps to 45° at 100 s
/// and −30° at 200 s. Would catch a file edited away from its comment.
#[test]
fn val_torpedo_files_state_their_own_numbers() {
    use hmauv_scenarios::{CurrentSpec, Trajectory, TrajectorySpec};
    let sc = scenario("remus100_lawnmower_ilos.toml");
    let Some(TrajectorySpec::Waypoints(w)) = &sc.spec.trajectory else {
        panic!("the lawnmower is a waypoint trajectory");
    };
    let p: Vec<[f64; 3]> = w.waypoints.iter().map(|x| x.position_m).collect();
    let legs = hmauv_control::Legs::new(p.clone()).expect("legs");
    let lengths: Vec<f64> = (0..legs.len()).map(|k| legs.length_m(k)).collect();
    assert_eq!(lengths, [200.0, 100.0, 200.0, 100.0, 200.0]);
    assert!(p.iter().all(|x| x[2].to_bits() == 10f64.to_bits()));
    assert_eq!(
        sc.spec.current,
        CurrentSpec::Constant {
            velocity_ned_m_s: [0.0, 0.3, 0.0]
        }
    );
    let hmauv_scenarios::ControllerSpec::Torpedo(t) = &sc.spec.controller else {
        panic!("a torpedo autopilot");
    };
    assert_eq!(t.rpm.to_bits(), 1525f64.to_bits());
    let s = setup(&scenario("remus100_depth_heading.toml"));
    let r = |t: f64| s.trajectory().reference(t).eta_d.0;
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(r(19.9)[2], 5.0) && close(r(21.0)[2], 15.0));
    assert!(close(r(99.9)[5], 0.0) && close(r(101.0)[5], 45f64.to_radians()));
    assert!(close(r(199.9)[5], 45f64.to_radians()) && close(r(201.0)[5], -30f64.to_radians()));
}

/// `hmauv vehicle faults` on the REMUS 100: losing the rudder loses yaw,
/// the stern planes pitch, the propeller surge, each keeping the other two
/// of the directions the layout steers (by hand: each steered direction
/// has exactly one actuator). Would catch a column of the wrong fin or a
/// lost direction judged on the uncontrolled rows.
#[test]
fn val_remus100_single_failures() {
    let out = crate::kit::cli::hmauv(&[
        "vehicle",
        "faults",
        paths::vehicle("remus100.toml").to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let rows: Vec<(String, String, String)> = doc["single_failures"]
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            let list = |k: &str| {
                r[k].as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_str().unwrap().to_owned())
                    .collect::<Vec<_>>()
                    .join(",")
            };
            (
                r["actuator"].as_str().unwrap().to_owned(),
                list("lost"),
                list("kept"),
            )
        })
        .collect();
    let want = [
        ("rudder", "yaw", "surge,pitch"),
        ("stern_planes", "pitch", "surge,yaw"),
        ("propeller", "surge", "pitch,yaw"),
    ];
    assert_eq!(rows.len(), 3);
    for ((a, l, k), (wa, wl, wk)) in rows.iter().zip(want) {
        assert_eq!((a.as_str(), l.as_str(), k.as_str()), (wa, wl, wk));
    }
}
