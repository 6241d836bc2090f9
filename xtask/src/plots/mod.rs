//! The report's own figures, drawn on `hmauv_plot`'s figures and panels:
//! [`bars`] the ablation chart, [`robustness`] the sweep histograms, the
//! tornado and the sensitivity curves. The time series (Fig. 4–6, the
//! actuators, the roll animation) are `hmauv_plot`'s.

pub mod bars;
pub mod robustness;

pub use bars::{AblationFigure, Bar};
pub use robustness::{ForestFigure, HistogramFigure, SensitivityFigure, TornadoFigure};
