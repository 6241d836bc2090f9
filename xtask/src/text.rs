//! Assembles REPORT.md, the CSV tables, the figures and the snapshot text
//! from the runs and checks.

use std::fmt::Write as _;
use std::path::Path;

use hmauv_alloc::{ResidualStats, THRUSTER_NAMES, ThrusterLayout};
use hmauv_model::VehicleParams;
use hmauv_scenarios::config::ScenarioFile;
use hmauv_scenarios::metrics::DOF_NAMES;
use hmauv_scenarios::{DofMetrics, RunResult, TrajectorySpec};

use crate::checks::{self, Controllability, EnergyDrift, LabelSwap};
use crate::format::{DEG_PER_RAD as DEG, cell, csv_line, omega_name, pct, sig, snake, snap};
use crate::plots::{self, AblationFigure, ActuatorFigure, Bar, DofFigure, TrajectoryFigure};
use crate::robustness::{
    self, HistogramFigure, SensKind, SensPoint, SensitivityFigure, SweepResult,
};
use crate::runs::{self, RunRecord, STEP_AMPLITUDE};
use crate::thresholds::{CLAIM_THRESHOLD as ROT_BOUND, STEP_TOL, ZERO_DEVIATION_M};
use crate::{REPORT_COMMAND, Report, ReportError, ReportFile};

/// Short conditions of a run: controller, allocation, actuators,
/// integrator, step, attitude state, ω, current.
pub fn conditions(s: &ScenarioFile) -> String {
    let omega = match &s.trajectory {
        Some(TrajectorySpec::LogSpiral(l)) => format!("ω = {}", omega_name(l.omega_rad_s)),
        Some(TrajectorySpec::Step(st)) => format!(
            "step of {} by {}",
            DOF_NAMES[st.dof.min(5)],
            sig(st.amplitude, 3)
        ),
        Some(_) => "other trajectory".into(),
        None => "no trajectory".into(),
    };
    let ctrl = match &s.controller {
        hmauv_scenarios::config::ControllerSpec::Pid {
            law, derivative, ..
        } => {
            format!("PID ({}, ė {})", snake(law), snake(derivative))
        }
        c => c.name().to_owned(),
    };
    format!(
        "{ctrl}; alloc {}; actuators {}; {} h = {} ms, T_c = {} ms; {} attitude; C_RB {}; {omega}; current {}",
        snake(&s.allocation.allocator),
        snake(&s.allocation.actuators),
        snake(&s.simulation.integrator),
        sig(1e3 * s.simulation.dt_s, 3),
        sig(1e3 * s.simulation.control_period_s, 3),
        snake(&s.simulation.attitude),
        snake(&s.simulation.coriolis),
        match s.current {
            hmauv_scenarios::current::CurrentSpec::None => "none".to_owned(),
            hmauv_scenarios::current::CurrentSpec::Constant {
                velocity_ned_m_s: v,
            } => format!("[{}, {}, {}] m/s NED", v[0], v[1], v[2]),
            _ => "gauss_markov".to_owned(),
        }
    )
}

/// RMS of DOF i after the transient, in m or deg.
fn rms_disp(m: &DofMetrics, i: usize) -> f64 {
    if i >= 3 { m.rms * DEG } else { m.rms }
}

fn rot_argmax(r: &RunResult) -> usize {
    let a = &r.metrics.after_transient;
    (3..6)
        .max_by(|&i, &j| a[i].rms.total_cmp(&a[j].rms))
        .unwrap_or(4)
}

fn rot_argmax_nrmse(r: &RunResult) -> usize {
    let a = &r.metrics.after_transient;
    (3..6)
        .max_by(|&i, &j| a[i].nrmse_range.total_cmp(&a[j].nrmse_range))
        .unwrap_or(4)
}

/// Per-DOF RMS and NRMSE (by range of η_d) over t ≥ `t0_s`, from a log
/// (angles wrapped), for the windows the runner does not keep.
fn window_metrics(log: &[hmauv_scenarios::LogRow], t0_s: f64) -> [(f64, f64); 6] {
    let mut out = [(f64::NAN, f64::NAN); 6];
    let rows: Vec<_> = log.iter().filter(|r| r.t_s >= t0_s).collect();
    if rows.is_empty() {
        return out;
    }
    for (i, o) in out.iter_mut().enumerate() {
        let mut se = 0.0;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for r in &rows {
            let d = r.eta_d[i] - r.eta[i];
            let d = if i >= 3 {
                hmauv_model::frames::wrap_angle(d)
            } else {
                d
            };
            se += d * d;
            lo = lo.min(r.eta_d[i]);
            hi = hi.max(r.eta_d[i]);
        }
        let rms = (se / rows.len() as f64).sqrt();
        *o = (rms, if hi > lo { rms / (hi - lo) } else { f64::NAN });
    }
    out
}

fn trans_rms(r: &RunResult) -> f64 {
    r.metrics.translational_rms_max_m()
}

fn rot_nrmse(r: &RunResult) -> f64 {
    r.metrics.rotational_nrmse_range_max()
}

fn rot_nrmse_rms(r: &RunResult) -> f64 {
    r.metrics.after_transient[3..]
        .iter()
        .map(|m| m.nrmse_rms)
        .fold(f64::NAN, f64::max)
}

struct Data {
    ablations: Vec<RunRecord>,
    steps: Vec<RunRecord>,
    energy: EnergyDrift,
    swap: LabelSwap,
    alloc: Vec<(&'static str, ResidualStats)>,
    ctrl: Controllability,
    params: VehicleParams,
    layout: ThrusterLayout,
    vehicle_text: String,
    sweeps: Vec<SweepResult>,
    sens: Vec<SensPoint>,
}

impl Data {
    fn run(&self, id: &str) -> Option<&RunRecord> {
        self.ablations
            .iter()
            .chain(&self.steps)
            .find(|r| r.spec.id == id)
    }
    fn res(&self, id: &str) -> Option<&RunResult> {
        self.run(id).and_then(RunRecord::result)
    }
    fn failure(&self, id: &str) -> String {
        match self.run(id).map(|r| &r.outcome) {
            Some(runs::Outcome::Failed(m)) => format!("run `{id}` failed: {m}"),
            _ => format!("run `{id}` missing"),
        }
    }
    fn alloc_stat(&self, name: &str) -> Option<&ResidualStats> {
        self.alloc.iter().find(|(n, _)| *n == name).map(|(_, s)| s)
    }
}

/// Runs everything and assembles the files.
pub fn build(root: &Path, progress: &(dyn Fn(&str) + Sync)) -> Result<Report, ReportError> {
    let inp = |e: String| ReportError::Input(e);
    let vpath = root.join("vehicles/hm_auv.toml");
    let vehicle_text =
        std::fs::read_to_string(&vpath).map_err(|e| inp(format!("{}: {e}", vpath.display())))?;
    let params = VehicleParams::load(&vpath).map_err(|e| inp(e.to_string()))?;
    let layout = ThrusterLayout::from_vehicle(&params, "vehicles/hm_auv.toml")
        .map_err(|e| inp(e.to_string()))?;

    // The nominal runs and checks and the robustness sweeps run side by side
    // (the checks are serial; the sweeps fill the other core meanwhile).
    let (nominal, (sweeps, sens)) = rayon::join(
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
                        let i = steps
                            .iter()
                            .position(|s| s.spec.id == r.spec.id)
                            .unwrap_or(0);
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
            let energy = checks::energy_drift(root).map_err(inp)?;
            let spiral = ablations
                .iter()
                .find(|r| r.spec.id == "baseline")
                .and_then(|r| r.scenario.as_ref())
                .and_then(|s| s.trajectory)
                .ok_or_else(|| inp("baseline scenario has no trajectory".into()))?;
            let swap = checks::label_swap(&spiral);
            let alloc = checks::alloc_stats(&layout).map_err(inp)?;
            let ctrl = checks::controllability(&layout);
            Ok((ablations, steps, energy, swap, alloc, ctrl))
        },
        || {
            let n_sweep_runs: usize = robustness::cases().len() * 100;
            progress(&format!(
                "robustness: {} Monte Carlo sweeps (~{n_sweep_runs} runs) and {} sensitivity runs (in parallel)",
                robustness::cases().len(),
                robustness::BANDWIDTHS.len() + robustness::THRUST_SCALES.len()
            ));
            let sweeps = robustness::run_sweeps(root);
            for s in &sweeps {
                let line = match &s.summary {
                    Ok(m) => format!(
                        "pass rate {} ({} of {} completed)",
                        pct(m.pass_rate),
                        m.completed,
                        m.runs
                    ),
                    Err(e) => format!("FAILED: {e}"),
                };
                progress(&format!("  {:<28} {line}", s.case.file));
            }
            let sens = robustness::sensitivity(root);
            (sweeps, sens)
        },
    );
    let (ablations, steps, energy, swap, alloc, ctrl) = nominal?;
    let data = Data {
        ablations,
        steps,
        energy,
        swap,
        alloc,
        ctrl,
        params,
        layout,
        vehicle_text,
        sweeps,
        sens,
    };

