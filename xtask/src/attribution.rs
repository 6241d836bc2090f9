//! Which drawn parameter drives a sweep's rotational error: Spearman's rank
//! correlation of each drawn (and derived) quantity with the run's largest
//! rotational NRMSE, with its 95 % interval, and the one-at-a-time bars
//! that cross the claim's threshold. Computation only; the report formats.
//!
//! A failed run counts as the worst error (rank +∞): a parameter that makes
//! runs fail is one that breaks the claim.

use hmauv_scenarios::Parameter;
use hmauv_scenarios::{Z95, holm, spearman, spearman_interval, spearman_p_value};

use crate::study::{Bar, CaseResult};

/// A quantity of a run that the error may depend on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A drawn parameter.
    Drawn(Parameter),
    /// δBG = δz_G − δz_B, m (z down: > 0 lowers the CG below the CB).
    MetacentricChange,
    /// The current's north component, m/s.
    CurrentNorth,
    /// The current's east component, m/s.
    CurrentEast,
}

impl Quantity {
    /// Label for tables.
    pub fn label(self) -> String {
        match self {
            Quantity::Drawn(p) => p.label(),
            Quantity::MetacentricChange => "δBG = δz_G − δz_B".into(),
            Quantity::CurrentNorth => "current north".into(),
            Quantity::CurrentEast => "current east".into(),
        }
    }
}

/// One quantity's rank correlation with the rotational error.
#[derive(Debug, Clone, PartialEq)]
pub struct Correlation {
    /// The quantity.
    pub quantity: Quantity,
    /// Spearman's ρ.
    pub rho: f64,
    /// Its 95 % interval (Fisher transform), for this correlation alone.
    pub ci95: [f64; 2],
    /// Its two-sided p-value against ρ = 0 (the same transform).
    pub p_value: f64,
    /// The p-value after Holm's correction over every correlation of the
    /// study ([`holm_over_study`]); equal to `p_value` until then.
    pub p_holm: f64,
}

impl Correlation {
    /// Significant at the family-wise 5 % level after Holm's correction.
    pub fn significant(&self) -> bool {
        self.p_holm < FAMILY_LEVEL
    }
}

/// The family-wise error rate the correlations are judged at.
pub const FAMILY_LEVEL: f64 = 0.05;

/// Holm's correction (Holm 1979) over every correlation of every sweep:
/// one family, since a reader scans them all for "what drives the error".
/// Sets each [`Correlation::p_holm`].
pub fn holm_over_study(per_sweep: &mut [Vec<Correlation>]) {
    let p: Vec<f64> = per_sweep.iter().flatten().map(|c| c.p_value).collect();
    let adjusted = holm(&p);
    for (c, a) in per_sweep.iter_mut().flatten().zip(adjusted) {
        c.p_holm = a;
    }
}

/// The quantities a sweep draws, and the derived ones it implies: δBG when
/// vertical offsets are drawn, the current's components when its direction
/// is (a direction is circular; its components are not).
fn quantities(c: &CaseResult) -> Vec<Quantity> {
    let u = &c.uncertainty;
    let mut q: Vec<Quantity> = Parameter::all()
        .into_iter()
        .filter(|p| p.support(u).is_some())
        .filter(|p| *p != Parameter::CurrentDirection)
        .map(Quantity::Drawn)
        .collect();
    if u.cg_offset_m > 0.0 || u.cb_offset_m > 0.0 {
        q.push(Quantity::MetacentricChange);
    }
    if Parameter::CurrentDirection.support(u).is_some() {
        q.push(Quantity::CurrentNorth);
        q.push(Quantity::CurrentEast);
    }
    q
}

/// Column of each drawn parameter in a run's recorded parameters
/// ([`Parameter::all`] order), looked up once per sweep.
struct Columns(Vec<Parameter>);

impl Columns {
    fn new() -> Self {
        Self(Parameter::all())
    }

    fn index(&self, p: Parameter) -> usize {
        self.0
            .iter()
            .position(|&q| q == p)
            .expect("every parameter is in Parameter::all")
    }

    /// The value of `q` in a run's recorded parameters.
    fn value(&self, q: Quantity, params: &[f64]) -> f64 {
        let get = |p: Parameter| params[self.index(p)];
        match q {
            Quantity::Drawn(p) => get(p),
            Quantity::MetacentricChange => {
                get(Parameter::CgOffset(2)) - get(Parameter::CbOffset(2))
            }
            Quantity::CurrentNorth => {
                get(Parameter::CurrentSpeed) * get(Parameter::CurrentDirection).cos()
            }
            Quantity::CurrentEast => {
                get(Parameter::CurrentSpeed) * get(Parameter::CurrentDirection).sin()
            }
        }
    }
}

