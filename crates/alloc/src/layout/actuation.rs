//! What B can produce: rank B (singular values above [`RANK_TOL`]·σ_max)
//! is the number of independent wrench directions the thrusters can
//! produce. A layout with rank B < 6 is **under-actuated**: [`Actuation`]
//! lists an orthonormal basis of the directions w with wᵀB = 0 (the span
//! of the left singular vectors of the zero singular values, in a
//! canonical basis), the components of τ no thrust can give.

use nalgebra::DMatrix;

/// Relative threshold on singular values for rank B: σ_i ≤ RANK_TOL·σ_max
/// counts as zero (a condition number beyond 1e10: a solve would lose more
/// than 6 of f64's 16 digits).
pub const RANK_TOL: f64 = 1.0e-10;

/// rank B and the wrench directions B cannot produce.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuation {
    rank: usize,
    singular_values: [f64; 6],
    unreachable: Vec<[f64; 6]>,
}

impl Actuation {
    /// Rank and left null space of B (module docs).
    pub(crate) fn of(b: &DMatrix<f64>) -> Self {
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
