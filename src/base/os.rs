//! What the operating system says about this process and this machine (Linux's `/proc`), when it says it.

/// The peak resident set size of this process in bytes (Linux's VmHWM), if the system reports it.
pub(crate) fn peak_rss_bytes() -> Option<u64> {
    proc_kib("/proc/self/status", "VmHWM:")
}

/// The memory the system could give this process now without swapping (Linux's MemAvailable), if it
/// reports it.
pub fn available_memory_bytes() -> Option<u64> {
    proc_kib("/proc/meminfo", "MemAvailable:")
}

/// The CPU time the calling thread has used, in nanoseconds (the first field of Linux's
/// `/proc/thread-self/schedstat`), if the system reports it.
pub(crate) fn thread_cpu_nanos() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// The memory of this machine in bytes (Linux's MemTotal), if the system reports it.
pub(crate) fn total_memory_bytes() -> Option<u64> {
    proc_kib("/proc/meminfo", "MemTotal:")
}

/// The CPU's model name (the first `model name` of Linux's `/proc/cpuinfo`), if the system says it.
pub(crate) fn cpu_model() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("model name"))?;
    Some(line.split_once(':')?.1.trim().to_string())
}

/// This machine's host name (Linux's `/proc/sys/kernel/hostname`), if the system says it.
pub(crate) fn host_name() -> Option<String> {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname").ok()?;
    Some(name.trim().to_string()).filter(|n| !n.is_empty())
}

/// The value in kB of the line starting with `key` in a `/proc` file, in bytes.
fn proc_kib(file: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(file).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
