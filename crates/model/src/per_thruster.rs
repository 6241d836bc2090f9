//! A short list of values with a capacity fixed at compile time: one value
//! per thruster (or per force component) of a layout of any size, without
//! heap allocation, so that allocating a wrench stays allocation-free.

use core::ops::{Deref, DerefMut};

/// Most thrusters a layout may have.
pub const MAX_THRUSTERS: usize = 16;

/// Most force components a layout may have: two per tilting thruster.
pub const MAX_COMPONENTS: usize = 2 * MAX_THRUSTERS;

/// Up to `CAP` values of `T`, the first `len` of them in use; dereferences
/// to the slice in use. The unused slots hold `T::default()`, so two lists
/// with the same values in use compare equal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedVec<T: Copy + Default, const CAP: usize> {
    len: usize,
    values: [T; CAP],
}

/// One value per thruster, in the layout's order.
pub type PerThruster<T> = FixedVec<T, MAX_THRUSTERS>;

/// One value per force component u_j of τ = B u, in the layout's order.
pub type PerComponent = FixedVec<f64, MAX_COMPONENTS>;

impl<T: Copy + Default, const CAP: usize> FixedVec<T, CAP> {
    /// `len` copies of `T::default()`; `None` if `len > CAP`.
    pub fn filled(len: usize) -> Option<Self> {
        (len <= CAP).then(|| Self {
            len,
            values: [T::default(); CAP],
        })
    }

    /// The values of `slice`; `None` if it is longer than `CAP`.
    pub fn from_slice(slice: &[T]) -> Option<Self> {
        let mut v = Self::filled(slice.len())?;
        v.values[..slice.len()].copy_from_slice(slice);
        Some(v)
    }

    /// f(0), …, f(len − 1); `None` if `len > CAP`.
    pub fn from_fn(len: usize, mut f: impl FnMut(usize) -> T) -> Option<Self> {
        let mut v = Self::filled(len)?;
        for (i, x) in v.values[..len].iter_mut().enumerate() {
            *x = f(i);
        }
        Some(v)
    }

    /// Becomes a copy of `other`, copying only its values in use (not the
    /// whole capacity); the slots it leaves unused go back to
    /// `T::default()`.
    #[inline]
    pub fn assign(&mut self, other: &Self) {
        self.values[..other.len].copy_from_slice(&other.values[..other.len]);
        if self.len > other.len {
            self.values[other.len..self.len].fill(T::default());
        }
        self.len = other.len;
    }

    /// Becomes `len` copies of `T::default()` in place, as
    /// [`FixedVec::filled`] would return; `None` (and unchanged) if
    /// `len > CAP`.
    #[inline]
    pub fn refill(&mut self, len: usize) -> Option<()> {
        if len > CAP {
            return None;
        }
        self.values[..self.len.max(len)].fill(T::default());
        self.len = len;
        Some(())
    }

    /// The values in use as a slice.
    #[inline]
    pub fn as_slice(&self) -> &[T] {
        &self.values[..self.len]
    }

    /// The values in use, mutable.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.values[..self.len]
    }
}

impl<T: Copy + Default, const CAP: usize> Deref for FixedVec<T, CAP> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        self.as_slice()
    }
}

impl<T: Copy + Default, const CAP: usize> DerefMut for FixedVec<T, CAP> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        self.as_mut_slice()
    }
}
