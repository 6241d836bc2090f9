//! Thruster layouts of any size: any number of fixed and tilting thrusters
//! ([`crate::mount`]), the 6×m configuration matrix B of their m force
//! components, and what B can produce.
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
//! order the thrusters are listed. For the three-thruster files this is
//! exactly [`crate::ConfigMatrix`]'s B, the same bits
//! ([`GeneralLayout::from_legacy`] keeps the legacy basis vectors).
//!
//! ## What B can produce
//!
//! rank B (singular values above [`RANK_TOL`]·σ_max) is the number of
//! independent wrench directions the thrusters can produce. A layout with
//! rank B < 6 is **under-actuated**: [`Actuation`] lists an orthonormal
//! basis of the directions w with wᵀB = 0 (the span of the left singular
//! vectors of the zero singular values, in a canonical basis), the
//! components of τ no thrust can give.
//!
//! ## File format
//!
//! A vehicle file's `[thrusters]` table is either the three named tables
//! `[thrusters.right]`, `[thrusters.left]`, `[thrusters.tail]` of
//! [`crate::layout`] (parsed by [`crate::ThrusterLayout`], unchanged), or an
//! array `[[thrusters.thruster]]` of any number (1..=[`MAX_THRUSTERS`]) of
//! entries ([`crate::mount`] gives their keys). Mixing the two is refused.

use hmauv_model::VehicleParams;
use hmauv_model::input::{Field, InputError, parse_toml};
use nalgebra::{DMatrix, Matrix6, Vector3};

use crate::fixed_vec::{MAX_COMPONENTS, MAX_THRUSTERS, PerThruster};
use crate::layout::{LayoutError, THRUSTER_NAMES, ThrusterLayout};
use crate::mount::{ThrusterDef, parse_entry};

/// Relative threshold on singular values for rank B: σ_i ≤ RANK_TOL·σ_max
/// counts as zero (the reciprocal of [`crate::layout::MAX_CONDITION_NUMBER`]:
/// beyond it a solve loses more than 6 of f64's 16 digits).
pub const RANK_TOL: f64 = 1.0e-10;

/// Why a general `[thrusters]` table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeneralLayoutError {
    /// The vehicle file has no `[thrusters]` table.
    #[error("{file}: thrusters: missing [thrusters] table")]
    Missing {
        /// File path as given.
        file: String,
    },
    /// A field is missing, unknown, of the wrong type or out of range.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The three named thruster tables were refused.
    #[error(transparent)]
    Legacy(#[from] LayoutError),
    /// B cannot produce every wrench direction (from
    /// [`GeneralLayout::require_full_rank`]).
    #[error("{file}: thrusters: under-actuated layout: {actuation}")]
    Underactuated {
        /// File path as given.
        file: String,
        /// rank B and the directions it cannot produce.
        actuation: Actuation,
    },
}

/// rank B and the wrench directions B cannot produce.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuation {
    rank: usize,
    singular_values: [f64; 6],
    unreachable: Vec<[f64; 6]>,
}

impl Actuation {
    /// Rank and left null space of B (module docs).
    fn of(b: &DMatrix<f64>) -> Self {
        // Pad to at least 6 columns so that the thin SVD's U is 6×6 and
        // holds the left null space too (zero columns change no singular
        // value but add zeros).
        let cols = b.ncols().max(6);
        let mut padded = DMatrix::zeros(6, cols);
        padded.columns_mut(0, b.ncols()).copy_from(b);
        let svd = padded.svd(true, false);
        let u = svd.u.expect("requested U");
        let sv = &svd.singular_values;
        let smax = sv.max();
        let mut singular_values = [0.0; 6];
        let mut null = Vec::new();
        let mut rank = 0;
        for k in 0..6 {
            singular_values[k] = sv[k];
            if smax > 0.0 && sv[k] > RANK_TOL * smax {
                rank += 1;
            } else {
                null.push(std::array::from_fn(|i| u[(i, k)]));
            }
        }
        let unreachable = canonical_basis(null);
        singular_values.sort_by(|a, b| b.total_cmp(a));
        Self {
            rank,
            singular_values,
            unreachable,
        }
    }

    /// rank B (0..=6).
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Whether every wrench direction can be produced (rank B = 6).
    pub fn is_full(&self) -> bool {
        self.rank == 6
    }

    /// The singular values of B, largest first (N and N·m mixed, so they
    /// depend on the unit of length).
    pub fn singular_values(&self) -> &[f64; 6] {
        &self.singular_values
    }

