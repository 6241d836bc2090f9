//! SIGINT, SIGTERM and SIGHUP for the long commands (`run`, `sweep`): the
//! handler only records the signal; the command stops at its next check,
//! removes what it was writing and exits with 128 + the signal's number
//! (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP), as a shell reports a
//! process ended by it.
//!
//! A signal that was ignored when the process started stays ignored: under
//! `nohup` (or `trap '' HUP`) a hang-up must not stop a run.
//!
//! A second signal ends the process at once, with the same status: the
//! first may not be seen by a command blocked outside its checks (opening
//! a fifo nobody writes to). What it was writing is then left as SIGKILL
//! leaves it, for the next run to remove (`output::folder`).

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// The last signal received (0: none), once [`watch`] has run.
static RECEIVED: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// Starts recording SIGINT, SIGTERM and SIGHUP (each unless it was ignored
/// at start); later calls do nothing.
pub(super) fn watch() {
    RECEIVED.get_or_init(|| {
        let flag = Arc::new(AtomicUsize::new(0));
        let seen = Arc::new(AtomicBool::new(false));
        let ignored = ignored_at_start();
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            if ignored.contains(&sig) {
                continue;
            }
            let number = usize::try_from(sig).expect("signal numbers are positive");
            // Failing to register leaves the default action (the process
            // ends without cleaning up): no worse than before, so not fatal.
            // The actions run in the order registered: the exit checks the
            // flag before this signal sets it, so only a second one exits.
            let _ = signal_hook::flag::register_conditional_shutdown(
                sig,
                i32::from(exit_status(sig)),
                Arc::clone(&seen),
            );
            let _ = signal_hook::flag::register(sig, Arc::clone(&seen));
            let _ = signal_hook::flag::register_usize(sig, Arc::clone(&flag), number);
        }
        flag
    });
}

/// The signal received since [`watch`], if any.
pub(super) fn received() -> Option<i32> {
    let n = RECEIVED.get()?.load(Ordering::Relaxed);
    (n != 0).then(|| i32::try_from(n).expect("a signal number"))
}

/// The exit status of a process ended by `signal`: 128 + its number.
pub(super) fn exit_status(signal: i32) -> u8 {
    u8::try_from(128 + signal).unwrap_or(u8::MAX)
}

/// The name of a signal this module watches, for messages.
pub(super) fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// The watched signals whose disposition was "ignore" when the process
/// started, read from the `SigIgn` mask of `/proc/self/status` (bit n − 1
/// for signal n; Linux). Where that file is absent, none.
fn ignored_at_start() -> Vec<i32> {
    let Ok(status) = std::fs::read_to_string("/proc/self/status") else {
        return Vec::new();
    };
    let mask = status
        .lines()
        .find_map(|l| l.strip_prefix("SigIgn:"))
        .and_then(|hex| u64::from_str_radix(hex.trim(), 16).ok())
        .unwrap_or(0);
    ignored_in_mask(mask)
}

/// The watched signals set in a `SigIgn` mask.
fn ignored_in_mask(mask: u64) -> Vec<i32> {
    [SIGINT, SIGTERM, SIGHUP]
        .into_iter()
        .filter(|&s| mask >> (s - 1) & 1 == 1)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mask's bit n − 1 is signal n: SIGHUP (1) is bit 0, SIGINT (2)
    /// bit 1, SIGTERM (15) bit 14. An off-by-one in the shift would read
    /// SIGINT for SIGHUP.
    #[test]
    fn val_sigign_mask_bits() {
        assert_eq!(ignored_in_mask(0x1), vec![SIGHUP]);
        assert_eq!(ignored_in_mask(0x2), vec![SIGINT]);
        assert_eq!(ignored_in_mask(1 << 14), vec![SIGTERM]);
        assert_eq!(ignored_in_mask(0x4000_0000_0000_0000), Vec::<i32>::new());
    }

    /// 130 for SIGINT and 143 for SIGTERM, as a shell reports them.
    #[test]
    fn val_exit_status_is_128_plus_signal() {
        assert_eq!(exit_status(SIGINT), 130);
        assert_eq!(exit_status(SIGTERM), 143);
        assert_eq!(exit_status(SIGHUP), 129);
    }
}
