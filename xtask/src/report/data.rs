//! The report's data: every closed-loop run, open-loop check, sweep and
//! sensitivity point, collected once into a typed [`ReportData`] that the
//! section modules only read. This is the one place of the report that
//! starts simulations (through `runs`, `checks` and `robustness`).

use hmauv_model::Dof;
use std::path::Path;

use hmauv_alloc::{Layout, ResidualStats};
use hmauv_model::VehicleParams;
use hmauv_scenarios::RunResult;

use super::conditions::conditions;
use super::metrics::{rot_nrmse, trans_rms};
use super::types::ReportError;
use crate::checks::{self, Controllability, EnergyDrift, LabelSwap};
use crate::format::{pct, sig};
use crate::grid::{self, ConfigRun};
use crate::runs::{self, RunRecord, STEP_AMPLITUDE, VEHICLE};
use crate::sensitivity::{self, SensPoint};
use crate::study::{self, CaseResult};

/// Everything the report shows, before any formatting.
#[derive(Debug, Clone)]
pub struct ReportData {
    /// The spiral configurations ([`runs::ablation_specs`] order).
    pub ablations: Vec<RunRecord>,
    /// The per-DOF steps of claim 1, x … ψ.
    pub steps: Vec<RunRecord>,
    /// Energy drift of the printed C_RB and of explicit Euler.
    pub energy: EnergyDrift,
    /// The swapped J labels of Eq. 4/6.
    pub swap: LabelSwap,
    /// Residual statistics per allocator name.
    pub alloc: Vec<(&'static str, ResidualStats)>,
    /// Rank and conditioning of B.
    pub ctrl: Controllability,
    /// The vehicle's parameters.
    pub params: VehicleParams,
    /// The vehicle's thruster layout.
    pub layout: Layout,
    /// The vehicle file as written (reproduced in the appendix).
    pub vehicle_text: String,
    /// The robustness study, read from its committed results after the
    /// spot check ([`study::cases`] order).
    pub study: Vec<CaseResult>,
    /// The sensitivity points ([`sensitivity::sensitivity`] order).
    pub sens: Vec<SensPoint>,
    /// The verdict grid's runs ([`grid::configs`] order).
    pub grid: Vec<ConfigRun>,
    /// The HM-AUV and the BlueROV2 Heavy on the spiral (section 6).
    pub fleet: Vec<crate::fleet::FleetRun>,
    /// The BlueROV2's fleet files flown again at the ±30.4 N of von Benzon
    /// et al. (2022), one per pairing.
    pub fleet_limited: Vec<crate::fleet::FleetRun>,
    /// Every controller on the truth and on the navigation filter's
    /// estimate (section "On what the vehicle knows").
    pub knows: crate::navigation::Knows,
    /// Each vehicle with one thruster lost at a time (section "When a
    /// thruster fails").
    pub faults: Vec<crate::faults::VehicleFaults>,
    /// The REMUS 100's runs and sweeps (`crate::torpedo`).
    pub torpedo: crate::torpedo::Torpedo,
}

impl ReportData {
    /// The run with this id (ablation or step).
    pub fn run(&self, id: &str) -> Option<&RunRecord> {
        self.ablations
            .iter()
            .chain(&self.steps)
            .find(|r| r.spec.id == id)
    }
    /// The spiral's ω of the run with this id, rad/s (`None` when it flies
    /// no spiral).
    pub fn spiral_omega_rad_s(&self, id: &str) -> Option<f64> {
        match self.run(id)?.scenario.as_ref()?.trajectory.as_ref()? {
            hmauv_scenarios::TrajectorySpec::LogSpiral(l) => Some(l.omega_rad_s),
            _ => None,
        }
    }
    /// The grid run of the baseline's configuration: from rest, pole
    /// placement, the baseline's ω.
    pub fn baseline_grid_run(&self) -> Option<&ConfigRun> {
        let omega = self.spiral_omega_rad_s("baseline")?;
        self.grid.iter().find(|r| {
            r.config.start == crate::grid::Start::AtRest
                && r.config.gains == crate::grid::Gains::PolePlacement
                && r.spiral
                    .is_some_and(|s| (s.omega_rad_s - omega).abs() < 1e-12)
        })
    }
    /// The baseline's ω as written in the text (`π/10`), or "?" when the
    /// baseline flies no spiral.
    pub fn baseline_omega_name(&self) -> String {
        self.spiral_omega_rad_s("baseline")
            .map_or_else(|| "?".into(), crate::format::omega_name)
    }
    /// The result of the run with this id, if it finished.
    pub fn res(&self, id: &str) -> Option<&RunResult> {
        self.run(id).and_then(RunRecord::result)
    }
    /// Why the run with this id has no result, for a table cell.
    pub fn failure(&self, id: &str) -> String {
        match self.run(id).map(|r| &r.outcome) {
            Some(runs::Outcome::Failed(m)) => format!("run `{id}` failed: {m}"),
            _ => format!("run `{id}` missing"),
        }
    }
    /// The residual statistics of the allocator with this name.
    pub fn alloc_stat(&self, name: &str) -> Option<&ResidualStats> {
        self.alloc.iter().find(|(n, _)| *n == name).map(|(_, s)| s)
    }
    /// The baseline scenario's conditions (see [`conditions`]).
    pub fn baseline_conditions(&self) -> String {
        self.run("baseline")
            .and_then(|r| r.scenario.as_ref())
            .map(conditions)
            .unwrap_or_default()
    }
    /// The baseline's metric window start (its transient), s; NaN without a
    /// baseline result.
    pub fn transient_s(&self) -> f64 {
        self.res("baseline")
            .map_or(f64::NAN, |r| r.metrics.transient_s)
    }
    /// The study's sweep of controller `controller` (an index into
    /// [`study::CONTROLLERS`]) under `condition`.
    pub fn sweep_of(&self, controller: usize, condition: &study::Condition) -> Option<&CaseResult> {
        self.study.iter().find(|c| {
            c.case.controller == study::CONTROLLERS[controller] && c.case.condition == *condition
        })
    }

