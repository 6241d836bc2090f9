//! `Vehicle`: the 6-DOF model of `hmauv_model::Vehicle` on numpy arrays.
//!
//! Every method takes arrays whose last axis holds the 6 components
//! (ν = [u v w p q r], τ = [X Y Z K M N], η = [x y z φ θ ψ]) and any number
//! of leading (batch) axes; the result has the same leading axes.

use hmauv_model::rotation_ned_from_body;
use hmauv_model::{Body, BodyVelocity, BodyWrench, Ned, Rotation, Vec3};
use nalgebra::{Matrix6, Vector6};
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors;

/// Rows of `k` values: the array flattened to (n, k) as one contiguous
/// vector, and its leading shape.
pub(crate) struct Rows {
    pub(crate) data: Vec<f64>,
    pub(crate) lead: Vec<usize>,
    pub(crate) k: usize,
}

impl Rows {
    /// Reads an array whose last axis has length `k`.
    pub(crate) fn read(
        a: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        k: usize,
        what: &str,
    ) -> PyResult<Self> {
        let view = a.as_array();
        let shape = view.shape();
        if shape.last() != Some(&k) {
            return Err(errors::value(format!(
                "{what}: expected an array of shape (..., {k}), got {shape:?}"
            )));
        }
        let lead = shape[..shape.len() - 1].to_vec();
        Ok(Self {
            data: view.iter().copied().collect(),
            lead,
            k,
        })
    }

    /// Number of rows.
    pub(crate) fn n(&self) -> usize {
        self.data.len() / self.k
    }

    /// Row `i` (row 0 for every `i` of a single row: broadcasting).
    pub(crate) fn row(&self, i: usize) -> &[f64] {
        let i = if self.n() == 1 { 0 } else { i };
        &self.data[i * self.k..(i + 1) * self.k]
    }

    /// Row `i` as a 6-vector.
    pub(crate) fn vec6(&self, i: usize) -> Vector6<f64> {
        Vector6::from_column_slice(self.row(i))
    }
}

/// The common leading shape of several inputs: the inputs of more than one
/// row must agree; a single row (shape (k,) or (1, k)) goes with any.
pub(crate) fn broadcast(inputs: &[(&Rows, &str)]) -> PyResult<Vec<usize>> {
    let many: Vec<&(&Rows, &str)> = inputs.iter().filter(|(r, _)| r.n() != 1).collect();
    match many.first() {
        Some((first, _)) => {
            if many.iter().any(|(r, _)| r.lead != first.lead) {
                let names: Vec<String> = inputs
                    .iter()
                    .map(|(r, w)| format!("{w} {:?}", r.lead))
                    .collect();
                return Err(errors::value(format!(
                    "leading (batch) shapes differ: {}",
                    names.join(", ")
                )));
            }
            Ok(first.lead.clone())
        }
        // All single rows: the longest leading shape ((1,) over ()).
        None => Ok(inputs
            .iter()
            .map(|(r, _)| r.lead.clone())
            .max_by_key(Vec::len)
            .unwrap_or_default()),
    }
}

/// `data` as an array of shape `lead + tail`.
pub(crate) fn to_array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    lead: &[usize],
    tail: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let shape: Vec<usize> = lead.iter().chain(tail).copied().collect();
    data.into_pyarray(py).reshape(shape)
}

fn matrix6<'py>(py: Python<'py>, m: &Matrix6<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..6)
        .map(|i| (0..6).map(|j| m[(i, j)]).collect())
        .collect();
    PyArray2::from_vec2(py, &rows).expect("6 rows of 6")
}

fn ned_from_body(eta: &[f64]) -> Rotation<Ned, Body> {
    rotation_ned_from_body(&hmauv_model::EulerZyx::new(eta[3], eta[4], eta[5]))
}

/// A validated vehicle file with its matrices precomputed (M = M_RB + M_A
/// symmetric positive-definite, M⁻¹ by Cholesky). Load with
/// `Vehicle.load(path)`; a refused file raises `InputError` with the CLI's
/// message.
///
/// Arrays: ν = [u v w p q r] (m/s, rad/s, body), τ = [X Y Z K M N] (N, N·m,
/// body), η = [x y z φ θ ψ] (m NED, rad zyx Euler); any leading batch axes.
#[pyclass(frozen, module = "hmauv._hmauv")]
pub(crate) struct Vehicle {
    pub(crate) inner: hmauv_model::Vehicle,
    pub(crate) file: String,
    /// The vehicle file's text (as read, or as built by `from_dict`).
    pub(crate) text: String,
}

