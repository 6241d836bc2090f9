//! Thruster layouts: any number of fixed and tilting thrusters
//! ([`Thruster`]), the 6×m configuration matrix B of their m force
//! components, and what B can produce ([`Actuation`]). The paper's three
//! tilting thrusters are one layout among others ([`Layout::hm_auv`],
//! [`PaperGeometry`]).
//!
//! ## B
//!
//! Component j of thruster i pushes along the unit vector ê_j at r_i, so its
//! column of B is the wrench of a unit force there (Fossen 2021 §11.2.1,
//! Eq. 11.7–11.9):
//!
//! ```text
//! B[:, j] = [ê_j; r_i × ê_j]        τ = B u
//! ```
//!
//! A fixed thruster has one component (ê = its direction, u_j its signed
//! thrust), a tilting one two (ê_a, ê_b; u = (f cos α, f sin α)), in the
//! order the thrusters are listed.
//!
//! ## File format
//!
//! A vehicle file's `[thrusters]` table is a list `[[thrusters.thruster]]`
//! of 1..=[`MAX_THRUSTERS`] entries (keys in [`file`]). The three named
//! tables `[thrusters.right]`, `[thrusters.left]`, `[thrusters.tail]` of the
//! first vehicle files are still read ([`Layout::uses_named_tables`]; the
//! command line warns and `hmauv vehicle migrate` rewrites them).

mod actuation;
mod file;
mod paper;
mod thruster;

use hmauv_model::VehicleParams;
use hmauv_model::{BodyWrench, MAX_COMPONENTS, MAX_THRUSTERS, PerComponent, PerThruster};
use hmauv_model::{Field, InputError, parse_toml};
use nalgebra::{DMatrix, Matrix6, Vector3, Vector6};

pub use actuation::{Actuation, RANK_TOL};
pub use file::{migrate_named_tables, thrusters_schema};
pub use paper::PaperGeometry;
pub(crate) use thruster::TiltLimits;
pub use thruster::{FixedSpec, Mount, Servo, ThrustLimits, Thruster, TiltingSpec};

/// Why a `[thrusters]` table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// The vehicle file has no `[thrusters]` table.
    #[error("{file}: thrusters: missing [thrusters] table")]
    Missing {
        /// File path as given.
        file: String,
    },
    /// A field is missing, unknown, of the wrong type or out of range
    /// ([`InputError::Invalid`] names it, e.g. `thrusters.thruster[2].kind`).
    #[error(transparent)]
    Input(#[from] InputError),
    /// B cannot produce every wrench direction (from
    /// [`Layout::require_full_rank`]).
    #[error("{file}: thrusters: under-actuated layout: {explanation}")]
    Underactuated {
        /// File path as given.
        file: String,
        /// rank B, the directions it cannot produce and, for the paper's
        /// arrangement, the geometric reason ([`Layout::explain_rank`]).
        explanation: String,
    },
}

/// Any number of thrusters with B precomputed (module docs). Built by
/// [`Layout::new`], [`Layout::from_table`] (a vehicle file's
/// `[thrusters]`) or [`Layout::hm_auv`].
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    thrusters: Vec<Thruster>,
    /// The index of each thruster's first component in u.
    offsets: PerThruster<usize>,
    b: DMatrix<f64>,
    actuation: Actuation,
    /// Whether the file gave the three named tables (errors then name
    /// `thrusters.right.…` rather than `thrusters.thruster[0].…`).
    named_tables: bool,
}

impl Layout {
    /// From thrusters already checked one by one ([`Thruster`]'s
    /// constructors); refuses an empty list, more than [`MAX_THRUSTERS`],
    /// or two thrusters of one name. Any rank is accepted;
    /// [`Layout::actuation`] says what B can produce.
    pub fn new(thrusters: Vec<Thruster>, file: &str) -> Result<Self, LayoutError> {
        let field = Field::new(file, "thrusters.thruster");
        field.require(!thrusters.is_empty(), || {
            "needs at least one thruster".to_owned()
        })?;
        field.require(thrusters.len() <= MAX_THRUSTERS, || {
            format!(
                "{} thrusters, at most {MAX_THRUSTERS} are supported",
                thrusters.len()
            )
        })?;
        for (i, t) in thrusters.iter().enumerate() {
            let name = Field::new(file, format!("thrusters.thruster[{i}].name"));
            name.require(!t.name().is_empty(), || "must not be empty".to_owned())?;
            if let Some(j) = thrusters[..i].iter().position(|o| o.name() == t.name()) {
                return Err(name
                    .invalid(format!(
                        "`{}` is also the name of thrusters.thruster[{j}]",
                        t.name()
                    ))
                    .into());
            }
        }
        let mut offsets = PerThruster::filled(thrusters.len()).expect("at most MAX_THRUSTERS");
        let mut m = 0;
        for (o, t) in offsets.iter_mut().zip(&thrusters) {
            *o = m;
            m += t.mount().components();
        }
        debug_assert!(m <= MAX_COMPONENTS);
        let b = configuration_matrix(&thrusters, m);
        let actuation = Actuation::of(&b);
        Ok(Self {
            thrusters,
            offsets,
            b,
            actuation,
            named_tables: false,
        })
    }

