//! The allocator of the `relkin` binary: mimalloc (its v2 series), with
//! freed memory kept for reuse instead of being handed back to the operating
//! system.
//!
//! Learning allocates and frees many small rules, queries and candidates, and
//! every (re-)learning frees its cache of evaluated rules as a whole; mimalloc's
//! free lists make that cheaper than glibc's malloc. mimalloc's default purging
//! (returning freed pages to the OS after 10 ms) costs system time on the
//! experiments' repeated re-learnings, so it is switched off:
//! the process keeps its peak footprint until it exits, which suits a
//! command-line run. Set `MIMALLOC_PURGE_DELAY` (milliseconds) in the
//! environment to choose otherwise. Measurements: docs/architecture.md,
//! "Allocator".

/// mimalloc's `mi_option_purge_delay` (position 15 of `mi_option_t` in the
/// bundled v2 series' mimalloc.h, 2.3.2): milliseconds before freed memory is
/// purged, −1 for never.
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// Switch purging off unless the user chose a delay in the environment.
pub fn configure() {
    if std::env::var_os("MIMALLOC_PURGE_DELAY").is_none() {
        // SAFETY: called once at the start of `main`, before any other
        // thread exists (mimalloc's option setters are not thread safe).
        unsafe { libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, -1) };
    }
}

/// The purge delay mimalloc uses now.
#[cfg(test)]
fn purge_delay() -> i64 {
    // SAFETY: reading an option has no preconditions.
    // `c_long` is `i64` here but `i32` on other platforms.
    #[allow(clippy::useless_conversion)]
    i64::from(unsafe { libmimalloc_sys::mi_option_get(MI_OPTION_PURGE_DELAY) })
}

#[cfg(test)]
mod tests {
    #[test]
    fn configure_switches_purging_off() {
        // Option 15 is the purge delay: it has the purge delay's default in
        // the bundled mimalloc v2 (10 ms; its neighbours default to 1 and
        // 0), and setting it through our constant changes what mimalloc
        // reports.
        if std::env::var_os("MIMALLOC_PURGE_DELAY").is_some() {
            return;
        }
        assert_eq!(super::purge_delay(), 10);
        super::configure();
        assert_eq!(super::purge_delay(), -1);
    }
}
