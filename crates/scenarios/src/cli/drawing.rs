//! `hmauv plot` and `hmauv animate`: a run's figures, from a scenario run
//! here or from a finished run's folder read back.

use std::path::Path;

use crate::{Ours, Scenario, Setup, check_replaceable, ensure_folder};
use crate::{write_atomic, write_replacing};

use super::commands::RUN_FILES;
use super::say_line;

/// Refuses a frame step that is not positive or gives more than
/// [`hmauv_plot::MAX_FRAMES`] frames over a run of `duration_s`.
fn check_frame_step(frame_step_s: f64, duration_s: f64) -> Result<(), String> {
    let frames = duration_s / frame_step_s + 1.0;
    if !(frame_step_s > 0.0 && frame_step_s.is_finite()) || frames > hmauv_plot::MAX_FRAMES as f64 {
        return Err(format!(
            "--frame-step-s {}: must be > 0 and give at most {} frames over the {} s run",
            hmauv_model::num(frame_step_s),
            hmauv_plot::MAX_FRAMES,
            hmauv_model::sig6(&duration_s)
        ));
    }
    Ok(())
}

/// The span of a read-back run, s.
fn logged_span_s(run: &crate::RunLog) -> f64 {
    match (run.samples.first(), run.samples.last()) {
        (Some(a), Some(b)) => b.t_s - a.t_s,
        _ => 0.0,
    }
}

/// `hmauv plot`: a scenario file is run with its log kept; a run folder is
/// read back ([`crate::RunLog`]). The run's figures ([`crate::figures_of`])
/// are written each atomically.
pub(super) fn cmd_plot(
    scenario: &Path,
    out: Option<&Path>,
    frame_step_s: f64,
) -> Result<(), String> {
    let settings = crate::FigureSettings {
        frame_step_s,
        ..Default::default()
    };
    let (name, files, out) = if scenario.is_dir() {
        let run = crate::RunLog::read(scenario).map_err(|e| e.to_string())?;
        check_frame_step(frame_step_s, logged_span_s(&run))?;
        let layout = run.layout().map_err(|e| e.to_string())?;
        let files = crate::figures_of(
            &run.samples,
            layout.as_ref(),
            run.transient_s,
            &run.name,
            &settings,
        )
        .map_err(|e| format!("{}: {e}", scenario.display()))?;
        (run.name, files, out.unwrap_or(scenario).to_path_buf())
    } else {
        let out = out.ok_or_else(|| {
            format!(
                "plot {}: a scenario file needs --out DIR (a run folder is drawn into itself)",
                scenario.display()
            )
        })?;
        let sc = Scenario::load(scenario).map_err(|e| e.to_string())?;
        let setup = Setup::from_scenario(&sc).map_err(|e| e.to_string())?;
        check_frame_step(frame_step_s, setup.duration_s())?;
        let mut log = Vec::new();
        crate::run(&setup, Some(&mut log)).map_err(|e| format!("{}: {e}", sc.file))?;
        let files = crate::run_figures(&setup, &log, &sc.spec.scenario.name, &settings)
            .map_err(|e| format!("{}: {e}", sc.file))?;
        (sc.spec.scenario.name.clone(), files, out.to_path_buf())
    };
    let out = out.as_path();
    ensure_folder(out).map_err(|e| e.to_string())?;
    debug_assert!(files.iter().all(|f| RUN_FILES.contains(&f.name.as_str())));
    for f in &files {
        let p = out.join(&f.name);
        write_atomic(&p, &f.bytes).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    say!(
        "{}: {} files ({}) -> {}",
        name,
        files.len(),
        files
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        out.display()
    );
    Ok(())
}

/// A GIF `hmauv animate` may replace: a GIF file (its signature).
const GIF_FILE: Ours = Ours::WrittenBy {
    by: "hmauv animate (a GIF file)",
    test: |head| head.starts_with("GIF89a") || head.starts_with("GIF87a"),
};

/// `hmauv animate`: a finished run's body axes and thrust vectors, read
/// back from its folder, as one GIF.
pub(super) fn cmd_animate(
    run_dir: &Path,
    out: &Path,
    frame_step_s: f64,
    size_px: u32,
) -> Result<(), String> {
    check_replaceable(out, GIF_FILE).map_err(|e| format!("{}: {e}", out.display()))?;
    let run = crate::RunLog::read(run_dir).map_err(|e| e.to_string())?;
    check_frame_step(frame_step_s, logged_span_s(&run))?;
    let layout = run.layout().map_err(|e| e.to_string())?.ok_or_else(|| {
        format!(
            "{}: the run's vehicle has no thrusters to draw",
            run_dir.display()
        )
    })?;
    let (first, last) = match (run.samples.first(), run.samples.last()) {
        (Some(a), Some(b)) => (a.t_s, b.t_s),
        _ => return Err(format!("{}: the run has no sample", run_dir.display())),
    };
    let title = format!("Body axes and thrusts — {}", run.name);
    let gif = hmauv_plot::render_gif(&hmauv_plot::Animation {
        log: &run.samples,
        layout: &layout,
        title: &title,
        span_s: (first, last),
        frame_step_s,
        frame_delay_ms: crate::FigureSettings::default().frame_delay_ms,
        size_px: (size_px, size_px),
    })
    .map_err(|e| format!("{}: {e}", run_dir.display()))?;
    write_replacing(out, &gif, GIF_FILE).map_err(|e| format!("{}: {e}", out.display()))?;
    say!(
        "{}: {} s animated, a frame every {} s -> {}",
        run.name,
        hmauv_model::sig6(&(last - first)),
        hmauv_model::num(frame_step_s),
        out.display()
    );
    Ok(())
}
