//! Open-loop thrust steps of the BlueROV2 Heavy (vehicles/bluerov2_heavy.toml):
//! constant thrusts through the general configuration matrix B, the
//! workspace's 6-DOF model (hmauv-model, RK4, h = 0.01 s, 20 s from rest).
//!
//! Checked two ways:
//!
//! * against an independent implementation of the published model in numpy
//!   (`bench/python/bluerov2_reference.py`, written from von Benzon et al.
//!   2022 and Fossen 2021, which also checks the vehicle file's numbers
//!   against the published table), to 1e-9 relative per group of state
//!   columns. Skipped, saying so, when python3 or numpy is missing — unless
//!   `HMAUV_REQUIRE_NUMPY=1`, which turns a skip into a failure;
//! * the steady states of the heave and yaw steps against hand
//!   computations from the damping law.

use std::path::{Path, PathBuf};
use std::process::Command;

use hmauv_alloc::Layout;
use hmauv_model::EulerDynamics;
use hmauv_model::FixedStep;
use hmauv_model::{BodyWrench, Vehicle, VehicleParams};
use hmauv_testkit::paths;
use nalgebra::{DVector, SVector, Vector6};

const H_S: f64 = 0.01;
const STEPS: u64 = 2000;
const LOG_EVERY: u64 = 10;

/// The experiment of the numpy script's docstring: thrusts t1..t8, N.
const CASES: [(&str, [f64; 8]); 3] = [
    ("surge", [2.0, 2.0, -2.0, -2.0, 0.0, 0.0, 0.0, 0.0]),
    ("heave", [0.0, 0.0, 0.0, 0.0, 5.0, 5.0, 5.0, 5.0]),
    ("yaw", [-2.0, 2.0, 2.0, -2.0, 0.0, 0.0, 0.0, 0.0]),
];

/// Rows (t, η, ν) of one run under constant thrusts.
fn run(vehicle: &Vehicle, layout: &Layout, thrust: &[f64; 8]) -> Vec<[f64; 13]> {
    let tau = layout.b() * DVector::from_column_slice(thrust);
    let sys = EulerDynamics {
        vehicle,
        tau: BodyWrench(Vector6::from_column_slice(tau.as_slice())),
        current: None,
    };
    let mut x = SVector::<f64, 12>::zeros();
    let row = |t: f64, x: &SVector<f64, 12>| {
        let mut r = [0.0; 13];
        r[0] = t;
        r[1..].copy_from_slice(x.as_slice());
        r
    };
    let mut rows = vec![row(0.0, &x)];
    for k in 0..STEPS {
        let t = k as f64 * H_S;
        x = FixedStep::Rk4
            .step(&sys, t, H_S, &x)
            .expect("no pitch singularity");
        if (k + 1) % LOG_EVERY == 0 {
            rows.push(row((k + 1) as f64 * H_S, &x));
        }
    }
    rows
}

fn all_runs() -> Vec<(&'static str, Vec<[f64; 13]>)> {
    let path = paths::vehicle("bluerov2_heavy.toml");
    let vehicle = Vehicle::load(&path).expect("the BlueROV2 file is a valid vehicle");
    let params = VehicleParams::load(&path).unwrap();
    let layout = Layout::from_vehicle(&params, "bluerov2_heavy.toml").unwrap();
    CASES
        .iter()
        .map(|(name, thrust)| (*name, run(&vehicle, &layout, thrust)))
        .collect()
}

/// Steady heave under 4 × 5 N up: (W − B) − 20 N = −(33 |w| + 190 w²) sign w
/// (Z_w and Z_w|w| of the file), w < 0:
/// |w| = (−33 + √(33² + 4·190·F)) / (2·190), F = 20 − (W − B) N. Steady yaw
/// under N = 4 · 2 N · (0.156 + 0.111)/√2 m: N_r = 0, so 1.5 r² = N. After
/// 20 s (≥ 70 time constants M/(∂D/∂ν)) the state is at its steady value
/// to rounding; 1e-9 relative.
#[test]
fn val_bluerov2_steady_heave_and_yaw_by_hand() {
    let runs = all_runs();
    let last = |name: &str| {
        *runs
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap()
            .1
            .last()
            .unwrap()
    };
    let net_weight = 13.5 * 9.82 - 1000.0 * 9.82 * 0.0134;
    let f = 20.0 - net_weight;
    let w_hand = -(-33.0 + (33.0f64 * 33.0 + 4.0 * 190.0 * f).sqrt()) / (2.0 * 190.0);
    let heave = last("heave");
    assert!(
        ((heave[9] - w_hand) / w_hand).abs() < 1e-9,
        "w = {}, hand {w_hand}",
        heave[9]
    );
    for (k, name) in [(7, "u"), (8, "v"), (10, "p"), (11, "q"), (12, "r")] {
        assert!(heave[k].abs() < 1e-12, "heave: {name} = {}", heave[k]);
    }
    let n = 4.0 * 2.0 * (0.156 + 0.111) / 2f64.sqrt();
    let r_hand = (n / 1.5f64).sqrt();
    let yaw = last("yaw");
    assert!(
        ((yaw[12] - r_hand) / r_hand).abs() < 1e-9,
        "r = {}, hand {r_hand}",
        yaw[12]
    );
}

/// Where the check cannot run: a failure when it is required, else a
/// printed skip.
fn skip(why: &str) {
    let required = std::env::var("HMAUV_REQUIRE_NUMPY").is_ok_and(|v| v == "1");
    assert!(
        !required,
        "HMAUV_REQUIRE_NUMPY=1 but the BlueROV2 numpy check cannot run: {why}"
    );
    println!("SKIPPED: BlueROV2 numpy check: {why}");
}

fn write_csv(path: &Path, runs: &[(&str, Vec<[f64; 13]>)]) {
    let mut text = String::from("case,t,x,y,z,phi,theta,psi,u,v,w,p,q,r\n");
    for (name, rows) in runs {
        for r in rows {
            text.push_str(name);
            for v in r {
                // `{:?}` is the shortest round-trip form: read back exactly.
                text.push_str(&format!(",{v:?}"));
            }
            text.push('\n');
        }
    }
    std::fs::write(path, text).expect("write the Rust CSV");
}

#[test]
fn val_bluerov2_steps_agree_with_the_numpy_reference() {
    let runs = all_runs();
    let csv: PathBuf =
        std::env::temp_dir().join(format!("hmauv-bluerov2-steps-{}.csv", std::process::id()));
    write_csv(&csv, &runs);
    let root = paths::workspace_root();
    let out = Command::new("python3")
        .arg(root.join("bench/python/bluerov2_reference.py"))
        .arg("--compare")
        .arg(&csv)
        .arg("--vehicle")
        .arg(paths::vehicle("bluerov2_heavy.toml"))
        .args(["--rtol", "1e-9"])
        .output();
    let _ = std::fs::remove_file(&csv);
    let out = match out {
        Ok(o) => o,
        Err(e) => {
            skip(&format!("no python3 ({e})"));
            return;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    if stdout.contains("SKIPPED") {
        skip(stdout.trim());
        return;
    }
    assert!(
        out.status.success(),
        "Rust and numpy disagree:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("PASS"), "{stdout}");
}
