//! What Linux's `/proc` says about the bench process: the resident memory now (`VmRSS`) and
//! at its peak (`VmHWM`, which writing `5` to `/proc/self/clear_refs` resets to the current
//! size, so that each phase of a bench reports its own peak), and the CPU time of the
//! calling thread (`/proc/thread-self/schedstat`), which on a loaded machine is the
//! steadier figure beside the wall clock. Elsewhere the figures are `None`, shown as `-`.

#![allow(dead_code)] // each bench uses what it needs

/// A `kB` field of `/proc/self/status`, in MiB.
fn status_mib(field: &str) -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(field))?;
    let kib: f64 = line[field.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kib / 1024.0)
}

/// The resident size now, in MiB.
pub fn current_mib() -> Option<f64> {
    status_mib("VmRSS:")
}

/// The peak resident size since the last [`reset_peak`] (or the start), in MiB.
pub fn peak_mib() -> Option<f64> {
    status_mib("VmHWM:")
}

/// Starts a new phase: the peak becomes the current size. `false` where the kernel does not
/// allow it, and the peak then still counts from the start.
pub fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// The CPU time the calling thread has used, in seconds.
pub fn thread_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns / 1e9)
}

/// A figure for a table with `decimals` places, `-` when unknown.
pub fn show(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.decimals$}"))
}