impl Vehicle {
    /// Parses and validates vehicle TOML as a file's (`file` names it in
    /// errors): the parameters, then the `[thrusters]` table when there is
    /// one (`hmauv-alloc`'s layout checks, which a scenario's set-up runs
    /// on the file).
    pub(crate) fn from_text(text: String, file: &str) -> PyResult<Self> {
        let params =
            hmauv_model::VehicleParams::from_toml_str(&text, file).map_err(errors::input)?;
        let has_thrusters = params.thrusters.is_some();
        let inner = hmauv_model::Vehicle::new(params, file).map_err(errors::input)?;
        if has_thrusters {
            hmauv_alloc::Layout::from_toml_str(&text, file).map_err(errors::input)?;
        }
        Ok(Self {
            inner,
            file: file.to_owned(),
            text,
        })
    }

    /// The relative path a scenario built with this vehicle holds it
    /// under: `<name>.toml` (the `[vehicle] name`).
    pub(crate) fn held_name(&self) -> String {
        format!("{}.toml", self.inner.params().vehicle.name)
    }
}

#[pymethods]
impl Vehicle {
    /// Loads and validates a vehicle TOML file (`vehicles/hm_auv.toml`).
    /// Raises `InputError` naming the file and the field.
    #[staticmethod]
    fn load(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = crate::path_arg(path)?;
        let inner = hmauv_model::Vehicle::load(&path).map_err(errors::input)?;
        let (text, _) = hmauv_model::read_text(&path).map_err(errors::input)?;
        Ok(Self {
            inner,
            file: path.display().to_string(),
            text,
        })
    }