    /// Parses a vehicle file's `[thrusters]` table (module docs).
    pub fn from_table(table: &toml::Table, file: &str) -> Result<Self, LayoutError> {
        file::parse_thrusters(table, file)
    }

    /// Parses the `[thrusters]` table of a vehicle's parameters.
    pub fn from_vehicle(params: &VehicleParams, file: &str) -> Result<Self, LayoutError> {
        let table = params
            .thrusters
            .as_ref()
            .ok_or_else(|| LayoutError::Missing {
                file: file.to_owned(),
            })?;
        Self::from_table(table, file)
    }

    /// Parses the `[thrusters]` table of a TOML document (a whole vehicle
    /// file: other tables are ignored here).
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, LayoutError> {
        let doc: toml::Table = parse_toml(text, file)?;
        match doc.get("thrusters") {
            None => Err(LayoutError::Missing {
                file: file.to_owned(),
            }),
            Some(toml::Value::Table(t)) => Self::from_table(t, file),
            Some(v) => Err(Field::new(file, "thrusters")
                .invalid(format!("must be a table, got {}", v.type_str()))
                .into()),
        }
    }

    /// Refuses an under-actuated layout, naming the directions it cannot
    /// produce (for callers that need every wrench).
    pub fn require_full_rank(&self, file: &str) -> Result<(), LayoutError> {
        if self.actuation.is_full() {
            Ok(())
        } else {
            Err(LayoutError::Underactuated {
                file: file.to_owned(),
                explanation: self.explain_rank(),
            })
        }
    }

    /// One line: rank B and the directions it cannot produce, and for the
    /// paper's arrangement why ([`PaperGeometry::singularity_reason`]).
    pub fn explain_rank(&self) -> String {
        let mut s = self.actuation.to_string();
        if !self.actuation.is_full()
            && let Some(p) = self.paper_geometry()
        {
            s.push_str("; ");
            s.push_str(&p.singularity_reason());
        }
        s
    }

    /// The same layout with thruster `index`'s thrust limits replaced
    /// (`0.0, 0.0`: failed); `None` if the index or the limits are invalid.
    /// B is unchanged: a failed thruster keeps its column, the limits make
    /// it produce nothing.
    pub fn with_thrust_limits(
        &self,
        index: usize,
        thrust_max_n: f64,
        thrust_min_n: f64,
    ) -> Option<Self> {
        self.with_thruster(index, |t| t.with_thrust_limits(thrust_max_n, thrust_min_n))
    }

    /// The same layout with thruster `index`'s thrust time constant and
    /// (tilting) servo rate limit replaced ([`Thruster::with_dynamics`]);
    /// `None` if the index or the values are invalid. B is unchanged.
    pub fn with_dynamics(
        &self,
        index: usize,
        thrust_time_constant_s: f64,
        tilt_rate_max_rad_s: f64,
    ) -> Option<Self> {
        self.with_thruster(index, |t| {
            t.with_dynamics(thrust_time_constant_s, tilt_rate_max_rad_s)
        })
    }

    /// The same layout with thruster `index` replaced by `change` of it
    /// (`None` if the index is out of range or `change` refuses). Only
    /// values that leave the geometry, hence B, as it is may change here.
    fn with_thruster(
        &self,
        index: usize,
        change: impl FnOnce(&Thruster) -> Option<Thruster>,
    ) -> Option<Self> {
        let t = change(self.thrusters.get(index)?)?;
        let mut g = self.clone();
        g.thrusters[index] = t;
        Some(g)
    }

    /// The thrusters, in file order.
    pub fn thrusters(&self) -> &[Thruster] {
        &self.thrusters
    }