/// Every quantity's rank correlation with the run's rotational error
/// (failed runs ranked worst), strongest |ρ| first; quantities that are
/// constant over the sweep have none and are left out. Uncorrected: see
/// [`holm_over_study`].
pub fn correlations(c: &CaseResult) -> Vec<Correlation> {
    let err: Vec<f64> = c
        .runs
        .iter()
        .map(|r| r.rot.unwrap_or(f64::INFINITY))
        .collect();
    let n = err.len();
    let columns = Columns::new();
    let mut out: Vec<Correlation> = quantities(c)
        .into_iter()
        .filter_map(|quantity| {
            let x: Vec<f64> = c
                .runs
                .iter()
                .map(|r| columns.value(quantity, &r.params))
                .collect();
            let rho = spearman(&x, &err)?;
            let ci95 = spearman_interval(rho, n, Z95)?;
            let p_value = spearman_p_value(rho, n)?;
            Some(Correlation {
                quantity,
                rho,
                ci95,
                p_value,
                p_holm: p_value,
            })
        })
        .collect();
    out.sort_by(|a, b| b.rho.abs().total_cmp(&a.rho.abs()));
    out
}

/// The one-at-a-time bars ordered by their span (largest first; a failed
/// end counts as an infinite span).
pub fn bars_by_span(c: &CaseResult) -> Vec<&Bar> {
    let span = |b: &Bar| match b.rot {
        [Some(a), Some(z)] => (a - z).abs(),
        _ => f64::INFINITY,
    };
    let mut v: Vec<&Bar> = c.tornado.bars.iter().collect();
    v.sort_by(|a, b| span(b).total_cmp(&span(a)));
    v
}

/// The bars whose parameter alone, at one of its bounds, puts the
/// rotational error on the other side of `threshold` from the midpoint's
/// (a failed end counts as above it).
pub fn crossing_bars(c: &CaseResult, threshold: f64) -> Vec<&Bar> {
    let Some(mid) = c.tornado.mid else {
        return Vec::new();
    };
    let below = |v: Option<f64>| v.is_some_and(|x| x < threshold);
    bars_by_span(c)
        .into_iter()
        .filter(|b| b.rot.iter().any(|&r| below(r) != (mid < threshold)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::{Case, SweepRun, Tornado, cases};
    use hmauv_scenarios::Uncertainty;

    fn case(errors: &[Option<f64>], cg_z: &[f64]) -> CaseResult {
        let n = Parameter::all().len();
        let runs: Vec<SweepRun> = errors
            .iter()
            .zip(cg_z)
            .enumerate()
            .map(|(run, (&rot, &z))| {
                let columns = Columns::new();
                let mut params = vec![1.0; n];
                params[columns.index(Parameter::CgOffset(2))] = z;
                params[columns.index(Parameter::CbOffset(2))] = 0.0;
                SweepRun {
                    run,
                    params,
                    rot,
                    trans_m: rot,
                    rot_dof: None,
                    tally: match rot {
                        Some(v) => hmauv_scenarios::RunTally::Completed {
                            rotational_nrmse_range_max: v,
                            translational_rms_max_m: v,
                            lost: None,
                            criteria: Vec::new(),
                        },
                        None => hmauv_scenarios::RunTally::Failed("failed".into()),
                    },
                }
            })
            .collect();
        let case: Case = cases()[0];
        CaseResult {
            case,
            scenario: String::new(),
            uncertainty: Uncertainty {
                cg_offset_m: 0.01,
                ..Uncertainty::default()
            },
            summary: hmauv_scenarios::summarize_tallies(
                "",
                runs.iter().map(|r: &SweepRun| (r.run, r.tally.clone())),
                &hmauv_scenarios::Judge::claim(0.05),
            ),
            runs,
            tornado: Tornado {
                mid: None,
                bars: Vec::new(),
            },
            observer_input: None,
            attitude: None,
        }
    }

    /// An error that rises with δz_G (a failed run at the top counts as the
    /// worst) correlates perfectly with CG z and with δBG; the drawn
    /// quantities are CG x, y, z and δBG only.
    #[test]
    fn val_monotone_dependence_found() {
        let z: Vec<f64> = (0..20).map(|i| -0.01 + 0.001 * i as f64).collect();
        let mut e: Vec<Option<f64>> = (0..20).map(|i| Some(0.01 * i as f64)).collect();
        e[19] = None;
        let c = case(&e, &z);
        let cor = correlations(&c);
        let names: Vec<Quantity> = cor.iter().map(|k| k.quantity).collect();
        assert!(names.contains(&Quantity::Drawn(Parameter::CgOffset(2))));
        assert!(names.contains(&Quantity::MetacentricChange));
        // CG x and y are constant (1.0) in this synthetic sweep: no ρ.
        assert_eq!(cor.len(), 2);
        for k in &cor {
            approx::assert_relative_eq!(k.rho, 1.0, max_relative = 1e-12);
            assert!(k.significant());
        }
    }
}