    /// A vehicle built in memory from a dict of the vehicle file's tables
    /// (`vehicle`, `rigid_body`, `hydrostatics`, `added_mass`, `damping`,
    /// `thrusters`: the keys and units of `vehicles/hm_auv.toml`, SI, body
    /// frame x forward / y starboard / z down), or from those tables as
    /// keyword arguments, or both (a keyword replaces the dict's table).
    /// `name`, when given, sets `[vehicle] name`. The dict becomes TOML
    /// text (`to_toml()`), checked by the same code as a file named
    /// `<name>.toml`: a refused value raises `InputError` with the file's
    /// one-line message naming the key; a value with no TOML form (None,
    /// an object) raises `TypeError` naming its key path.
    #[staticmethod]
    #[pyo3(signature = (d=None, *, name=None, **tables))]
    fn from_dict(
        py: Python<'_>,
        d: Option<&Bound<'_, PyAny>>,
        name: Option<&str>,
        tables: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Self> {
        use pyo3::types::{PyDict, PyDictMethods};
        // A shallow copy: the caller's dict is not changed.
        let merged = PyDict::new(py);
        if let Some(d) = d {
            let Ok(d) = d.cast::<PyDict>() else {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "Vehicle.from_dict: d must be a dict of the vehicle file's tables, got {}",
                    d.get_type().name()?
                )));
            };
            merged.update(d.as_mapping())?;
        }
        if let Some(t) = tables {
            merged.update(t.as_mapping())?;
        }
        if let Some(name) = name {
            let info = PyDict::new(py);
            if let Some(v) = merged.get_item("vehicle")?
                && let Ok(v) = v.cast::<PyDict>()
            {
                info.update(v.as_mapping())?;
            }
            info.set_item("name", name)?;
            merged.set_item("vehicle", info)?;
        }
        let text =
            crate::toml_value::dict_text(merged.as_any(), &mut crate::toml_value::none_held)?;
        // The name the file would have: `<[vehicle] name>.toml`.
        let stem = merged
            .get_item("vehicle")?
            .and_then(|v| v.get_item("name").ok())
            .and_then(|n| n.extract::<String>().ok())
            .unwrap_or_else(|| "vehicle".into());
        Self::from_text(text, &format!("{stem}.toml"))
    }

    /// The vehicle file's TOML text (as read, or as `from_dict` wrote it).
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    /// The vehicle's name (`[vehicle] name`).
    #[getter]
    fn name(&self) -> String {
        self.inner.params().vehicle.name.clone()
    }

    /// The file it was loaded from.
    #[getter]
    fn file(&self) -> String {
        self.file.clone()
    }

    /// Mass m, kg.
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.inner.params().rigid_body.mass_kg
    }

    /// M_RB, the rigid-body mass matrix (Fossen 2021 Eq. 3.44; paper Eq. 8), 6×6.
    #[getter]
    fn m_rb<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix6(py, self.inner.m_rb())
    }

    /// M_A, the added-mass matrix (paper Eq. 9), 6×6.
    #[getter]
    fn m_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix6(py, self.inner.m_a())
    }

    /// M = M_RB + M_A (paper Eq. 7, 14), 6×6.
    #[getter]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix6(py, self.inner.mass_matrix())
    }

    /// M⁻¹ (from the Cholesky factor), 6×6.
    #[getter]
    fn mass_matrix_inverse<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix6(py, self.inner.mass_matrix_inverse())
    }

    /// ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)) (paper Eq. 14 and 21, g as in
    /// Eq. 7; C skew-symmetric, Fossen 2021 Thm 3.2), still water — the very
    /// `Vehicle::acceleration` the simulator integrates.
    ///
    /// `nu`, `tau`: (..., 6); `eta`: (..., 6) or None (level attitude:
    /// only its angles matter, through g(η)). One row of any argument is
    /// broadcast against the others. Returns (..., 6).
    #[pyo3(signature = (nu, tau, eta=None))]
    fn acceleration<'py>(
        &self,
        py: Python<'py>,
        nu: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        tau: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        eta: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nu = Rows::read(&nu, 6, "nu")?;
        let tau = Rows::read(&tau, 6, "tau")?;
        let eta = match eta {
            Some(e) => Rows::read(&e, 6, "eta")?,
            None => Rows {
                data: vec![0.0; 6],
                lead: vec![],
                k: 6,
            },
        };
        let lead = broadcast(&[(&nu, "nu"), (&tau, "tau"), (&eta, "eta")])?;
        let n: usize = lead.iter().product();
        let v = &self.inner;
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(n * 6);
            for i in 0..n {
                let a = v.acceleration(
                    &BodyVelocity(nu.vec6(i)),
                    &ned_from_body(eta.row(i)),
                    &BodyWrench(tau.vec6(i)),
                    None,
                );
                out.extend_from_slice(a.as_slice());
            }
            out
        });
        to_array(py, out, &lead, &[6])
    }

    /// C(ν) = C_RB(ν) + C_A(ν), the skew-symmetric Coriolis–centripetal
    /// matrix of M (Fossen 2021 Thm 3.2; C is linear in M). `nu`: (..., 6);
    /// returns (..., 6, 6).
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        nu: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nu = Rows::read(&nu, 6, "nu")?;
        let m = self.inner.mass_matrix();
        let mut out = Vec::with_capacity(nu.n() * 36);
        for i in 0..nu.n() {
            push_matrix(&mut out, &hmauv_model::coriolis_matrix(m, &nu.vec6(i)));
        }
        to_array(py, out, &nu.lead, &[6, 6])
    }

    /// D(ν) = −diag(X_u + X_u|u| |u|, …, N_r + N_r|r| |r|), the damping
    /// matrix (paper Eq. 11–12; positive diagonal, the force is −D(ν)ν). `nu`: (..., 6);
    /// returns (..., 6, 6).
    fn damping<'py>(
        &self,
        py: Python<'py>,
        nu: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nu = Rows::read(&nu, 6, "nu")?;
        let mut out = Vec::with_capacity(nu.n() * 36);
        for i in 0..nu.n() {
            push_matrix(&mut out, &self.inner.damping().matrix(&nu.vec6(i)));
        }
        to_array(py, out, &nu.lead, &[6, 6])
    }

    /// g(η), the restoring forces and moments (paper Eq. 7, Fossen 2021
    /// Eq. 4.6) from weight W, buoyancy B, r_g and r_b. `eta`: (..., 6)
    /// (only the angles matter); returns (..., 6).
    fn restoring<'py>(
        &self,
        py: Python<'py>,
        eta: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let eta = Rows::read(&eta, 6, "eta")?;
        let mut out = Vec::with_capacity(eta.n() * 6);
        for i in 0..eta.n() {
            let r = ned_from_body(eta.row(i));
            let down = Vec3::<Body>::from_vector(r.matrix().row(2).transpose());
            out.extend_from_slice(self.inner.hydrostatic().g(&down).as_slice());
        }
        to_array(py, out, &eta.lead, &[6])
    }

    /// n(ν, η) = C(ν)ν + D(ν)ν + g(η) (paper Eq. 14 with g of Eq. 7), so that
    /// M ν̇ = τ − n: what the model-based controllers use
    /// (`Vehicle::forcing`). `nu`, `eta`: (..., 6); returns (..., 6).
    fn forcing<'py>(
        &self,
        py: Python<'py>,
        nu: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        eta: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nu = Rows::read(&nu, 6, "nu")?;
        let eta = Rows::read(&eta, 6, "eta")?;
        let lead = broadcast(&[(&nu, "nu"), (&eta, "eta")])?;
        let n: usize = lead.iter().product();
        let mut out = Vec::with_capacity(n * 6);
        for i in 0..n {
            let f = self
                .inner
                .forcing(&BodyVelocity(nu.vec6(i)), &ned_from_body(eta.row(i)));
            out.extend_from_slice(f.as_slice());
        }
        to_array(py, out, &lead, &[6])
    }

    fn __repr__(&self) -> String {
        format!("Vehicle({:?}, file={:?})", self.name(), self.file)
    }
}

/// Appends a 6×6 matrix in row-major order (numpy's).
fn push_matrix(out: &mut Vec<f64>, m: &Matrix6<f64>) {
    for i in 0..6 {
        for j in 0..6 {
            out.push(m[(i, j)]);
        }
    }
}