    /// The nominal servo rate limit, rad/s: the smallest of the vehicle's
    /// servos (the sensitivity scales them all); NaN without servos.
    pub fn nominal_tilt_rate_rad_s(&self) -> f64 {
        self.layout
            .thrusters()
            .iter()
            .filter_map(|t| t.servo())
            .map(|s| s.tilt_rate_max_rad_s)
            .fold(f64::NAN, f64::min)
    }

    /// The nominal thrust limit, N: the largest |thrust| any thruster of
    /// the vehicle may give (the sensitivity scales it).
    pub fn nominal_thrust_limit_n(&self) -> f64 {
        self.layout
            .thrusters()
            .iter()
            .map(|t| t.thrust_max_n().max(-t.thrust_min_n()))
            .fold(0.0, f64::max)
    }
}

/// Runs everything the report needs. `progress` receives a line per stage
/// and per run.
pub fn collect(
    root: &Path,
    progress: &(dyn Fn(&str) + Sync),
    mode: super::StudyMode,
) -> Result<ReportData, ReportError> {
    let vpath = root.join(VEHICLE);
    let vehicle_text =
        std::fs::read_to_string(&vpath).map_err(|source| ReportError::ReadVehicle {
            path: vpath.clone(),
            source,
        })?;
    let params = VehicleParams::load(&vpath)?;
    let layout = Layout::from_vehicle(&params, VEHICLE)?;

    // The nominal runs and checks and the robustness sweeps run side by side
    // (the checks are serial; the sweeps fill the other core meanwhile).
    let (nominal, (sweeps, (sens, grid))) = rayon::join(
        || -> Result<_, ReportError> {
            let abl_specs = runs::ablation_specs();
            let step_specs = runs::step_specs();
            progress(&format!(
                "running {} spiral configurations and {} step responses (in parallel)",
                abl_specs.len(),
                step_specs.len()
            ));
            let mut all_specs = abl_specs.clone();
            all_specs.extend(step_specs.iter().cloned());
            let mut all = runs::run_all(root, &all_specs);
            let steps = all.split_off(abl_specs.len());
            let ablations = all;
            for r in ablations.iter().chain(&steps) {
                let status = match &r.outcome {
                    runs::Outcome::Done(res) if r.spec.group == "step" => {
                        let i = Dof::ALL[steps
                            .iter()
                            .position(|s| s.spec.id == r.spec.id)
                            .unwrap_or(0)];
                        let e = res.metrics.after_transient[i].max_abs;
                        format!(
                            "stepped DOF max |e| after 10 s: {} ({} of the step)",
                            sig(e, 3),
                            pct(e / STEP_AMPLITUDE[i])
                        )
                    }
                    runs::Outcome::Done(res) => format!(
                        "rot NRMSE {}, trans RMS {} m",
                        pct(rot_nrmse(res)),
                        sig(trans_rms(res), 3)
                    ),
                    runs::Outcome::Failed(m) => format!("FAILED: {m}"),
                };
                progress(&format!("  {:<28} {status}", r.spec.id));
            }
            progress(
                "open-loop checks: energy drift (Eq. 10, 21), J labels (Eq. 4/6), allocation residuals (Eq. 17–20)",
            );
            let energy = checks::energy_drift(root)?;
            let spiral = ablations
                .iter()
                .find(|r| r.spec.id == "baseline")
                .and_then(|r| r.scenario.as_ref())
                .and_then(|s| s.trajectory.clone())
                .ok_or(ReportError::NoBaselineTrajectory)?;
            let swap = checks::label_swap(&spiral);
            let alloc = checks::alloc_stats(&layout)?;
            let ctrl = checks::controllability(&layout);
            progress("two vehicles on the spiral: the HM-AUV and the BlueROV2 Heavy");
            let fleet = crate::fleet::run_fleet(root)?;
            progress(&format!(
                "what the vehicle knows: {} spiral files on the truth and on the estimate",
                crate::navigation::files().len()
            ));
            let knows = crate::navigation::run_knows(root)?;
            progress(
                "when a thruster fails: each thruster of each vehicle lost in turn, and the fault sweeps",
            );
            let faults = crate::faults::run_faults(root).map_err(ReportError::Faults)?;
            progress(
                "a torpedo AUV: the REMUS 100's scenarios under each pairing of the laws, and its sweep under both heading laws",
            );
            let torpedo = crate::torpedo::run_torpedo(root).map_err(ReportError::Torpedo)?;
            Ok((
                ablations,
                steps,
                energy,
                swap,
                alloc,
                ctrl,
                fleet,
                (knows, faults, torpedo),
            ))
        },
        || {
            progress(&format!(
                "robustness: the committed study ({} sweeps in {}, re-running runs 0..{} of each) and {} sensitivity runs (in parallel)",
                study::cases().len(),
                study::STUDY_DIR,
                study::SPOT_CHECK_RUNS,
                sensitivity::BANDWIDTHS.len()
                    + sensitivity::THRUST_SCALES.len()
                    + sensitivity::TILT_RATE_SCALES.len()
            ));
            let sweeps = match mode {
                super::StudyMode::Load => study::load_study(root),
                super::StudyMode::Omit => Ok(Vec::new()),
            };
            if let Ok(cases) = &sweeps {
                for s in cases {
                    progress(&format!(
                        "  {:<28} {}",
                        s.case.name(),
                        hmauv_scenarios::pass_rate_text(&s.summary)
                    ));
                }
            }
            let sens = sensitivity::sensitivity(root);
            progress(&format!(
                "verdict grid: {} configurations (ω × start × gains), one run each",
                grid::configs().len()
            ));
            let grid = grid::run_grid(root);
            (sweeps, (sens, grid))
        },
    );
    let (
        ablations,
        steps,
        energy,
        swap,
        alloc,
        ctrl,
        (fleet, fleet_limited),
        (knows, faults, torpedo),
    ) = nominal?;
    let study = sweeps?;
    Ok(ReportData {
        ablations,
        steps,
        energy,
        swap,
        alloc,
        ctrl,
        params,
        layout,
        vehicle_text,
        study,
        sens,
        grid,
        fleet,
        fleet_limited,
        knows,
        faults,
        torpedo,
    })
}
