//! The report's figures, drawn with `hmauv_plot` and `crate::plots` from
//! the report data: single runs (`runs`: the paper's Fig. 4–6 per
//! controller, the roll animated, claim 5's pitch error, the controllers'
//! claim metrics, claim 1's steps), many runs (`study`: the grid, the
//! robustness study's pass rates, distributions and one-at-a-time
//! changes), and here the ablation and fleet bars and the sensitivity.

mod runs;
mod study;

pub use runs::{gallery, overlay_sentence};

use super::data::ReportData;
use super::metrics::{rot_nrmse, trans_rms};
use super::types::{ReportError, ReportFile};
use crate::plots::{AblationFigure, Bar, SensitivityFigure};
use hmauv_plot::{self as plots, PlotError};

/// The figure files, in the order drawn.
#[derive(Default)]
pub struct FigureFiles {
    files: Vec<ReportFile>,
}

impl FigureFiles {
    /// A figure drawn as PNG and SVG, as `figures/{name}.png|svg`.
    fn push(
        &mut self,
        name: &str,
        r: Result<(Vec<u8>, Vec<u8>), PlotError>,
    ) -> Result<(), ReportError> {
        let (png, svg) = r.map_err(|source| ReportError::Figure {
            name: name.into(),
            source,
        })?;
        for (ext, bytes) in [("png", png), ("svg", svg)] {
            self.files.push(ReportFile {
                path: format!("figures/{name}.{ext}"),
                bytes,
            });
        }
        Ok(())
    }

    /// An animation, as `figures/{name}.gif`.
    fn push_gif(&mut self, name: &str, r: Result<Vec<u8>, PlotError>) -> Result<(), ReportError> {
        let bytes = r.map_err(|source| ReportError::Figure {
            name: name.into(),
            source,
        })?;
        self.files.push(ReportFile {
            path: format!("figures/{name}.gif"),
            bytes,
        });
        Ok(())
    }
}

/// Every figure.
pub fn figures(d: &ReportData) -> Result<Vec<ReportFile>, ReportError> {
    let mut out = FigureFiles::default();
    runs::draw(d, &mut out)?;
    study::draw(d, &mut out)?;
    let bars: Vec<Bar> = d
        .ablations
        .iter()
        .map(|r| Bar {
            label: r.spec.id.to_owned(),
            rot_pct: r.result().map(|x| 100.0 * rot_nrmse(x)),
            trans_m: r.result().map(trans_rms),
        })
        .collect();
    out.push(
        "ablations",
        plots::render(&AblationFigure {
            title: "Spiral ablations: errors after the 10 s transient (log scale; red = baseline)",
            bars: &bars,
            red_prefix: "baseline",
        }),
    )?;
    let fleet_bars: Vec<Bar> = d
        .fleet
        .iter()
        .chain(&d.fleet_limited)
        .map(|r| Bar {
            label: format!(
                "{}{} · {}",
                if r.vehicle.starts_with("bluerov2") {
                    "BlueROV2"
                } else {
                    "HM-AUV"
                },
                if r.vehicle_override.is_some() {
                    " ±30.4 N"
                } else {
                    ""
                },
                r.pairing.controller
            ),
            rot_pct: Some(100.0 * r.result.metrics.rotational_nrmse_range_max()),
            trans_m: Some(r.result.metrics.translational_rms_max_m()),
        })
        .collect();
    out.push(
        "fleet",
        plots::render(&AblationFigure {
            title: "Two vehicles on the spiral: errors after the transient (log scale; red = BlueROV2 Heavy)",
            bars: &fleet_bars,
            red_prefix: "BlueROV2",
        }),
    )?;
    out.push(
        "sensitivity",
        plots::render(&SensitivityFigure {
            points: &d.sens,
            nominal_thrust_n: d.nominal_thrust_limit_n(),
            nominal_tilt_rate_rad_s: d.nominal_tilt_rate_rad_s(),
        }),
    )?;
    Ok(out.files)
}
