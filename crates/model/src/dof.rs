//! The six degrees of freedom by name, in η order (x, y, z, φ, θ, ψ; SNAME
//! 1950 and Fossen 2021 §2.1), and a value per degree of freedom.
//!
//! Code that means "pitch" says `Dof::Pitch`, not `4`.

use std::ops::{Index, IndexMut};

use serde::{Deserialize, Serialize};

use crate::frames::NedPose;

/// One degree of freedom of η = [x y z φ θ ψ]ᵀ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dof {
    /// North position x, m.
    X,
    /// East position y, m.
    Y,
    /// Down position z, m.
    Z,
    /// Roll φ, rad.
    Roll,
    /// Pitch θ, rad.
    Pitch,
    /// Yaw ψ, rad.
    Yaw,
}

impl Dof {
    /// All six, in η order.
    pub const ALL: [Dof; 6] = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];
    /// The positions x, y, z.
    pub const TRANSLATIONAL: [Dof; 3] = [Dof::X, Dof::Y, Dof::Z];
    /// The Euler angles φ, θ, ψ.
    pub const ROTATIONAL: [Dof; 3] = [Dof::Roll, Dof::Pitch, Dof::Yaw];

    /// Index into η (0..6).
    #[inline(always)]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The DOF at η index `i`, if `i < 6`.
    pub const fn from_index(i: usize) -> Option<Dof> {
        if i < 6 { Some(Self::ALL[i]) } else { None }
    }

    /// The short name used in files and tables: `x`, `y`, `z`, `phi`,
    /// `theta`, `psi`.
    pub const fn name(self) -> &'static str {
        ["x", "y", "z", "phi", "theta", "psi"][self as usize]
    }

    /// Whether this is an Euler angle (its errors wrap at ±π).
    #[inline(always)]
    pub const fn is_rotational(self) -> bool {
        self as usize >= 3
    }
}

impl std::fmt::Display for Dof {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per degree of freedom, indexed by [`Dof`]. Serialised as a
/// plain array in η order.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(transparent)]
pub struct PerDof<T>(pub [T; 6]);

impl<T> PerDof<T> {
    /// The values in η order.
    pub fn iter(&self) -> std::slice::Iter<'_, T> {
        self.0.iter()
    }

    /// (DOF, value) pairs in η order.
    pub fn pairs(&self) -> impl Iterator<Item = (Dof, &T)> {
        Dof::ALL.into_iter().zip(self.0.iter())
    }

    /// Each value mapped by `f`.
    pub fn map<U>(self, f: impl FnMut(T) -> U) -> PerDof<U> {
        PerDof(self.0.map(f))
    }
}

impl<T> Index<Dof> for PerDof<T> {
    type Output = T;
    #[inline(always)]
    fn index(&self, d: Dof) -> &T {
        &self.0[d.index()]
    }
}

impl<T> IndexMut<Dof> for PerDof<T> {
    #[inline(always)]
    fn index_mut(&mut self, d: Dof) -> &mut T {
        &mut self.0[d.index()]
    }
}

impl<'a, T> IntoIterator for &'a PerDof<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl Index<Dof> for NedPose {
    type Output = f64;
    /// η's component for `d` (m or rad).
    #[inline(always)]
    fn index(&self, d: Dof) -> &f64 {
        &self.0[d.index()]
    }
}
