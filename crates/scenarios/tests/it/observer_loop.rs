//! The disturbance observer in the closed loop, a scenario's `model_vehicle`
//! (the model the autopilot believes, apart from the plant), the
//! authority-based anti-windup's limits, and the checks of the new
//! scenario fields.

use std::path::Path;

use hmauv_alloc::{Allocator, Exact, Layout};
use hmauv_scenarios::axis_authority;
use hmauv_scenarios::{EulerLoop, Scenario, Setup};
use hmauv_testkit::paths;
use nalgebra::Vector3;

/// A fresh folder for this test's files (under the system's temporary
/// folder, named by the process and the test).
fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hmauv-observer-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// hm_auv.toml with the CG moved to `cg_m` and the CB kept at the origin
/// (the vehicle file puts the CB at the CG when it is not given).
fn offset_vehicle(dir: &Path, cg_m: [f64; 3]) -> std::path::PathBuf {
    let text = std::fs::read_to_string(paths::vehicle("hm_auv.toml")).unwrap();
    let cg = format!("cg_m = [{:?}, {:?}, {:?}]", cg_m[0], cg_m[1], cg_m[2]);
    let text = text.replacen("cg_m = [0.0, 0.0, 0.0]", &cg, 1).replacen(
        "gravity_m_s2 = 9.81",
        "gravity_m_s2 = 9.81\ncb_m = [0.0, 0.0, 0.0]",
        1,
    );
    assert!(text.contains(&cg) && text.contains("cb_m = [0.0, 0.0, 0.0]"));
    let path = dir.join("offset.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Station keeping at 5 m depth for 20 s on the plant `vehicle`, the
/// autopilot believing `model_vehicle`, with a PD law (K_i = 0, so that
/// nothing but the observer can remove a steady error), no thrusters (the
/// demanded wrench is applied as it is), and `observer` as the
/// `[observer]` table's body.
fn station_keeping(vehicle: &Path, model_vehicle: &Path, observer: &str) -> Scenario {
    let text = format!(
        r#"
[scenario]
name = "observer_check"
vehicle = "{}"
model_vehicle = "{}"
duration_s = 20.0
transient_s = 10.0

[trajectory]
kind = "station_keeping"
pose = [0.0, 0.0, 5.0, 0.0, 0.0, 0.0]

[simulation]
integrator = "rk4"
dt_s = 0.001
control_period_s = 0.01

[controller]
kind = "pid"
gains = {{ source = "explicit", kp = [50.0, 50.0, 50.0, 20.0, 20.0, 20.0], ki = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], kd = [40.0, 40.0, 40.0, 4.0, 4.0, 4.0] }}

[allocation]
allocator = "none"
{observer}
"#,
        vehicle.display(),
        model_vehicle.display()
    );
    Scenario::from_toml_str(&text, "<observer_check>", Path::new(".")).unwrap()
}

/// Runs the scenario to its end; returns the final roll error (rad) and the
/// observer's final estimate (X Y Z K M N) with the final attitude's "down"
/// vector in the body frame.
fn fly(sc: &Scenario) -> (f64, Option<[f64; 6]>, Vector3<f64>) {
    let setup = Setup::from_scenario(sc).unwrap();
    let mut cl = EulerLoop::new(&setup).unwrap();
    while !cl.is_done() {
        cl.step().unwrap();
    }
    let m = cl.measurement();
    let att = m.eta().attitude();
    let (sf, cf) = att.roll_rad.sin_cos();
    let (st, ct) = att.pitch_rad.sin_cos();
    let down = Vector3::new(-st, ct * sf, ct * cf);
    let estimate = cl
        .disturbance_estimate()
        .map(|d| std::array::from_fn(|i| d.0[i]));
    (att.roll_rad, estimate, down)
}

#[test]
fn val_observer_estimates_and_cancels_an_unmodelled_cg_offset() {
    let dir = tmpdir("cancels");
    let cg = [0.0, 0.004, -0.003];
    let plant = offset_vehicle(&dir, cg);
    let model = paths::vehicle("hm_auv.toml");
    // The plant's restoring moment differs from the model's by the CG's
    // lever on the weight: d = r_G × (W d_body) (Fossen 2021 Eq. 4.6; the
    // model has r_G = 0 and both have r_B = 0).
    let weight_n = 21.467549799530254 * 9.81;
    let without = station_keeping(&plant, &model, "");
    let (roll_without, none, _) = fly(&without);
    assert!(none.is_none());
    // A PD law holds the roll where K_p φ balances the moment
    // W (y_G cos φ − z_G sin φ): φ ≈ y_G W / K_p,φ = 0.042 rad, plus 3 % from
    // the z_G term at that roll.
    let expected = cg[1] * weight_n / 20.0;
    assert!(
        (roll_without - expected).abs() < 0.05 * expected.abs(),
        "roll {roll_without} vs {expected}"
    );
    let with = station_keeping(
        &plant,
        &model,
        "[observer]\nbandwidth_rad_s = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]",
    );
    let (roll_with, estimate, down) = fly(&with);
    let estimate = estimate.expect("an observer");
    let d = Vector3::new(cg[0], cg[1], cg[2]).cross(&(down * weight_n));
    // After 20 s = 100 time constants the estimate has converged (e^-100);
    // what remains is the trapezoid's h²/12·n̈ on a state at rest and
    // rounding, far below 1e-6 N·m of a 0.84 N·m moment.
    for i in 0..3 {
        assert!(
            (estimate[3 + i] - d[i]).abs() < 1e-6,
            "moment {i}: estimate {} vs r_G × W d = {}",
            estimate[3 + i],
            d[i]
        );
    }
    // The forces are the same on both (W = B, and r_G moves no force).
    for (i, &f) in estimate.iter().take(3).enumerate() {
        assert!(f.abs() < 1e-6, "force {i}: {f}");
    }
    // With the estimate subtracted the PD law keeps no steady roll error.
    assert!(
        roll_with.abs() < 1e-6,
        "roll with the observer {roll_with} (without: {roll_without})"
    );
}

#[test]
fn val_model_vehicle_is_the_autopilots_and_is_checked() {
    let dir = tmpdir("model");
    let plant = offset_vehicle(&dir, [0.0, 0.004, -0.003]);
    // The plant's own file as the model: the offset is modelled, the
    // observer sees (next to) nothing.
    let modelled = station_keeping(
        &plant,
        &plant,
        "[observer]\nbandwidth_rad_s = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]",
    );
    let (_, estimate, _) = fly(&modelled);
    assert!(
        estimate.unwrap().iter().all(|d| d.abs() < 1e-6),
        "{estimate:?}"
    );
    // A model file that is not there is named in the error.
    let missing = dir.join("no_such_vehicle.toml");
    let sc = station_keeping(&plant, &missing, "");
    let err = Setup::from_scenario(&sc).unwrap_err().to_string();
    assert!(err.contains("no_such_vehicle.toml"), "{err}");
}

#[test]
fn val_authority_is_the_largest_allocatable_axis_wrench() {
    // a_i e_i allocated exactly puts the busiest thruster at its limit, and
    // a little more needs more than any thruster has: a_i is the largest
    // pure wrench along axis i within the thrust limits.
    let layout = Layout::hm_auv();
    let a = axis_authority(&layout);
    let mut exact = Exact::new(layout.clone()).unwrap();
    let limit = layout.thrusters()[0].thrust_max_n();
    let mut peak = |scale: f64, i: usize| {
        let mut tau = hmauv_model::BodyWrench::zeros();
        tau.0[i] = scale * a[i];
        let al = exact.allocate(&tau, &[0.0; 3]).unwrap();
        al.thrust_n.iter().map(|f| f.abs()).fold(0.0, f64::max)
    };
    for (i, &ai) in a.iter().enumerate() {
        assert!(ai.is_finite() && ai > 0.0, "{i}: {ai}");
        let at = peak(1.0, i);
        assert!((at - limit).abs() <= 1e-12 * limit, "{i}: {at} N at a_i");
        assert!(peak(1.001, i) > limit, "{i}");
    }
}

/// The scenario `base` (a bundled file) with `edit` applied to its text,
/// loaded from the scenarios folder (for its relative paths).
fn edited(base: &str, edit: impl FnOnce(String) -> String) -> Result<Scenario, String> {
    let path = paths::scenario(base);
    let text = edit(std::fs::read_to_string(&path).unwrap());
    Scenario::from_toml_str(&text, "<edited>", path.parent().unwrap()).map_err(|e| e.to_string())
}

#[test]
fn val_new_fields_are_checked_naming_the_field() {
    let aw = "anti_windup = \"authority\"";
    let clamp_without_limit = edited("spiral_tuned.toml", |t| {
        t.replace(aw, "anti_windup = \"clamp\"")
    })
    .unwrap_err();
    assert!(
        clamp_without_limit.contains("controller.integral_limit"),
        "{clamp_without_limit}"
    );
    let both = edited("spiral_tuned.toml", |t| {
        t.replace(
            aw,
            "anti_windup = \"authority\"\nintegral_limit = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
        )
    })
    .unwrap_err();
    assert!(both.contains("controller.integral_limit"), "{both}");
    let no_thrusters = edited("spiral_tuned.toml", |t| {
        t.replace("allocator = \"constrained\"", "allocator = \"none\"")
    })
    .unwrap_err();
    assert!(
        no_thrusters.contains("controller.anti_windup"),
        "{no_thrusters}"
    );
    let bad_bandwidth = edited("spiral_tuned_observer.toml", |t| {
        t.replace(
            "bandwidth_rad_s = [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]",
            "bandwidth_rad_s = [10.0, 10.0, 0.0, 10.0, 10.0, 10.0]",
        )
    })
    .unwrap_err();
    assert!(
        bad_bandwidth.contains("observer.bandwidth_rad_s[2]"),
        "{bad_bandwidth}"
    );
    let margin = edited("spiral_sliding_mode.toml", |t| {
        t.replace("margin = 1.25", "margin = 0.5")
    })
    .unwrap_err();
    assert!(
        margin.contains("controller.switching_bound.margin"),
        "{margin}"
    );
}

/// The tuned PID + observer spiral for `duration_s`, the observer told
/// `input`, on the plant with every thruster's time constant scaled by
/// `lag`: the observer's estimates every control period.
fn estimates_on_the_spiral(
    input: hmauv_scenarios::ObserverInput,
    lag: f64,
    duration_s: f64,
) -> Vec<[f64; 6]> {
    let mut sc = crate::kit::load::scenario("spiral_tuned_observer.toml");
    sc.spec.scenario.set_duration(duration_s);
    sc.spec.observer.as_mut().expect("an observer").wrench_input = input;
    let nominal = Setup::from_scenario(&sc).unwrap();
    let plant = nominal
        .plant()
        .perturbed(&hmauv_scenarios::PlantPerturbation {
            time_constant_scale: hmauv_scenarios::ThrusterScales::uniform(lag),
            ..hmauv_scenarios::PlantPerturbation::NONE
        })
        .unwrap();
    let setup = nominal.with_plant(plant).unwrap();
    let mut cl = EulerLoop::new(&setup).unwrap();
    let mut out = Vec::new();
    while !cl.is_done() {
        cl.step().unwrap();
        out.push(cl.disturbance_estimate().expect("an observer").0.into());
    }
    out
}

/// On the nominal plant the autopilot's prediction of its thrusters is
/// what they deliver, bit for bit: the default input (`model`) and thrust
/// feedback give the same estimates. Catches a prediction that drifts from
/// the actuator model it copies (another step order, another layout).
#[test]
fn val_observer_inputs_agree_on_the_nominal_thrusters() {
    use hmauv_scenarios::ObserverInput;
    let model = estimates_on_the_spiral(ObserverInput::Model, 1.0, 3.0);
    let feedback = estimates_on_the_spiral(ObserverInput::ThrustFeedback, 1.0, 3.0);
    assert_eq!(model.len(), 300);
    assert!(
        model == feedback,
        "the two inputs differ on the nominal plant"
    );
}

/// Thrusters three times slower than the autopilot believes: told its own
/// prediction (the default), the observer sees the thrust lag it did not
/// model as a disturbance; told the delivered wrench (thrust feedback), it
/// does not, since the vehicle is the nominal one. Measured over the first
/// 3 s of the spiral: the largest |d̂| component is 22.0 N or N·m with the
/// prediction and 0.053 with thrust feedback (what remains is the period
/// mean against the observer's trapezoid); asserted at a ratio of 10.
/// Catches a default input that reads the plant's thrusters.
#[test]
fn val_default_observer_input_sees_unmodelled_thruster_lag() {
    use hmauv_scenarios::ObserverInput;
    let peak = |v: &[[f64; 6]]| {
        v.iter()
            .flat_map(|d| d.iter().map(|x| x.abs()))
            .fold(0.0, f64::max)
    };
    let model = peak(&estimates_on_the_spiral(ObserverInput::Model, 3.0, 3.0));
    let feedback = peak(&estimates_on_the_spiral(
        ObserverInput::ThrustFeedback,
        3.0,
        3.0,
    ));
    eprintln!("largest |d̂|: model {model}, thrust feedback {feedback}");
    assert!(
        model > 10.0 * feedback,
        "model {model}, feedback {feedback}"
    );
}
