//! CPU time actually spent by this process, to tell kestrel's parallel overhead apart from
//! other jobs taking the cores of a shared machine.
//!
//! Wall-clock parallel efficiency on a busy machine mostly measures the neighbours. The CPU
//! time a batch of rollouts consumes does not depend on them: if n threads spend no more CPU
//! per rollout than one thread does, what stands between kestrel and an n-fold speed-up is the
//! cores it could not get and the threads left idle at the end of a batch.

/// Seconds this process's threads have run on a CPU, summed over all of them (Linux
/// `/proc/self/task/*/schedstat`, nanosecond resolution); `None` where there is no such file.
pub fn process_cpu_s() -> Option<f64> {
    let mut total_ns: u64 = 0;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let path = task.ok()?.path().join("schedstat");
        // A thread may exit between listing and reading: skip it rather than fail.
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        total_ns += text.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(total_ns as f64 * 1e-9)
}

#[cfg(test)]
mod tests {
    #[test]
    fn cpu_time_grows_with_work() {
        let Some(before) = super::process_cpu_s() else {
            return; // not Linux
        };
        let mut x = 0u64;
        for i in 0..20_000_000u64 {
            x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(i));
        }
        let after = super::process_cpu_s().unwrap();
        assert!(after > before, "{before} -> {after}");
    }
}