    /// Number of thrusters.
    pub fn len(&self) -> usize {
        self.thrusters.len()
    }

    /// Never true (a layout has at least one thruster); for clippy's
    /// `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.thrusters.is_empty()
    }

    /// m: the number of force components (columns of B).
    pub fn components(&self) -> usize {
        self.b.ncols()
    }

    /// Index of thruster `i`'s first component in u.
    pub fn offset(&self, i: usize) -> usize {
        self.offsets[i]
    }

    /// B, 6×m.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// B as a 6×6 matrix when m = 6 (e.g. three tilting thrusters), else
    /// `None`: the fixed-size kernels the square case uses.
    pub fn b6(&self) -> Option<Matrix6<f64>> {
        (self.b.ncols() == 6).then(|| Matrix6::from_fn(|i, j| self.b[(i, j)]))
    }

    /// u of per-thruster commands: f for a fixed thruster, (f cos α, f sin α)
    /// for a tilting one (layout order; one thrust and one tilt per
    /// thruster).
    pub fn components_of(&self, thrust_n: &[f64], tilt_rad: &[f64]) -> PerComponent {
        components_of(self, thrust_n, tilt_rad)
    }

    /// τ = B u, body frame, N and N·m (u: one value per component), with
    /// the same kernels as the allocators and the actuators (the fixed-size
    /// 6×6 product when m = 6).
    pub fn wrench_of(&self, u: &[f64]) -> BodyWrench {
        wrench_of(self, self.b6().as_ref(), u)
    }

    /// τ = B u of per-thruster commands ([`Layout::components_of`]).
    pub fn commanded_wrench(&self, thrust_n: &[f64], tilt_rad: &[f64]) -> BodyWrench {
        self.wrench_of(&self.components_of(thrust_n, tilt_rad))
    }

    /// rank B and what it cannot produce.
    pub fn actuation(&self) -> &Actuation {
        &self.actuation
    }

    /// What the thrusters that can push at all produce: the rank and
    /// unreachable directions of B with the columns of every thruster
    /// whose thrust limits are both zero (failed) set to zero. Equal to
    /// [`Layout::actuation`] when no thruster has failed.
    pub fn working_actuation(&self) -> Actuation {
        Actuation::of(&self.working_b())
    }

    /// Whether thruster `i` has failed: both its thrust limits are zero,
    /// so it pushes nothing.
    pub fn is_failed(&self, i: usize) -> bool {
        let t = &self.thrusters[i];
        t.reach_n(true) == 0.0 && t.reach_n(false) == 0.0
    }

    /// Whether any thruster has failed ([`Layout::is_failed`]).
    pub fn has_failed(&self) -> bool {
        (0..self.len()).any(|i| self.is_failed(i))
    }

    /// B with the columns of every failed thruster ([`Layout::is_failed`])
    /// set to zero: what the thrusters that can push produce.
    pub fn working_b(&self) -> DMatrix<f64> {
        let mut b = self.b.clone();
        for (i, t) in self.thrusters.iter().enumerate() {
            if self.is_failed(i) {
                let o = self.offsets[i];
                b.columns_mut(o, t.mount().components()).fill(0.0);
            }
        }
        b
    }

    /// The paper's three tilting thrusters, if this layout is in their
    /// arrangement ([`PaperGeometry`]).
    pub fn paper_geometry(&self) -> Option<PaperGeometry> {
        PaperGeometry::of(self)
    }

    /// Whether the file gave the three named tables of the first vehicle
    /// files rather than the `[[thrusters.thruster]]` list.
    pub fn uses_named_tables(&self) -> bool {
        self.named_tables
    }

    /// The path of thruster `i`'s `key` in the file, for errors:
    /// `thrusters.right.tilt_range_rad` for the named tables,
    /// `thrusters.thruster[i].tilt_range_rad` for the list.
    pub fn field(&self, i: usize, key: &str) -> String {
        if self.named_tables {
            format!("thrusters.{}.{key}", self.thrusters[i].name())
        } else {
            format!("thrusters.thruster[{i}].{key}")
        }
    }

    /// One line saying what the layout is, for errors: `8 thrusters
    /// (8 fixed)`.
    pub fn summary(&self) -> String {
        let tilting = self.thrusters.iter().filter(|t| t.is_tilting()).count();
        let fixed = self.len() - tilting;
        let mut parts = Vec::new();
        if fixed > 0 {
            parts.push(format!("{fixed} fixed"));
        }
        if tilting > 0 {
            parts.push(format!("{tilting} tilting"));
        }
        format!(
            "{} thruster{} ({})",
            self.len(),
            if self.len() == 1 { "" } else { "s" },
            parts.join(", ")
        )
    }

    /// The same thrusters in the same places pushing the same ways: the
    /// same bits, not nearly the same (e.g. a copy of a layout perturbed in
    /// its limits only).
    pub fn same_geometry(&self, other: &Layout) -> bool {
        self.len() == other.len()
            && self.thrusters.iter().zip(&other.thrusters).all(|(x, y)| {
                x.position_m().map(f64::to_bits) == y.position_m().map(f64::to_bits)
                    && x.mount().directions() == y.mount().directions()
            })
    }
}