    let mut files = Vec::new();
    progress("figures");
    files.extend(figures(&data)?);
    progress("tables and REPORT.md");
    let (claims_md, claims_csv) = claims(&data);
    let (errata_md, errata_csv) = errata(&data);
    let (abl_md, abl_csv) = ablation_table(&data);
    let steps_md = steps_table(&data);
    let alloc_md = alloc_table(&data);
    let (rob_md, rob_csv, sens_csv) = robustness_md(&data);
    let md = report_md(
        &data,
        &[
            &claims_md, &errata_md, &abl_md, &steps_md, &alloc_md, &rob_md,
        ],
    );
    files.push(ReportFile {
        path: "robustness.csv".into(),
        bytes: rob_csv.into_bytes(),
    });
    files.push(ReportFile {
        path: "sensitivity.csv".into(),
        bytes: sens_csv.into_bytes(),
    });
    files.push(ReportFile {
        path: "REPORT.md".into(),
        bytes: md.into_bytes(),
    });
    files.push(ReportFile {
        path: "claims.csv".into(),
        bytes: claims_csv.into_bytes(),
    });
    files.push(ReportFile {
        path: "errata.csv".into(),
        bytes: errata_csv.into_bytes(),
    });
    files.push(ReportFile {
        path: "ablations.csv".into(),
        bytes: abl_csv.into_bytes(),
    });
    files.push(ReportFile {
        path: "allocation.csv".into(),
        bytes: alloc_csv(&data).into_bytes(),
    });
    files.push(ReportFile {
        path: "steps.csv".into(),
        bytes: steps_csv(&data).into_bytes(),
    });
    files.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(Report {
        files,
        snapshot: snapshot(&data),
    })
}

fn figures(d: &Data) -> Result<Vec<ReportFile>, ReportError> {
    let mut out = Vec::new();
    let mut push = |name: &str, r: Result<(Vec<u8>, Vec<u8>), String>| -> Result<(), ReportError> {
        let (png, svg) = r.map_err(|message| ReportError::Figure {
            name: name.into(),
            message,
        })?;
        out.push(ReportFile {
            path: format!("figures/{name}.png"),
            bytes: png,
        });
        out.push(ReportFile {
            path: format!("figures/{name}.svg"),
            bytes: svg,
        });
        Ok(())
    };
    for (id, stem, what) in [
        (
            "baseline",
            "baseline",
            "baseline (corrected PID, exact allocation)",
        ),
        ("all_as_published", "as_published", "everything as printed"),
    ] {
        let Some(rec) = d.run(id) else { continue };
        if rec.log.is_empty() {
            continue;
        }
        let log = &rec.log;
        let t1 = format!("Fig. 4: spiral, desired vs simulated — {what}");
        push(
            &format!("{stem}_trajectory"),
            plots::render(&TrajectoryFigure { log, title: &t1 }),
        )?;
        let t2 = format!("Fig. 5: surge, sway, heave — {what}");
        push(
            &format!("{stem}_translation"),
            plots::render(&DofFigure {
                log,
                first_dof: 0,
                title: &t2,
            }),
        )?;
        let t3 = format!("Fig. 6: roll, pitch, yaw — {what}");
        push(
            &format!("{stem}_rotation"),
            plots::render(&DofFigure {
                log,
                first_dof: 3,
                title: &t3,
            }),
        )?;
        let t4 = format!("Thrusts and tilt angles — {what}");
        push(
            &format!("{stem}_actuators"),
            plots::render(&ActuatorFigure { log, title: &t4 }),
        )?;
    }
    let lines = |pairs: [(&str, &str); 2]| -> Vec<plots::Line> {
        pairs
            .iter()
            .enumerate()
            .filter_map(|(k, (id, name))| {
                d.run(id)
                    .filter(|r| !r.log.is_empty())
                    .map(|r| plots::pitch_error_line(name, &r.log, if k == 0 { 0 } else { 1 }))
            })
            .collect()
    };
    let eq18 = plots::PanelsFigure {
        title: "Claim 5: pitch error with and without the sway–yaw term of Eq. 18".into(),
        panels: vec![
            (
                "allocation as printed (Eq. 17–20)".into(),
                "time t, s".into(),
                "pitch error e_θ, deg".into(),
                lines([
                    ("alloc_as_published", "with Eq. 18"),
                    ("eq18_as_published_without", "without Eq. 18"),
                ]),
            ),
            (
                "corrected superposition".into(),
                "time t, s".into(),
                "pitch error e_θ, deg".into(),
                lines([
                    ("alloc_paper_corrected", "with the sway–yaw couple"),
                    ("eq18_corrected_without", "without"),
                ]),
            ),
        ],
    };
    push("eq18_pitch", plots::render(&eq18))?;
    let bars: Vec<Bar> = d
        .ablations
        .iter()
        .map(|r| Bar {
            label: r.spec.id.to_owned(),
            rot_pct: r.result().map(|x| 100.0 * rot_nrmse(x)),
            trans_m: r.result().map(trans_rms),
        })
        .collect();
    push("ablations", plots::render(&AblationFigure { bars: &bars }))?;
    push(
        "robustness_histograms",
        plots::render(&HistogramFigure { sweeps: &d.sweeps }),
    )?;
    push(
        "sensitivity",
        plots::render(&SensitivityFigure { points: &d.sens }),
    )?;
    Ok(out)
}

/// A claims-table row.
struct Claim {
    no: usize,
    claim: &'static str,
    measured: String,
    metric: String,
    conditions: String,
    verdict: String,
}

