//! `Allocator`: the four allocators of `hmauv_alloc` on arrays of wrenches.

use hmauv_alloc::{AllocStatus, BoxedAllocator, Layout};
use hmauv_model::BodyWrench;
use hmauv_scenarios::AllocatorChoice;
use hmauv_scenarios::make_allocator;
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors;
use crate::model::{Rows, Vehicle, broadcast, to_array};

/// The allocator names, as the scenario files spell them.
pub(crate) const NAMES: [&str; 4] = ["exact", "constrained", "as_published", "paper_corrected"];

/// The choice a name stands for.
pub(crate) fn choice(kind: &str) -> PyResult<AllocatorChoice> {
    Ok(match kind {
        "exact" => AllocatorChoice::Exact,
        "constrained" => AllocatorChoice::Constrained,
        "as_published" => AllocatorChoice::AsPublished,
        "paper_corrected" => AllocatorChoice::PaperCorrected,
        other => {
            return Err(errors::value(format!(
                "unknown allocator `{other}`; expected one of {NAMES:?}"
            )));
        }
    })
}

fn status_name(s: AllocStatus) -> &'static str {
    match s {
        AllocStatus::Unconstrained => "unconstrained",
        AllocStatus::NotANumber => "not_a_number",
        AllocStatus::ExactWithinLimits => "exact_within_limits",
        AllocStatus::Optimized => "optimized",
        AllocStatus::SolverFallback => "solver_fallback",
    }
}

/// A thrust allocator for a vehicle's thrusters (any layout; the paper's
/// three tilting thrusters: right, left, tail): τ = B u with u the
/// thrusters' force components (τ = [X Y Z K M N]).
///
/// `kind`:
///
/// * `"exact"`: the minimum-norm u (B⁻¹τ when B is square), then thrust and
///   tilt per thruster (no limits).
/// * `"constrained"`: the attainable wrench closest to τ (an exact
///   active-set QP) within the thrust limits and the tilt
///   the servo reaches in `control_period_s` from `current_tilt`; equals
///   `exact` inside the limits.
/// * `"as_published"`: paper Eq. 17–20 as printed (defects and NaN
///   included: status `"not_a_number"`); the paper's arrangement only.
/// * `"paper_corrected"`: the paper's superposition made consistent; the
///   paper's arrangement only.
///
/// Raises `InputError` when the vehicle has no valid `[thrusters]` table,
/// `AllocationError` when the allocator cannot be built for it.
#[pyclass(module = "hmauv._hmauv")]
pub(crate) struct Allocator {
    inner: BoxedAllocator,
}

#[pymethods]
impl Allocator {
    #[new]
    #[pyo3(signature = (kind, vehicle, control_period_s=0.01))]
    fn new(kind: &str, vehicle: &Vehicle, control_period_s: f64) -> PyResult<Self> {
        let c = choice(kind)?;
        let layout =
            Layout::from_vehicle(vehicle.inner.params(), &vehicle.file).map_err(errors::input)?;
        let inner = make_allocator(c, &layout, control_period_s)
            .map_err(errors::allocation)?
            .ok_or_else(|| errors::value("no allocator"))?;
        Ok(Self { inner })
    }

    /// The allocator's name (`exact`, `constrained`, `as_published`,
    /// `paper_corrected`).
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    /// The thrust configuration matrix B (6 × m, m force components),
    /// τ = B u.
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let b = self.inner.layout().b();
        let m = b.ncols();
        let data = (0..6)
            .flat_map(|i| (0..m).map(move |j| b[(i, j)]))
            .collect();
        to_array(py, data, &[], &[6, m])
    }

    /// Allocates each wrench of `tau` (..., 6), in order (the constrained
    /// allocator counts its QP solves). `current_tilt` (..., 3) or (3,),
    /// rad: the servos' present angles (default 0; only `constrained` uses
    /// them). Returns a dict of arrays with the leading shape of `tau`:
    /// `thrust_n` (..., n), `tilt_rad` (..., n), `produced` (..., 6) = B u
    /// of the commands, `status` (list of str, flat), `limited` (..., n)
    /// bool (a limit binds for that thruster), n the number of thrusters
    /// (3 for the paper's; `current_tilt` is then (..., n) or (n,)). Raises
    /// `AllocationError` for a non-finite wrench or tilt.
    #[pyo3(signature = (tau, current_tilt=None))]
    fn allocate<'py>(
        &mut self,
        py: Python<'py>,
        tau: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        current_tilt: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let k = self.inner.layout().len();
        let tau = Rows::read(&tau, 6, "tau")?;
        let tilt = match current_tilt {
            Some(t) => Rows::read(&t, k, "current_tilt")?,
            None => Rows {
                data: vec![0.0; k],
                lead: vec![],
                k,
            },
        };
        let lead = broadcast(&[(&tau, "tau"), (&tilt, "current_tilt")])?;
        let n: usize = lead.iter().product();
        let alloc = &mut self.inner;
        let out = py.detach(|| {
            let mut thrust = Vec::with_capacity(n * k);
            let mut tilt_out = Vec::with_capacity(n * k);
            let mut produced = Vec::with_capacity(n * 6);
            let mut status = Vec::with_capacity(n);
            let mut limited = Vec::with_capacity(n * k);
            for i in 0..n {
                let a = alloc
                    .allocate(&BodyWrench(tau.vec6(i)), tilt.row(i))
                    .map_err(|e| format!("wrench {i}: {e}"))?;
                thrust.extend_from_slice(&a.thrust_n);
                tilt_out.extend_from_slice(&a.tilt_rad);
                produced.extend_from_slice(a.produced.0.as_slice());
                status.push(status_name(a.status));
                limited.extend(a.binding.iter().map(|b| b.any()));
            }
            Ok::<_, String>((thrust, tilt_out, produced, status, limited))
        });
        let (thrust, tilt_out, produced, status, limited) = out.map_err(errors::allocation)?;
        let d = PyDict::new(py);
        d.set_item("thrust_n", to_array(py, thrust, &lead, &[k])?)?;
        d.set_item("tilt_rad", to_array(py, tilt_out, &lead, &[k])?)?;
        d.set_item("produced", to_array(py, produced, &lead, &[6])?)?;
        d.set_item("status", status)?;
        let mut shape = lead.clone();
        shape.push(k);
        let limited = numpy::PyArray1::from_vec(py, limited);
        d.set_item("limited", numpy::PyArrayMethods::reshape(&limited, shape)?)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Allocator({:?})", self.inner.name())
    }
}