/// τ = B u (Fossen 2021 Eq. 11.7): for m = 6 the fixed 6×6 product, else
/// summed column by column (τ = ((B₀u₀ + B₁u₁) + B₂u₂) + …); allocation
/// free either way.
pub(crate) fn wrench_of(layout: &Layout, b6: Option<&Matrix6<f64>>, u: &[f64]) -> BodyWrench {
    if let Some(b) = b6 {
        return BodyWrench(b * Vector6::from_column_slice(u));
    }
    let b = layout.b();
    let mut tau = Vector6::zeros();
    for (j, &uj) in u.iter().enumerate() {
        for k in 0..6 {
            tau[k] += b[(k, j)] * uj;
        }
    }
    BodyWrench(tau)
}

/// u of per-thruster commands: f for a fixed thruster, (f cos α, f sin α)
/// for a tilting one.
pub(crate) fn components_of(layout: &Layout, thrust_n: &[f64], tilt_rad: &[f64]) -> PerComponent {
    let mut u = PerComponent::filled(layout.components()).expect("layout size");
    for (i, t) in layout.thrusters().iter().enumerate() {
        let o = layout.offset(i);
        match t.mount() {
            Mount::Fixed { .. } => u[o] = thrust_n[i],
            Mount::Tilting { .. } => {
                let (s, c) = tilt_rad[i].sin_cos();
                u[o] = thrust_n[i] * c;
                u[o + 1] = thrust_n[i] * s;
            }
        }
    }
    u
}

/// (thrust, tilt) per thruster from the components: f = u for a fixed
/// thruster (tilt 0); f = √(a² + b²) ≥ 0, α = atan2(b, a) ∈ (−π, π] for a
/// tilting one. The norm is √(a² + b²) rather than `hypot` (cheaper;
/// overflow would need forces beyond 1e154 N).
pub(crate) fn polar(layout: &Layout, u: &[f64]) -> (PerThruster<f64>, PerThruster<f64>) {
    let n = layout.len();
    let mut f = PerThruster::filled(n).expect("layout size");
    let mut a = PerThruster::filled(n).expect("layout size");
    polar_into(layout, u, &mut f, &mut a);
    (f, a)
}

/// [`polar`] into `f` and `a` in place (the closed loop's allocation
/// moves no per-thruster list).
#[inline]
pub(crate) fn polar_into(
    layout: &Layout,
    u: &[f64],
    f: &mut PerThruster<f64>,
    a: &mut PerThruster<f64>,
) {
    let n = layout.len();
    f.refill(n).expect("layout size");
    a.refill(n).expect("layout size");
    for (i, t) in layout.thrusters().iter().enumerate() {
        let o = layout.offset(i);
        match t.mount() {
            Mount::Fixed { .. } => f[i] = u[o],
            Mount::Tilting { .. } => {
                let (fa, fb) = (u[o], u[o + 1]);
                f[i] = (fa * fa + fb * fb).sqrt();
                a[i] = fb.atan2(fa);
            }
        }
    }
}

/// B of the module docs: column j = [ê_j; r_i × ê_j].
fn configuration_matrix(thrusters: &[Thruster], m: usize) -> DMatrix<f64> {
    let mut b = DMatrix::zeros(6, m);
    let mut col = 0;
    for t in thrusters {
        let r = t.position().xyz;
        let (dirs, n) = t.mount().directions();
        for e in &dirs[..n] {
            let moment: Vector3<f64> = r.cross(&e.xyz);
            for k in 0..3 {
                b[(k, col)] = e.xyz[k];
                b[(k + 3, col)] = moment[k];
            }
            col += 1;
        }
    }
    b
}
