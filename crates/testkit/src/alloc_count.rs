//! A counting global allocator for the allocation-free invariants.
//!
//! A test binary installs it with
//!
//! ```
//! #[global_allocator]
//! static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;
//! # fn main() {
//! use hmauv_testkit::alloc_count::allocations_in;
//! assert_eq!(allocations_in(|| 1 + 1).1, 0);
//! assert_eq!(allocations_in(|| vec![1_u8; 8]).1, 1);
//! # }
//! ```
//!
//! and measures a closure with [`allocations_in`]. Only the calling thread's
//! `alloc`, `alloc_zeroed` and `realloc` calls inside the closure count:
//! the test harness's own threads allocate at unpredictable moments and
//! must not make the count flaky.

// A `GlobalAlloc` must be `unsafe impl`; this module alone opts out of the
// workspace's `unsafe_code = "deny"`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    /// Allocations counted on this thread while `ACTIVE` is set. `const`
    /// initialisers: touching them never allocates.
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
}

/// The system allocator, counting the measuring thread's allocations.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counting;

#[inline]
fn count() {
    // `try_with`: the thread-locals may be gone while a thread shuts down.
    let _ = ACTIVE.try_with(|a| {
        if a.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call forwards to the system allocator unchanged; the
// wrapper only increments a thread-local counter, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Runs `f` and returns its value with the number of heap allocations
/// (including reallocations) it made on this thread. Meaningful only in a
/// binary whose global allocator is [`Counting`]; elsewhere the count is 0,
/// so a test must also check that counting works ([`counting_is_installed`]).
pub fn allocations_in<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = COUNT.with(Cell::get);
    ACTIVE.with(|a| a.set(true));
    let r = f();
    ACTIVE.with(|a| a.set(false));
    (r, COUNT.with(Cell::get) - before)
}

/// Whether [`Counting`] is this binary's global allocator: one boxed value
/// must count as one allocation. Tests assert it, so that an allocation-free
/// claim cannot pass because nothing was counted.
pub fn counting_is_installed() -> bool {
    let (_, n) = allocations_in(|| std::hint::black_box(Box::new(7_u64)));
    n == 1
}
