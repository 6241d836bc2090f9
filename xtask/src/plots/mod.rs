//! The report's own figures, drawn on `hmauv_plot`'s figures and panels:
//! [`bars`] the ablation chart, [`study`] the robustness study's forest and
//! distributions, [`tornado`] its one-at-a-time changes, [`sensitivity`]
//! the sensitivity curves. The time series (Fig. 4–6, the actuators, the
//! roll animation) are `hmauv_plot`'s.

pub mod bars;
pub mod sensitivity;
pub mod study;
pub mod tornado;

pub use bars::{AblationFigure, Bar};
pub use sensitivity::SensitivityFigure;
pub use study::{Distribution, DistributionFigure, ForestFigure, Metric};
pub use tornado::TornadoFigure;