fn list_or_none(ids: &[&str]) -> String {
    if ids.is_empty() {
        "none".into()
    } else {
        ids.iter()
            .map(|s| format!("`{s}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn claims(d: &Data) -> (String, String) {
    let mut rows = Vec::new();
    let base_cond = d
        .run("baseline")
        .and_then(|r| r.scenario.as_ref())
        .map(conditions)
        .unwrap_or_default();

    // (1) six DOF from three tilting thrusters.
    let mut worst = (0.0_f64, "none");
    let mut failed_steps = Vec::new();
    for (i, r) in d.steps.iter().enumerate() {
        match r.result() {
            Some(res) => {
                let rel = res.metrics.after_transient[i].max_abs / STEP_AMPLITUDE[i];
                if rel > worst.0 {
                    worst = (rel, DOF_NAMES[i]);
                }
            }
            None => failed_steps.push(r.spec.id),
        }
    }
    let c = &d.ctrl;
    let steps_ok = failed_steps.is_empty() && worst.0 < STEP_TOL;
    rows.push(Claim {
        no: 1,
        claim: "three tilting thrusters control all six DOF",
        measured: format!(
            "rank B = {}, cond₂(B) = {}, σ_min = {}; worst step: max |e| after 10 s = {} of the step ({})",
            c.rank,
            sig(c.cond, 3),
            sig(c.sigma_min, 3),
            pct(worst.0),
            worst.1
        ),
        metric: "rank and 2-norm condition number of the 6×6 configuration matrix B (τ = B u, u = thrust components); per-DOF smoothed step (1 m / 0.5 rad, 2 s rise), max |e| of the stepped DOF for t ≥ 10 s relative to the step".into(),
        conditions: format!("vehicles/hm_auv.toml thruster layout; steps with {base_cond}"),
        verdict: if c.rank == 6 && steps_ok {
            format!("holds: B has full rank, every DOF's step is tracked to < {}", pct(STEP_TOL))
        } else if c.rank == 6 {
            format!("holds for B (full rank) but not every step settles: {}", if failed_steps.is_empty() { format!("worst {} ({})", pct(worst.0), worst.1) } else { list_or_none(&failed_steps) })
        } else {
            "fails: B is rank-deficient".into()
        },
    });

    let w20 = d
        .run("baseline")
        .map_or([(f64::NAN, f64::NAN); 6], |r| window_metrics(&r.log, 20.0));
    // (2) zero translational deviation.
    let zero_ok: Vec<&str> = d
        .ablations
        .iter()
        .filter(|r| r.result().is_some_and(|x| trans_rms(x) < ZERO_DEVIATION_M))
        .map(|r| r.spec.id)
        .collect();
    let best = d
        .ablations
        .iter()
        .filter_map(|r| r.result().map(|x| (trans_rms(x), r.spec.id)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    rows.push(match d.res("baseline") {
        Some(b) => {
            let tr = trans_rms(b);
            let a = &b.metrics.after_transient;
            Claim {
                no: 2,
                claim: "zero translational deviation on the spiral (Fig. 4–5)",
                measured: format!(
                    "RMS x, y, z = {}, {}, {} m (max |e| {} m); whole run incl. transient {} m; for t ≥ 20 s: {} m",
                    sig(a[0].rms, 3),
                    sig(a[1].rms, 3),
                    sig(a[2].rms, 3),
                    sig(a[..3].iter().map(|m| m.max_abs).fold(0.0, f64::max), 3),
                    sig(b.metrics.whole[..3].iter().map(|m| m.rms).fold(0.0, f64::max), 3),
                    sig(w20[..3].iter().map(|m| m.0).fold(f64::NAN, f64::max), 3)
                ),
                metric: format!("largest per-axis RMS position error for t ≥ 10 s; \"zero\" read as < {} m", sig(ZERO_DEVIATION_M, 1)),
                conditions: base_cond.clone(),
                verdict: if tr < ZERO_DEVIATION_M {
                    "holds".into()
                } else if zero_ok.is_empty() {
                    format!("fails ({} m); in no configuration tried (best `{}`: {} m)", sig(tr, 3), best.map_or("-", |b| b.1), sig(best.map_or(f64::NAN, |b| b.0), 3))
                } else {
                    format!("fails in the baseline ({} m); holds only with {}", sig(tr, 3), list_or_none(&zero_ok))
                },
            }
        }
        None => Claim { no: 2, claim: "zero translational deviation", measured: d.failure("baseline"), metric: String::new(), conditions: base_cond.clone(), verdict: "not measured".into() },
    });

    // (3) rotational error below 5 %.
    let rot_ok: Vec<&str> = d
        .ablations
        .iter()
        .filter(|r| r.result().is_some_and(|x| rot_nrmse(x) < ROT_BOUND))
        .map(|r| r.spec.id)
        .collect();
    rows.push(match d.res("baseline") {
        Some(b) => {
            let a = &b.metrics.after_transient;
            let v = rot_nrmse(b);
            let pi16 = d.res("omega_pi16").map_or("failed".to_owned(), |x| pct(rot_nrmse(x)));
            Claim {
                no: 3,
                claim: "rotational error below 5 % (Fig. 6)",
                measured: format!(
                    "NRMSE_range φ, θ, ψ = {}, {}, {} (max {}); other normalisations: NRMSE by RMS of η_d max {}, RMS attitude angle {}°; for t ≥ 20 s: NRMSE_range max {}; ω = π/16: {}",
                    pct(a[3].nrmse_range),
                    pct(a[4].nrmse_range),
                    pct(a[5].nrmse_range),
                    pct(v),
                    pct(rot_nrmse_rms(b)),
                    sig(b.metrics.attitude_angle_after_transient.rms * DEG, 3),
                    pct(w20[3..].iter().map(|m| m.1).fold(f64::NAN, f64::max)),
                    pi16
                ),
                metric: "largest over φ, θ, ψ of RMS(e)/(max η_d − min η_d), t ≥ 10 s (the paper states no metric)".into(),
                conditions: base_cond.clone(),
                verdict: {
                    let late = w20[3..].iter().map(|m| m.1).fold(f64::NAN, f64::max);
                    let late_txt = if late < ROT_BOUND { format!("; holds for t ≥ 20 s ({}), so the start-up transient decides", pct(late)) } else { String::new() };
                    if v < ROT_BOUND {
                        "holds".into()
                    } else if rot_ok.is_empty() {
                        format!("fails ({}) in every configuration tried{late_txt}", pct(v))
                    } else {
                        format!("fails in the baseline ({}){late_txt}; holds after 10 s only with {}", pct(v), list_or_none(&rot_ok))
                    }
                },
            }
        }
        None => Claim { no: 3, claim: "rotational error below 5 %", measured: d.failure("baseline"), metric: String::new(), conditions: base_cond.clone(), verdict: "not measured".into() },
    });

    // (4) most deviation in pitch.
    let pitch_max: Vec<&str> = d
        .ablations
        .iter()
        .filter(|r| r.result().is_some_and(|x| rot_argmax(x) == 4))
        .map(|r| r.spec.id)
        .collect();
    let pitch_max_n: Vec<&str> = d
        .ablations
        .iter()
        .filter(|r| r.result().is_some_and(|x| rot_argmax_nrmse(x) == 4))
        .map(|r| r.spec.id)
        .collect();
    let n_done = d.ablations.iter().filter(|r| r.result().is_some()).count();
    rows.push(match d.res("baseline") {
        Some(b) => {
            let a = &b.metrics.after_transient;
            let k = rot_argmax(b);
            let kn = rot_argmax_nrmse(b);
            let pub_txt = d.res("all_as_published").map_or_else(|| "failed".to_owned(), |p| format!("{} by RMS, {} by NRMSE", DOF_NAMES[rot_argmax(p)], DOF_NAMES[rot_argmax_nrmse(p)]));
            Claim {
                no: 4,
                claim: "most of the deviation is in pitch",
                measured: format!(
                    "RMS φ, θ, ψ = {}°, {}°, {}° → largest {}; NRMSE_range {}, {}, {} → largest {}; all as printed: largest {}; pitch largest in {} (RMS) and {} (NRMSE) of {} finished configurations",
                    sig(a[3].rms * DEG, 3),
                    sig(a[4].rms * DEG, 3),
                    sig(a[5].rms * DEG, 3),
                    DOF_NAMES[k],
                    pct(a[3].nrmse_range),
                    pct(a[4].nrmse_range),
                    pct(a[5].nrmse_range),
                    DOF_NAMES[kn],
                    pub_txt,
                    pitch_max.len(),
                    pitch_max_n.len(),
                    n_done
                ),
                metric: "argmax over φ, θ, ψ of the RMS angle error, and of the NRMSE by range of η_d (φ_d spans 2π, θ_d only 2π/3), t ≥ 10 s".into(),
                conditions: base_cond.clone(),
                verdict: match (k == 4, kn == 4) {
                    (true, true) => "holds by both metrics".into(),
                    (false, true) => format!("holds only when normalised by the desired range (θ largest in {} of {} configurations); in absolute RMS the largest is {}", pitch_max_n.len(), n_done, DOF_NAMES[k]),
                    (true, false) => format!("holds only in absolute RMS; normalised by range the largest is {}", DOF_NAMES[kn]),
                    (false, false) => format!("fails: the largest deviation is in {} (RMS) / {} (NRMSE)", DOF_NAMES[k], DOF_NAMES[kn]),
                },
            }
        }
        None => Claim { no: 4, claim: "most deviation in pitch", measured: d.failure("baseline"), metric: String::new(), conditions: base_cond.clone(), verdict: "not measured".into() },
    });

    // (5) Eq. 18 reduces the pitch deviation.
    let th = |id: &str| d.res(id).map(|r| r.metrics.after_transient[4].rms * DEG);
    let pair = |with: &str, without: &str| -> String {
        match (th(with), th(without)) {
            (Some(a), Some(b)) => format!("θ RMS {}° with, {}° without", sig(a, 3), sig(b, 3)),
            _ => format!(
                "{} / {}",
                th(with).map_or(d.failure(with), |v| sig(v, 3)),
                th(without).map_or(d.failure(without), |v| sig(v, 3))
            ),
        }
    };
    let printed = (th("alloc_as_published"), th("eq18_as_published_without"));
    let corrected = (th("alloc_paper_corrected"), th("eq18_corrected_without"));
    let reduces = |p: (Option<f64>, Option<f64>)| matches!(p, (Some(a), Some(b)) if a < b);
    rows.push(Claim {
        no: 5,
        claim: "the sway–yaw term of Eq. 18 reduces the pitch deviation",
        measured: format!(
            "as printed (Eq. 17–20): {}; corrected superposition: {}",
            pair("alloc_as_published", "eq18_as_published_without"),
            pair("alloc_paper_corrected", "eq18_corrected_without")
        ),
        metric: "RMS pitch error, t ≥ 10 s, allocation with and without the Eq. 18 term (everything else the baseline)".into(),
        conditions: "baseline loop; allocator as printed (NaN periods hold the last command) or corrected, with/without Eq. 18".into(),
        verdict: match (reduces(printed), reduces(corrected)) {
            (true, true) => match d.res("alloc_as_published") {
                Some(p) if rot_nrmse(p) > ROT_BOUND => format!(
                    "holds, as printed and corrected; but the printed allocation tracks nothing either way (rot NRMSE {} with the term)",
                    pct(rot_nrmse(p))
                ),
                _ => "holds, as printed and corrected".into(),
            },
            (true, false) => "holds only for the printed allocation; with the corrected allocation the term does not reduce pitch".into(),
            (false, true) => "fails as printed; holds only with the corrected form of the term".into(),
            (false, false) => "fails: the term does not reduce the pitch deviation, printed or corrected".into(),
        },
    });

    let mut md = String::from(
        "| # | claim (paper) | measured | metric | conditions | verdict |\n|---|---|---|---|---|---|\n",
    );
    let mut csv =
        csv_line(&["no", "claim", "measured", "metric", "conditions", "verdict"].map(String::from));
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | **{}** |",
            r.no,
            cell(r.claim),
            cell(&r.measured),
            cell(&r.metric),
            cell(&r.conditions),
            cell(&r.verdict)
        );
        csv.push_str(&csv_line(&[
            r.no.to_string(),
            r.claim.into(),
            r.measured.clone(),
            r.metric.clone(),
            r.conditions.clone(),
            r.verdict.clone(),
        ]));
    }
    (md, csv)
}

fn short(r: Option<&RunResult>, failure: impl FnOnce() -> String) -> String {
    match r {
        Some(x) => format!(
            "rot NRMSE max {}, θ RMS {}°, trans RMS max {} m",
            pct(rot_nrmse(x)),
            sig(x.metrics.after_transient[4].rms * DEG, 3),
            sig(trans_rms(x), 3)
        ),
        None => failure(),
    }
}

fn errata(d: &Data) -> (String, String) {
    let e = &d.energy;
    let run = |id: &str| short(d.res(id), || d.failure(id));
    let base = run("baseline");
    let ap = d.alloc_stat("as_published");
    let ex = d.alloc_stat("exact");
    let pc = d.alloc_stat("paper_corrected");
    let stat = |s: Option<&ResidualStats>| {
        s.map_or("-".to_owned(), |s| {
            format!(
                "NaN {} of {} ({}), residual ‖Bu − τ‖/‖τ‖ mean {} (median {})",
                s.nan_count,
                s.n,
                pct(s.nan_rate),
                sig(s.mean, 3),
                sig(s.median, 3)
            )
        })
    };
    let nan_periods = d.res("alloc_as_published").map_or("-".to_owned(), |r| {
        format!(
            "{} of {} control periods NaN (held), mean wrench residual {}",
            r.alloc_nan_periods,
            r.control_steps,
            sig(r.mean_wrench_residual, 3)
        )
    });
    let rows: Vec<[String; 5]> = vec![
        ["Table 1".into(), "sway position `v`, yaw angle `W`, surge/heave positions `X`, `Z`, velocities `V`, `W`".into(), "positions x, y, z; angles φ, θ, ψ; velocities u, v, w".into(), "—".into(), "notation only".into()],
        ["Eq. 2 (text)".into(), "ν₁ = [u v w]ᵀ, ν₂ = [p q r]ᵀ called \"position and orientation … with respect to its body frame\"".into(), "linear and angular velocity expressed in the body frame".into(), "—".into(), "text only".into()],
        [
            "Eq. 4 / 6".into(),
            "J₂(η₂) for the rotation matrix (\"rotational velocities\"), J₁(η₁) for the Euler-rate matrix (\"translational velocity\"); Eq. 6 written η̇₁ = J₁(η₁)ν₁".into(),
            "R(Θ) (Fossen's J₁) maps ν₁ → ṗ; T(Θ) (J₂) maps ν₂ → Θ̇; both depend on Θ = η₂ only".into(),
            format!("using the labels as printed (T(Θ) on ν₁): position-rate error along the spiral mean {}, max {} of ‖ṗ‖ ({} samples)", pct(d.swap.mean), pct(d.swap.max), d.swap.samples),
            "kinematics".into(),
        ],
        [
            "Eq. 10, C_RB".into(),
            "inertia terms in the lower-left block, lower-right block zero, m-terms not mirrored: not skew-symmetric; entry (2,4) −m(y_g q + w)".into(),
            "C_RB = [[0, −S(m ν₁)], [−S(m ν₁), −S(I_b ν₂)]] (CG at CO; Fossen 2021 Eq. 3.63), skew-symmetric; (2,4) −m(y_g p + w)".into(),
            format!(
                "undamped, unforced, ν₀ = {:?}, {} s, RK4 h = {} ms: relative kinetic-energy change {} printed vs {} correct; closed loop (`coriolis_eq10`): {} (baseline {})",
                checks::ENERGY_NU0,
                checks::ENERGY_DURATION_S,
                sig(1e3 * checks::ENERGY_STEP_S, 2),
                sig(e.eq10_rk4, 3),
                sig(e.correct_rk4, 3),
                run("coriolis_eq10"),
                base
            ),
            "model".into(),
        ],
        ["Eq. 13, appendix".into(), "M_ADD entries X_u, Y_v, … (no dots in Eq. 13 and in part of the appendix); appendix rows list 5 symbols for 6 accelerations".into(), "X_u̇, X_v̇, … X_ṙ: derivatives with respect to accelerations".into(), "—".into(), "notation only".into()],
        ["Eq. 7 → 14 (text)".into(), "g dropped because weight equals buoyancy".into(), "the restoring *moments* vanish only if also CB = CG; stated as an assumption in vehicles/hm_auv.toml".into(), "— (g(η) = 0 with the assumption)".into(), "assumption".into()],
        ["Table 2".into(), "\"HM-AUV's Parameters\": empty".into(), "every parameter derived from stated geometry (see *Vehicle parameters*)".into(), "—".into(), "missing data".into()],
        ["Eq. 15, J(η)".into(), "J(η) = [J1(η), J2(η)]ᵀ (a stack of two 3×3 blocks)".into(), "J(η) = diag(R(Θ), T(Θ)), 6×6 block-diagonal".into(), "— (the printed form cannot be multiplied with ν)".into(), "kinematics".into()],
        ["Eq. 15, ė".into(), "ė = −η̇ = −J(η)ν".into(), "ė = η̇_d − J(η)ν (the desired signal moves)".into(), format!("`pid_eq15_derivative`: {} (baseline {})", run("pid_eq15_derivative"), base), "control".into()],
        ["Eq. 16".into(), "τ_c = Jᵀ(K_p e + K_i ∫e + K_p e): K_p twice, no derivative term; text \"K_p, K_i and K_p\"".into(), "τ_c = Jᵀ(K_p e + K_i ∫e + K_d ė)".into(), format!("`pid_eq16_as_printed`: {} (baseline {})", run("pid_eq16_as_printed"), base), "control".into()],
        ["Eq. 17 (text)".into(), "moments \"(K, M, and M)\"".into(), "K, M, N".into(), "—".into(), "text only".into()],
        [
            "Eq. 17 (text)".into(),
            "\"only the right and left thrusters contribute to the rolling and yawing motion\"".into(),
            "the tail's sway force f₃ᵧ at x₃ also yaws the vehicle (the very coupling Eq. 18 is meant to cancel)".into(),
            format!("B's yaw row, tail column: ∂N/∂f₃ᵧ = {} m", sig(d.layout.matrix().b()[(5, 4)], 3)),
            "allocation".into(),
        ],
        [
            "Eq. 17–20".into(),
            "roll K/w on each side (2K in total); yaw N/2x with equal signs (cancels); pitch arms 2l/l with the wrong sign; heave Z/3 makes pitch; √ of sums of squares of collinear parts; minus signs under √; N/w, M/2x, M/t mixed up; one-argument atan2; (Z − K)/3, (Z − M)/3; stray `)²`".into(),
            "u = B⁻¹τ (exact) or the superposition made consistent (`paper_corrected`, exact for this symmetric layout)".into(),
            format!(
                "{} random wrenches (seed {}, |F| ≤ 40 N, |M| ≤ 6 N·m): as printed {}; corrected {}; exact {}. Closed loop (`alloc_as_published`): {}; {}",
                checks::ALLOC_SAMPLES,
                checks::ALLOC_SEED,
                stat(ap),
                stat(pc),
                stat(ex),
                nan_periods,
                run("alloc_as_published")
            ),
            "allocation".into(),
        ],
        [
            "Eq. 18".into(),
            "f_addsway·2x = Y → f_addsway = Y/2x: a moment equated with a force (Y/2x has units N/m)".into(),
            "cancel the tail's yaw moment x₃Y with a side-thruster couple ∓x₃Y/(y₁ − y₂)".into(),
            format!("see claim 5; allocation residual without the term: printed {}; corrected {}", stat(d.alloc_stat("as_published_without_eq18")), stat(d.alloc_stat("paper_corrected_without_eq18"))),
            "allocation".into(),
        ],
        [
            "Eq. 21".into(),
            "ν̇ = −M⁻¹(C(ν₀)ν₀ + D(ν₀)ν₀) + M⁻¹τ_c0, integrated \"by taking the integral\" (explicit Euler, first order)".into(),
            "any consistent integrator; RK4 (fourth order) used here".into(),
            format!(
                "undamped energy test, h = {} ms: relative energy change {} Euler vs {} RK4; closed loop `integrator_euler`: {}; `integrator_euler_quaternion`: {} (baseline {})",
                sig(1e3 * checks::ENERGY_STEP_S, 2),
                sig(e.correct_euler, 3),
                sig(e.correct_rk4, 3),
                run("integrator_euler"),
                run("integrator_euler_quaternion"),
                base
            ),
            "numerics".into(),
        ],
        [
            "Eq. 22, ω".into(),
            "\"ω = π/16 π/10\" (garbled)".into(),
            "one value; both run, π/10 primary".into(),
            format!("`omega_pi16`: {} vs π/10 {}", run("omega_pi16"), base),
            "trajectory".into(),
        ],
        ["Eq. 22 (labels)".into(), "x_Describe, y_Describe, …".into(), "x_d, y_d, … (desired)".into(), "—".into(), "notation only".into()],
        ["Introduction".into(), "\"position (x, y, z) and z) and attitude\"".into(), "position (x, y, z) and attitude".into(), "—".into(), "typesetting".into()],
    ];
    let mut md = String::from(
        "| # | where | printed | correct | measured effect | kind |\n|---|---|---|---|---|---|\n",
    );
    let mut csv = csv_line(
        &[
            "no",
            "where",
            "printed",
            "correct",
            "measured_effect",
            "kind",
        ]
        .map(String::from),
    );
    for (i, r) in rows.iter().enumerate() {
        let _ = writeln!(
            md,
            "| E{} | {} | {} | {} | {} | {} |",
            i + 1,
            cell(&r[0]),
            cell(&r[1]),
            cell(&r[2]),
            cell(&r[3]),
            cell(&r[4])
        );
        let mut f = vec![format!("E{}", i + 1)];
        f.extend(r.iter().cloned());
        csv.push_str(&csv_line(&f));
    }
    (md, csv)
}

fn ablation_table(d: &Data) -> (String, String) {
    let mut md = String::from(
        "RMS error per DOF for t ≥ 10 s (x, y, z in m; φ, θ, ψ in degrees), the largest rotational NRMSE (by range of η_d), the RMS attitude angle 2·acos|q_d·q|, and the allocator's NaN periods. Each row changes one thing from the baseline unless it says otherwise. The start from rest makes the first ~12 s violent (see the figures), and small changes move the t ≥ 10 s numbers by several times; the last column, over t ≥ 20 s (computed from the time series), compares the configurations once they track.\n\n\
         | run | change | x | y | z | φ | θ | ψ | rot NRMSE max | att. angle | NaN periods | t ≥ 20 s: trans RMS max, rot NRMSE max | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut header = vec![
        "id".to_owned(),
        "group".into(),
        "label".into(),
        "status".into(),
    ];
    for n in DOF_NAMES {
        for m in ["rms", "max_abs", "nrmse_range", "nrmse_rms"] {
            header.push(format!("{n}_{m}"));
        }
    }
    header.extend(
        [
            "rot_nrmse_range_max",
            "trans_rms_max_m",
            "attitude_angle_rms_rad",
            "alloc_nan_periods",
            "alloc_limited_periods",
            "mean_wrench_residual",
            "trans_rms_max_m_t_ge_20s",
            "rot_nrmse_range_max_t_ge_20s",
            "conditions",
        ]
        .map(String::from),
    );
    let mut csv = csv_line(&header);
    for r in &d.ablations {
        let cond = r.scenario.as_ref().map(conditions).unwrap_or_default();
        match &r.outcome {
            runs::Outcome::Done(x) => {
                let a = &x.metrics.after_transient;
                let w20 = window_metrics(&r.log, 20.0);
                let _ = writeln!(
                    md,
                    "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {}° | {} | {} m, {} | ok |",
                    r.spec.id,
                    cell(r.spec.label),
                    sig(rms_disp(&a[0], 0), 3),
                    sig(rms_disp(&a[1], 1), 3),
                    sig(rms_disp(&a[2], 2), 3),
                    sig(rms_disp(&a[3], 3), 3),
                    sig(rms_disp(&a[4], 4), 3),
                    sig(rms_disp(&a[5], 5), 3),
                    pct(rot_nrmse(x)),
                    sig(x.metrics.attitude_angle_after_transient.rms * DEG, 3),
                    x.alloc_nan_periods,
                    sig(w20[..3].iter().map(|m| m.0).fold(f64::NAN, f64::max), 3),
                    pct(w20[3..].iter().map(|m| m.1).fold(f64::NAN, f64::max))
                );
                let mut f = vec![
                    r.spec.id.to_owned(),
                    r.spec.group.into(),
                    r.spec.label.into(),
                    "ok".into(),
                ];
                for m in a {
                    f.extend([m.rms, m.max_abs, m.nrmse_range, m.nrmse_rms].map(|v| sig(v, 6)));
                }
                f.extend([
                    sig(rot_nrmse(x), 6),
                    sig(trans_rms(x), 6),
                    sig(x.metrics.attitude_angle_after_transient.rms, 6),
                ]);
                f.extend([
                    x.alloc_nan_periods.to_string(),
                    x.alloc_limited_periods.to_string(),
                    sig(x.mean_wrench_residual, 6),
                    sig(w20[..3].iter().map(|m| m.0).fold(f64::NAN, f64::max), 6),
                    sig(w20[3..].iter().map(|m| m.1).fold(f64::NAN, f64::max), 6),
                    cond,
                ]);
                csv.push_str(&csv_line(&f));
            }
            runs::Outcome::Failed(m) => {
                let _ = writeln!(
                    md,
                    "| `{}` | {} | — | — | — | — | — | — | — | — | — | — | **failed**: {} |",
                    r.spec.id,
                    cell(r.spec.label),
                    cell(m)
                );
                let mut f = vec![
                    r.spec.id.to_owned(),
                    r.spec.group.into(),
                    r.spec.label.into(),
                    format!("failed: {m}"),
                ];
                f.extend(std::iter::repeat_n(String::new(), 24 + 8));
                f.push(cond);
                csv.push_str(&csv_line(&f));
            }
        }
    }
    (md, csv)
}

fn steps_table(d: &Data) -> String {
    let mut md = String::from(
        "| step | max \\|e\\| of the stepped DOF for t ≥ 10 s | relative to the step | largest other-DOF RMS for t ≥ 10 s | status |\n|---|---|---|---|---|\n",
    );
    for (i, r) in d.steps.iter().enumerate() {
        let unit = if i < 3 { "m" } else { "rad" };
        match r.result() {
            Some(x) => {
                let a = &x.metrics.after_transient;
                let (j, other) = (0..6)
                    .filter(|&j| j != i)
                    .map(|j| (j, a[j].rms))
                    .max_by(|p, q| p.1.total_cmp(&q.1))
                    .unwrap_or((0, 0.0));
                let _ = writeln!(
                    md,
                    "| {} | {} {unit} | {} | {} {} ({}) | ok |",
                    r.spec.label,
                    sig(a[i].max_abs, 3),
                    pct(a[i].max_abs / STEP_AMPLITUDE[i]),
                    sig(other, 3),
                    if j < 3 { "m" } else { "rad" },
                    DOF_NAMES[j]
                );
            }
            None => {
                let _ = writeln!(
                    md,
                    "| {} | — | — | — | **{}** |",
                    r.spec.label,
                    d.failure(r.spec.id)
                );
            }
        }
    }
    md
}

fn steps_csv(d: &Data) -> String {
    let mut csv = csv_line(
        &[
            "id",
            "dof",
            "amplitude",
            "status",
            "rms_x",
            "rms_y",
            "rms_z",
            "rms_phi",
            "rms_theta",
            "rms_psi",
            "max_abs_stepped",
        ]
        .map(String::from),
    );
    for (i, r) in d.steps.iter().enumerate() {
        let mut f = vec![
            r.spec.id.to_owned(),
            DOF_NAMES[i].into(),
            sig(STEP_AMPLITUDE[i], 6),
        ];
        match r.result() {
            Some(x) => {
                f.push("ok".into());
                f.extend(x.metrics.after_transient.iter().map(|m| sig(m.rms, 6)));
                f.push(sig(x.metrics.after_transient[i].max_abs, 6));
            }
            None => {
                f.push(d.failure(r.spec.id));
                f.extend(std::iter::repeat_n(String::new(), 7));
            }
        }
        csv.push_str(&csv_line(&f));
    }
    csv
}

fn alloc_table(d: &Data) -> String {
    let mut md = format!(
        "{} wrenches drawn uniformly from |X|, |Y|, |Z| ≤ 40 N, |K|, |M|, |N| ≤ 6 N·m (SplitMix64 seed {}), tilts starting at 0; residual ‖B u − τ‖/‖τ‖ over the non-NaN results (`hmauv_alloc::residual_stats`).\n\n\
         | allocator | NaN | NaN rate | residual mean | median | p95 | max |\n|---|---|---|---|---|---|---|\n",
        checks::ALLOC_SAMPLES,
        checks::ALLOC_SEED
    );
    for (n, s) in &d.alloc {
        let _ = writeln!(
            md,
            "| `{n}` | {} | {} | {} | {} | {} | {} |",
            s.nan_count,
            pct(s.nan_rate),
            sig(s.mean, 3),
            sig(s.median, 3),
            sig(s.p95, 3),
            sig(s.max, 3)
        );
    }
    md
}

fn alloc_csv(d: &Data) -> String {
    let mut csv = csv_line(
        &[
            "allocator",
            "n",
            "nan_count",
            "nan_rate",
            "mean",
            "median",
            "p95",
            "max",
        ]
        .map(String::from),
    );
    for (n, s) in &d.alloc {
        csv.push_str(&csv_line(&[
            (*n).into(),
            s.n.to_string(),
            s.nan_count.to_string(),
            sig(s.nan_rate, 6),
            sig(s.mean, 6),
            sig(s.median, 6),
            sig(s.p95, 6),
            sig(s.max, 6),
        ]));
    }
    csv
}

fn vehicle_md(d: &Data) -> String {
    let p = &d.params;
    let rb = &p.rigid_body;
    let i = &rb.inertia_kg_m2;
    let am = &p.added_mass.derivatives;
    let mut md = String::from("| quantity | value | provenance |\n|---|---|---|\n");
    let mut row = |q: &str, v: String, prov: &str| {
        let _ = writeln!(md, "| {q} | {v} | {prov} |");
    };
    row(
        "mass m",
        format!("{} kg", sig(rb.mass_kg, 6)),
        "ρ·(4/3)πab², prolate spheroid L = 1.0 m, D = 0.2 m, ρ = 1025 kg/m³ (neutrally buoyant)",
    );
    row(
        "CG r_g",
        format!("{:?} m", rb.cg_m),
        "body origin at the CG (paper)",
    );
    row(
        "I_x, I_y, I_z",
        format!(
            "{}, {}, {} kg·m²",
            sig(i.ixx, 5),
            sig(i.iyy, 5),
            sig(i.izz, 5)
        ),
        "uniform solid spheroid",
    );
    row(
        "X_u̇, Y_v̇, Z_ẇ",
        format!(
            "{}, {}, {} kg",
            sig(am[0][0], 5),
            sig(am[1][1], 5),
            sig(am[2][2], 5)
        ),
        "Lamb's k-factors at L/D = 5 (Fossen 2021 §8.4.2)",
    );
    row(
        "K_ṗ, M_q̇, N_ṙ",
        format!(
            "{}, {}, {} kg·m²",
            sig(am[3][3], 5),
            sig(am[4][4], 5),
            sig(am[5][5], 5)
        ),
        "K_ṗ = 0 (body of revolution); −k′I_y",
    );
    let lin = p.damping.linear.map(|v| sig(v, 4)).join(", ");
    row(
        "linear damping X_u … N_r",
        format!("[{lin}]"),
        "stated assumption (the paper gives none)",
    );
    let quad = p.damping.quadratic.map(|v| sig(v, 4)).join(", ");
    row(
        "quadratic damping X_u\\|u\\| … N_r\\|r\\|",
        format!("[{quad}]"),
        "paper Eq. 11, −½ρAC_D (C_D 0.2 axial, 1.1 cross-flow), strip theory for pitch/yaw, roll assumed",
    );
    for (k, t) in d.layout.thrusters().iter().enumerate() {
        row(
            &format!("thruster {} ({})", k + 1, THRUSTER_NAMES[k]),
            format!(
                "r = {:?} m, tilt about {:?}, thrust [{}, {}] N, servo {} rad/s, T = {} s",
                t.position_m,
                t.tilt_axis,
                sig(t.thrust_min_n, 3),
                sig(t.thrust_max_n, 3),
                sig(t.tilt_rate_max_rad_s, 4),
                sig(t.thrust_time_constant_s, 3)
            ),
            "stated assumption (the paper gives no thruster geometry or limits)",
        );
    }
    md
}

fn report_md(d: &Data, parts: &[&str; 6]) -> String {
    let [claims, errata, abl, steps, alloc, rob] = *parts;
    let base = d
        .run("baseline")
        .and_then(|r| r.scenario.as_ref())
        .map(conditions)
        .unwrap_or_default();
    let mut md = String::new();
    let _ = write!(
        md,
        "# HM-AUV: the paper's claims, errata and ablations\n\n\
         *Generated by `{REPORT_COMMAND}` from the workspace's model, allocation, control and scenario crates; do not edit by hand. \
         Every number below comes from the run that wrote this file (the test `regress_committed_report_is_current` fails when it is stale).*\n\n\
         Paper: *Advancing the Control for a Highly Maneuverable Autonomous Underwater Vehicle (HM-AUV)*; equation numbers refer to it.\n\n\
         ## Reproduce\n\n```sh\n{REPORT_COMMAND}\n```\n\n\
         (`.cargo/config.toml` aliases `xtask` to `run --package xtask --profile xtask --`, a release build with thin LTO.) Inputs: `vehicles/hm_auv.toml` and the bundled `scenarios/*.toml`; outputs: this file, `figures/*.png|svg`, `*.csv`.\n\n\
         **Baseline** (`scenarios/spiral.toml`, 80 s, metrics after a 10 s transient): {base}. Gains by pole placement (ω_n = 2 rad/s, ζ = 1).\n\n\
         ## 1. Claims\n\n{claims}\n\
         ### Claim 1: per-DOF steps\n\n{steps}\n\
         ## 2. Errata\n\n{errata}\n\
         ### Allocation residuals (Eq. 17–20)\n\n{alloc}\n\
         ## 3. Ablations of the spiral\n\n{abl}\n\
         ![ablations](figures/ablations.png)\n\n\
         **How precise these figures are.** The configurations that do not track (the as-printed allocation and PID, and the PID above ω_n ≈ 2.5 rad/s) are chaotic: \
         a change of the code that alters results only in the last bit of rounding (the hot-path optimisation of issue 7) changes their figures at the percent level or more, \
         and can move a run across the divergence limits. Read them as qualitative (does not track, or fails), not as precise values. \
         The configurations that track forget rounding: they are checked against the unoptimised evaluation to 1e-12 relative, with a stated, measured exception for the start from rest \
         (`crates/scenarios/tests/val_fast_path.rs`).\n\n\
         ## 4. Robustness and sensitivity\n\n{rob}\n\
         ## 5. Figures\n\n\
         Baseline, in the manner of the paper's Fig. 4–6 (desired blue, simulated red):\n\n\
         ![trajectory](figures/baseline_trajectory.png)\n\n![translation](figures/baseline_translation.png)\n\n![rotation](figures/baseline_rotation.png)\n\n![actuators](figures/baseline_actuators.png)\n\n\
         Everything as printed (`scenarios/spiral_as_published.toml`), when the run finishes:\n\n\
         ![trajectory](figures/as_published_trajectory.png)\n\n![rotation](figures/as_published_rotation.png)\n\n![actuators](figures/as_published_actuators.png)\n\n\
         Claim 5, the pitch error with and without Eq. 18:\n\n![eq18](figures/eq18_pitch.png)\n\n\
         SVG versions sit next to each PNG.\n\n\
         ## 6. Vehicle parameters\n\n\
         The paper's Table 2 is empty; every number is derived from stated geometry or is a stated assumption (`vehicles/hm_auv.toml`, reproduced below).\n\n{}\n\
         <details><summary>vehicles/hm_auv.toml</summary>\n\n```toml\n{}```\n\n</details>\n",
        vehicle_md(d),
        d.vehicle_text
    );
    md
}

/// Section 4: the sweeps' table, the histograms, the sensitivity; and the
/// two CSVs (robustness.csv, sensitivity.csv).
fn robustness_md(d: &Data) -> (String, String, String) {
    let thr = ROT_BOUND;
    let mut md = String::new();
    let mut csv = csv_line(
        &[
            "controller",
            "condition",
            "sweep",
            "scenario",
            "runs",
            "completed",
            "failed",
            "pass_rate",
            "rot_nrmse_p5",
            "rot_nrmse_p50",
            "rot_nrmse_p95",
            "rot_nrmse_max",
            "median_nrmse_phi",
            "median_nrmse_theta",
            "median_nrmse_psi",
            "trans_rms_p5_m",
            "trans_rms_p50_m",
            "trans_rms_p95_m",
            "trans_rms_max_m",
            "error",
        ]
        .map(String::from),
    );
    let _ = write!(
        md,
        "Monte Carlo sweeps (`sweeps/*.toml`, seeded, the number of runs in the table's `runs` column, run in-process with `hmauv_scenarios::sweep`; \
         `cargo xtask sweep sweeps/<name>.toml` writes the per-run CSV). The *plant* is perturbed — every added-mass and damping derivative × (1 + U(−a, a)), \
         CG and CB each moved by up to a/20 m per axis (5 mm at ±10 %, 10 mm at ±20 %; as set in each sweep file), or a constant horizontal current from a uniformly random direction — while the controller and allocator keep the nominal model. \
         Controllers: the PID with Nelder–Mead-tuned gains (`scenarios/spiral_tuned.toml`; the paper also tuned its gains, in Simulink) and the strongest controller, sliding mode \
         (`scenarios/spiral_sliding_mode.toml`). Pass: the largest rotational NRMSE (by range of η_d, t ≥ 10 s) below {}; a failed run counts as not passing.\n\n\
         | controller | condition | runs | completed | failed | pass rate (rot. NRMSE < {}) | rot. NRMSE p50 | p95 | max | median NRMSE φ, θ, ψ | trans. RMS p50 | p95 | max |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        pct(thr),
        pct(thr)
    );
    let mut failures = Vec::new();
    for s in &d.sweeps {
        let c = &s.case;
        match &s.summary {
            Ok(m) => {
                let r = &m.rotational_nrmse_percentiles;
                let t = &m.translational_rms_percentiles_m;
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | **{}** | {} | {} | {} | {} | {} m | {} m | {} m |",
                    c.controller,
                    c.condition,
                    m.runs,
                    m.completed,
                    m.failures.len(),
                    pct(m.pass_rate),
                    pct(r[1]),
                    pct(r[2]),
                    pct(r[3]),
                    s.median_rot_dof().map(pct).join(", "),
                    sig(t[1], 3),
                    sig(t[2], 3),
                    sig(t[3], 3)
                );
                for (run, msg) in m.failures.iter().take(3) {
                    failures.push(format!("{} run {run}: {}", c.file, msg));
                }
                if m.failures.len() > 3 {
                    failures.push(format!("{}: {} more", c.file, m.failures.len() - 3));
                }
                let mut f = vec![
                    c.controller.to_owned(),
                    c.condition.to_owned(),
                    c.file.to_owned(),
                    s.scenario.clone(),
                    m.runs.to_string(),
                    m.completed.to_string(),
                    m.failures.len().to_string(),
                    format!("{:?}", m.pass_rate),
                ];
                f.extend(
                    r.iter()
                        .chain(&s.median_rot_dof())
                        .chain(t)
                        .map(|v| format!("{v:?}")),
                );
                f.push(String::new());
                csv.push_str(&csv_line(&f));
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| {} | {} | — | — | — | **sweep failed**: {} | — | — | — | — | — | — | — |",
                    c.controller,
                    c.condition,
                    cell(e)
                );
                let mut f = vec![
                    c.controller.to_owned(),
                    c.condition.to_owned(),
                    c.file.to_owned(),
                    s.scenario.clone(),
                ];
                f.extend(std::iter::repeat_n(String::new(), 15));
                f.push(e.clone());
                csv.push_str(&csv_line(&f));
            }
        }
    }
    md.push('\n');
    if failures.is_empty() {
        md.push_str("No run of any sweep failed.\n\n");
    } else {
        let _ = writeln!(md, "Failed runs (reason as recorded):\n");
        for f in &failures {
            let _ = writeln!(md, "- {}", cell(f));
        }
        md.push('\n');
    }
    let model_dofs: Vec<String> = d
        .sweeps
        .iter()
        .filter(|s| s.case.condition.contains("model") && !s.rot_dof.is_empty())
        .map(|s| {
            let m = s.median_rot_dof();
            let k = (0..3).max_by(|&a, &b| m[a].total_cmp(&m[b])).unwrap_or(0);
            format!("{}: {}", s.case.file, DOF_NAMES[3 + k])
        })
        .collect();
    let _ = write!(
        md,
        "The median-per-DOF column shows which angle decides. Largest median under model uncertainty — {}. \
         A plausible cause (not isolated here): the CG and CB offsets add a restoring roll moment that the controllers' nominal model lacks, \
         acting on the vehicle's smallest inertia (I_x, K_ṗ = 0).\n\n",
        model_dofs.join("; ")
    );
    md.push_str("![robustness histograms](figures/robustness_histograms.png)\n\n");

    // Sensitivity.
    let mut scsv = csv_line(
        &[
            "parameter",
            "value",
            "status",
            "rot_nrmse_range_max",
            "trans_rms_max_m",
            "claim3_holds",
            "error",
        ]
        .map(String::from),
    );
    let _ = write!(
        md,
        "### Sensitivity\n\n\
         The baseline spiral (`{}`, PID, exact allocation, dynamic actuators) with one thing changed: the PID's pole-placement bandwidth ω_n \
         (ζ = 1, integral pole at −ω_n/5; baseline 2 rad/s), or every thruster's thrust limit scaled from the nominal ±40 N \
         (the plant's actuators saturate at the scaled limit; the allocator keeps the nominal layout, as in the sweeps). Errors after the 10 s transient.\n\n\
         | parameter | value | rot. NRMSE max | trans. RMS max | claim 3 (< {}) |\n|---|---|---|---|---|\n",
        robustness::SENS_BASE,
        pct(thr)
    );
    for p in &d.sens {
        let (name, val) = match p.kind {
            SensKind::Bandwidth => ("PID ω_n", format!("{} rad/s", sig(p.x, 3))),
            SensKind::ThrustLimit => (
                "thrust limit",
                format!("× {} (±{} N)", sig(p.x, 3), sig(40.0 * p.x, 3)),
            ),
        };
        match &p.outcome {
            Ok((rot, tr)) => {
                let _ = writeln!(
                    md,
                    "| {name} | {val} | {} | {} m | {} |",
                    pct(*rot),
                    sig(*tr, 3),
                    if *rot < thr { "holds" } else { "fails" }
                );
                scsv.push_str(&csv_line(&[
                    p.kind.key().to_owned(),
                    format!("{:?}", p.x),
                    "ok".into(),
                    format!("{rot:?}"),
                    format!("{tr:?}"),
                    (*rot < thr).to_string(),
                    String::new(),
                ]));
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| {name} | {val} | — | — | **run failed**: {} |",
                    cell(e)
                );
                scsv.push_str(&csv_line(&[
                    p.kind.key().to_owned(),
                    format!("{:?}", p.x),
                    "failed".into(),
                    String::new(),
                    String::new(),
                    "false".into(),
                    e.clone(),
                ]));
            }
        }
    }
    md.push('\n');
    for (kind, what, unit) in [
        (SensKind::Bandwidth, "PID bandwidth ω_n", " rad/s"),
        (SensKind::ThrustLimit, "thrust-limit scale", ""),
    ] {
        let cr = robustness::crossings(&d.sens, kind);
        let txt = if cr.is_empty() {
            let all = d
                .sens
                .iter()
                .filter(|p| p.kind == kind)
                .all(|p| p.outcome.as_ref().is_ok_and(|v| v.0 < thr));
            if all {
                "the claim holds at every value tried".to_owned()
            } else {
                "the claim fails at every value tried".to_owned()
            }
        } else {
            cr.iter()
                .map(|(a, b, x, up)| {
                    let at = x.map_or("a failed run".to_owned(), |x| {
                        format!("≈ {}{unit} (interpolated)", sig(x, 3))
                    });
                    format!(
                        "between {}{unit} and {}{unit} the claim {} ({at})",
                        sig(*a, 3),
                        sig(*b, 3),
                        if *up {
                            "starts to hold"
                        } else {
                            "stops holding"
                        }
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let _ = writeln!(md, "- **{what}**: {txt}.");
    }
    md.push_str(
        "\nThe curves are not monotonic: as in the ablations, the violent start from rest decides the t ≥ 10 s numbers, \
         and a small change (ω_n, a thrust limit that clips the first seconds) can move them several times over; \
         the crossings above are those of this grid, not smooth thresholds.\n",
    );
    md.push_str("\n![sensitivity](figures/sensitivity.png)\n\nValues: `robustness.csv`, `sensitivity.csv`.\n");
    (md, csv, scsv)
}

fn snapshot(d: &Data) -> String {
    let mut s = String::from(
        "# metric tables, 3 significant figures (regenerate: cargo xtask report; review with cargo insta review)\n\n## ablations: id status | rms after transient x y z (m) phi theta psi (rad) | rot_nrmse_max trans_rms_max nan_periods\n",
    );
    for r in d.ablations.iter().chain(&d.steps) {
        match r.result() {
            Some(x) => {
                let a = &x.metrics.after_transient;
                let _ = writeln!(
                    s,
                    "{} ok | {} | {} {} {}",
                    r.spec.id,
                    a.iter()
                        .map(|m| snap(m.rms, 3))
                        .collect::<Vec<_>>()
                        .join(" "),
                    snap(rot_nrmse(x), 3),
                    snap(trans_rms(x), 3),
                    x.alloc_nan_periods
                );
            }
            None => {
                let _ = writeln!(s, "{} failed", r.spec.id);
            }
        }
    }
    let e = &d.energy;
    let _ = writeln!(
        s,
        "\n## energy drift: correct_rk4 eq10_rk4 correct_euler eq10_euler\n{} {} {} {}",
        snap(e.correct_rk4, 3),
        snap(e.eq10_rk4, 3),
        snap(e.correct_euler, 3),
        snap(e.eq10_euler, 3)
    );
    let _ = writeln!(
        s,
        "\n## J label swap: mean max\n{} {}",
        snap(d.swap.mean, 3),
        snap(d.swap.max, 3)
    );
    let _ = writeln!(
        s,
        "\n## B: rank cond sigma_min\n{} {} {}",
        d.ctrl.rank,
        snap(d.ctrl.cond, 3),
        snap(d.ctrl.sigma_min, 3)
    );
    let _ = writeln!(
        s,
        "\n## robustness: sweep completed failed pass_rate rot_p50 rot_p95 trans_p50"
    );
    for r in &d.sweeps {
        match &r.summary {
            Ok(m) => {
                let _ = writeln!(
                    s,
                    "{} {} {} {} {} {} {}",
                    r.case.file,
                    m.completed,
                    m.failures.len(),
                    snap(m.pass_rate, 3),
                    snap(m.rotational_nrmse_percentiles[1], 3),
                    snap(m.rotational_nrmse_percentiles[2], 3),
                    snap(m.translational_rms_percentiles_m[1], 3)
                );
            }
            Err(_) => {
                let _ = writeln!(s, "{} failed", r.case.file);
            }
        }
    }
    let _ = writeln!(s, "\n## sensitivity: parameter value rot trans");
    for p in &d.sens {
        match &p.outcome {
            Ok((rot, tr)) => {
                let _ = writeln!(
                    s,
                    "{} {} {} {}",
                    p.kind.key(),
                    p.x,
                    snap(*rot, 3),
                    snap(*tr, 3)
                );
            }
            Err(_) => {
                let _ = writeln!(s, "{} {} failed", p.kind.key(), p.x);
            }
        }
    }
    let _ = writeln!(s, "\n## allocation: name nan_count mean median");
    for (n, st) in &d.alloc {
        let _ = writeln!(
            s,
            "{n} {} {} {}",
            st.nan_count,
            snap(st.mean, 3),
            snap(st.median, 3)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Window metrics against a hand computation: constant error 0.1 m in
    /// x over a desired range of 2 m gives RMS 0.1, NRMSE 0.05; samples
    /// before t0 are ignored.
    #[test]
    fn val_window_metrics_hand() {
        let row = |t: f64, xd: f64, x: f64| hmauv_scenarios::LogRow {
            t_s: t,
            eta: [x, 0.0, 0.0, 0.0, 0.0, 0.0],
            eta_d: [xd, 0.0, 0.0, 0.0, 0.0, 0.0],
            nu: [0.0; 6],
            tau_cmd: [0.0; 6],
            tau_applied: [0.0; 6],
            thrust_n: [0.0; 3],
            tilt_rad: [0.0; 3],
        };
        let log = [row(0.0, 0.0, 5.0), row(1.0, -1.0, -1.1), row(2.0, 1.0, 0.9)];
        let w = window_metrics(&log, 1.0);
        approx::assert_relative_eq!(w[0].0, 0.1, max_relative = 1e-12);
        approx::assert_relative_eq!(w[0].1, 0.05, max_relative = 1e-12);
        assert!(w[4].1.is_nan());
    }
}