    /// An orthonormal basis of the wrench directions no thrust produces
    /// (X Y Z K M N components; canonical: see `canonical_basis`); empty
    /// when rank B = 6.
    pub fn unreachable(&self) -> &[[f64; 6]] {
        &self.unreachable
    }
}

/// A canonical orthonormal basis of the span of `rows` (the left null
/// space from the SVD, whose basis is arbitrary): reduced row echelon form
/// (partial pivoting), then Gram–Schmidt in pivot order, then rounding
/// noise below 1e-12 set to zero. The span fixes the result, so the report
/// is deterministic, and a wrench axis no thrust reaches (e.g. pure Z)
/// appears as itself whenever it is orthogonal to the earlier directions.
/// Each direction's leading component is positive.
fn canonical_basis(mut rows: Vec<[f64; 6]>) -> Vec<[f64; 6]> {
    let mut pivot_row = 0;
    for col in 0..6 {
        if pivot_row == rows.len() {
            break;
        }
        let (best, big) = (pivot_row..rows.len())
            .map(|r| (r, rows[r][col].abs()))
            .fold((pivot_row, -1.0), |a, b| if b.1 > a.1 { b } else { a });
        if big <= 1e-9 {
            continue;
        }
        rows.swap(pivot_row, best);
        let p = rows[pivot_row][col];
        rows[pivot_row].iter_mut().for_each(|x| *x /= p);
        let pr = rows[pivot_row];
        for (r, row) in rows.iter_mut().enumerate() {
            if r != pivot_row {
                let f = row[col];
                row.iter_mut().zip(&pr).for_each(|(x, y)| *x -= f * y);
            }
        }
        pivot_row += 1;
    }
    let mut basis: Vec<[f64; 6]> = Vec::with_capacity(rows.len());
    for mut v in rows {
        for b in &basis {
            let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
            v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
        }
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= n);
        basis.push(v);
    }
    for v in &mut basis {
        v.iter_mut()
            .for_each(|x| *x = if x.abs() < 1e-12 { 0.0 } else { *x + 0.0 });
    }
    basis
}

impl std::fmt::Display for Actuation {
    /// `rank 4 of 6; cannot produce the wrench directions (X Y Z K M N)
    /// [0, 0, 1, 0, 0, 0] (Z), …`: one line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "rank B = {} of 6", self.rank)?;
        if self.unreachable.is_empty() {
            return Ok(());
        }
        write!(f, "; cannot produce the wrench directions (X Y Z K M N)")?;
        const NAMES: [&str; 6] = ["X", "Y", "Z", "K", "M", "N"];
        for (n, d) in self.unreachable.iter().enumerate() {
            let parts: Vec<String> = d.iter().map(|x| format!("{x:.4}")).collect();
            write!(
                f,
                "{} [{}]",
                if n == 0 { "" } else { "," },
                parts.join(", ")
            )?;
            let axes: Vec<usize> = (0..6).filter(|&k| d[k] != 0.0).collect();
            if axes.len() == 1 {
                write!(f, " ({})", NAMES[axes[0]])?;
            }
        }
        Ok(())
    }
}

/// Any number of thrusters with B precomputed (module docs). Built by
/// [`GeneralLayout::new`], [`GeneralLayout::from_table`] (a vehicle file's
/// `[thrusters]`) or [`GeneralLayout::from_legacy`].
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralLayout {
    thrusters: Vec<ThrusterDef>,
    /// The index of each thruster's first component in u.
    offsets: PerThruster<usize>,
    b: DMatrix<f64>,
    actuation: Actuation,
    /// The three-thruster layout this was built from, if it was.
    legacy: Option<ThrusterLayout>,
}

