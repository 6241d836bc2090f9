//! Your controller on your trajectory, on the bundled vehicle: `cargo run --release -p hmauv-scenarios --example custom_mission`.
use hmauv_control::{ControlError::Singularity as Singular, *};
use hmauv_model::{BodyWrench, NedGeneralizedForce as Force, NedPose, NedPoseAccel, NedPoseRate};
use hmauv_scenarios::ControllerBox;
use hmauv_scenarios::{Scenario, Setup, Trajectory, TrajectorySpec};
use nalgebra::Vector6 as V6;
/// A 3 m circle at 2 m depth in 60 s, nose along the path.
struct Circle;
impl Trajectory for Circle {
    fn reference(&self, t: f64) -> Reference {
        let (r, w) = (3.0, std::f64::consts::TAU / 60.0);
        let ((s, c), psi) = ((w * t).sin_cos(), w * t + std::f64::consts::FRAC_PI_2);
        Reference {
            eta_d: NedPose(V6::new(r * c, r * s, 2.0, 0.0, 0.0, psi)),
            eta_d_dot: NedPoseRate(V6::new(-r * w * s, r * w * c, 0.0, 0.0, 0.0, w)),
            eta_d_ddot: NedPoseAccel(V6::new(-r * w * w * c, -r * w * w * s, 0.0, 0.0, 0.0, 0.0)),
        }
    }
}
/// Earth-frame PD mapped to the body: τ = J(η)ᵀ K_p (e + T_d ė), T_d = 1.5 s.
#[derive(Debug, Clone)]
struct Pd;
const KP: [f64; 6] = [40.0, 40.0, 40.0, 8.0, 8.0, 8.0];
type Out = Result<BodyWrench, ControlError>;
impl Controller for Pd {
    fn name(&self) -> &str {
        "pd"
    }
    fn reset(&mut self) {}
    fn update(&mut self, t_s: f64, _: f64, r: &Reference, m: &Measurement) -> Out {
        let j = m.jacobian().map_err(|source| Singular { t_s, source })?;
        let e = Pid::pose_error(r, m);
        let e_dot = r.eta_d_dot.0 - j.pose_rate(m.nu()).0;
        let f = V6::from(KP).component_mul(&(e + 1.5 * e_dot));
        Ok(j.body_wrench(&Force(f)))
    }
}
pub(crate) fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spiral.toml");
    let base = Setup::from_scenario(&Scenario::load(&file)?)?;
    let mut pilot = base.autopilot().clone(); // the scenario's allocator, our controller
    *pilot.controller_mut() = ControllerBox::custom(Pd);
    let (plant, s) = (base.plant().clone(), base.simulation().clone());
    let setup = Setup::new(plant, pilot, TrajectorySpec::custom(Circle), s, 60.0, 10.0)?;
    let m = hmauv_scenarios::run(&setup, None)?.metrics;
    let (pos, rot) = (m.translational_rms_max_m(), m.rotational_nrmse_range_max());
    println!("position RMS max {pos:.4} m, rotational NRMSE max {rot:.4}");
    Ok(())
}
