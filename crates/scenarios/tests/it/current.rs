//! Ocean currents.

use hmauv_model::Dof;
use std::path::Path;

use hmauv_scenarios::Scenario;
use hmauv_scenarios::{CurrentProcess, CurrentSpec};
use hmauv_scenarios::{Setup, run};

/// The exact discretisation of V̇ + μ(V − V̄) = w has the stationary
/// variance σ²/(2μ) (Ornstein–Uhlenbeck). 200 000 samples at T = 0.1 s with
/// μT = 0.01 have ≈ 1000 independent blocks, so the sample variance is
/// within ~5 % (1σ); asserted within 20 %. The mean stays at V̄ to
/// 4·σ_stationary/√1000. The clamp is never reached here.
#[test]
fn val_gauss_markov_statistics() {
    let (mean, mu, sigma) = (1.0, 0.1, 0.02);
    let mut p = CurrentProcess::new(CurrentSpec::GaussMarkov {
        mean_speed_m_s: mean,
        direction_rad: 0.0,
        mu_per_s: mu,
        sigma,
        max_speed_m_s: 10.0,
        seed: 11,
    });
    let n = 200_000;
    let mut xs = Vec::with_capacity(n);
    for _ in 0..n {
        xs.push(p.next(0.1).unwrap().velocity_ned_m_s.xyz[0]);
    }
    let m = xs.iter().sum::<f64>() / n as f64;
    let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n as f64;
    let expected = sigma * sigma / (2.0 * mu);
    assert!(
        (var / expected - 1.0).abs() < 0.2,
        "variance {var} vs {expected}"
    );
    assert!(
        (m - mean).abs() < 4.0 * expected.sqrt() / 1000f64.sqrt(),
        "mean {m}"
    );
}

/// Station keeping against a constant 0.2 m/s current: the integral action
/// removes the steady offset; after the transient (t ≥ 20 s) the position
/// error stays below 1 cm.
#[test]
fn val_station_keeping_rejects_constant_current() {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/station_keeping_current.toml");
    let sc = Scenario::load(&p).unwrap();
    let setup = Setup::from_scenario(&sc).unwrap();
    let r = run(&setup, None).unwrap();
    assert!(
        r.metrics.translational_rms_max_m() < 0.01,
        "{}",
        r.metrics.translational_rms_max_m()
    );
    // Without the current the same controller holds trivially; with it the
    // thrusters must work: the vehicle really feels the current.
    assert!(r.mean_wrench_residual.is_finite());
    let mut sc0 = sc.clone();
    sc0.spec.current = CurrentSpec::None;
    let s0 = Setup::from_scenario(&sc0).unwrap();
    let r0 = run(&s0, None).unwrap();
    assert!(r.metrics.whole[Dof::X].max_abs > 10.0 * r0.metrics.whole[Dof::X].max_abs.max(1e-9));
}