impl GeneralLayout {
    /// From thrusters already checked one by one ([`ThrusterDef`]'s
    /// constructors); refuses none, an empty list, more than
    /// [`MAX_THRUSTERS`], or two thrusters of one name. Any rank is
    /// accepted; [`GeneralLayout::actuation`] says what B can produce.
    pub fn new(thrusters: Vec<ThrusterDef>, file: &str) -> Result<Self, GeneralLayoutError> {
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
            legacy: None,
        })
    }

    /// The three-thruster layout as a general one: thrusters `right`,
    /// `left`, `tail`, each tilting with the legacy basis, so that B is
    /// the same bits as the layout's [`crate::ConfigMatrix`].
    pub fn from_legacy(layout: &ThrusterLayout) -> Self {
        let thrusters = layout
            .thrusters()
            .iter()
            .zip(THRUSTER_NAMES)
            .map(|(s, n)| ThrusterDef::from_spec(n, s))
            .collect();
        let mut g = Self::new(thrusters, "<three-thruster layout>")
            .expect("three named thrusters are a valid general layout");
        g.legacy = Some(layout.clone());
        g
    }

    /// Parses a vehicle file's `[thrusters]` table (module docs): the
    /// three named tables through [`ThrusterLayout::from_table`], or the
    /// `[[thrusters.thruster]]` array.
    pub fn from_table(table: &toml::Table, file: &str) -> Result<Self, GeneralLayoutError> {
        let Some(list) = table.get("thruster") else {
            return Ok(Self::from_legacy(&ThrusterLayout::from_table(table, file)?));
        };
        if let Some(other) = table.keys().find(|k| k.as_str() != "thruster") {
            return Err(Field::new(file, format!("thrusters.{other}"))
                .invalid(
                    "a [[thrusters.thruster]] list cannot be mixed with other thruster tables \
                     (`right`, `left`, `tail`); list every thruster in it",
                )
                .into());
        }
        let entries = list.as_array().ok_or_else(|| {
            Field::new(file, "thrusters.thruster").invalid(format!(
                "must be an array of tables ([[thrusters.thruster]]), got {}",
                list.type_str()
            ))
        })?;
        let thrusters = entries
            .iter()
            .enumerate()
            .map(|(i, v)| parse_entry(v, file, &format!("thrusters.thruster[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(thrusters, file)
    }

    /// Parses the `[thrusters]` table of a vehicle's parameters.
    pub fn from_vehicle(params: &VehicleParams, file: &str) -> Result<Self, GeneralLayoutError> {
        let table = params
            .thrusters
            .as_ref()
            .ok_or_else(|| GeneralLayoutError::Missing {
                file: file.to_owned(),
            })?;
        Self::from_table(table, file)
    }

    /// Parses the `[thrusters]` table of a TOML document (a whole vehicle
    /// file: other tables are ignored here).
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, GeneralLayoutError> {
        let doc: toml::Table = parse_toml(text, file)?;
        match doc.get("thrusters") {
            None => Err(GeneralLayoutError::Missing {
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
    pub fn require_full_rank(&self, file: &str) -> Result<(), GeneralLayoutError> {
        if self.actuation.is_full() {
            Ok(())
        } else {
            Err(GeneralLayoutError::Underactuated {
                file: file.to_owned(),
                actuation: self.actuation.clone(),
            })
        }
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
    /// (tilting) servo rate limit replaced ([`ThrusterDef::with_dynamics`]);
    /// `None` if the index or the values are invalid. B is unchanged: the
    /// geometry keeps its bits.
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
    /// values that leave the geometry, hence B, as it is may change here;
    /// the result no longer claims to be the three-thruster layout it may
    /// have been built from.
    fn with_thruster(
        &self,
        index: usize,
        change: impl FnOnce(&ThrusterDef) -> Option<ThrusterDef>,
    ) -> Option<Self> {
        let t = change(self.thrusters.get(index)?)?;
        let mut g = self.clone();
        g.thrusters[index] = t;
        g.legacy = None;
        Some(g)
    }

    /// The thrusters, in file order.
    pub fn thrusters(&self) -> &[ThrusterDef] {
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

    /// B as a 6×6 matrix when m = 6 (the three-thruster layouts), else
    /// `None`.
    pub fn b6(&self) -> Option<Matrix6<f64>> {
        (self.b.ncols() == 6).then(|| Matrix6::from_fn(|i, j| self.b[(i, j)]))
    }

    /// rank B and what it cannot produce.
    pub fn actuation(&self) -> &Actuation {
        &self.actuation
    }

    /// What the thrusters that can push at all produce: the rank and
    /// unreachable directions of B with the columns of every thruster
    /// whose thrust limits are both zero (failed) set to zero. Equal to
    /// [`GeneralLayout::actuation`] when no thruster has failed.
    pub fn working_actuation(&self) -> Actuation {
        let mut b = self.b.clone();
        for (i, t) in self.thrusters.iter().enumerate() {
            if t.reach_n(true) == 0.0 && t.reach_n(false) == 0.0 {
                let o = self.offsets[i];
                b.columns_mut(o, t.mount().components()).fill(0.0);
            }
        }
        Actuation::of(&b)
    }

    /// The three-thruster layout this was built from
    /// ([`GeneralLayout::from_legacy`], or a file's three named tables).
    pub fn legacy(&self) -> Option<&ThrusterLayout> {
        self.legacy.as_ref()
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
}

/// B of the module docs: column j = [ê_j; r_i × ê_j], with the cross
/// product as [`crate::ConfigMatrix`] forms it.
fn configuration_matrix(thrusters: &[ThrusterDef], m: usize) -> DMatrix<f64> {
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
