//! The memory a run may use.

/// The memory this process may still take (bytes): the least of the
/// machine's `MemAvailable` (`/proc/meminfo`), what the address-space
/// limit (`ulimit -v`, `RLIMIT_AS` in `/proc/self/limits`) leaves above the
/// process's present size (`VmSize`) and what its worker threads will
/// reserve ([`thread_reserve`]), and what its cgroup's memory limit
/// leaves above the cgroup's present use (v2 `memory.max` and
/// `memory.current`, v1 `memory.limit_in_bytes` and `memory.usage_in_bytes`);
/// `None` where none of these can be read (not Linux).
pub fn available_bytes() -> Option<u64> {
    let read = |path: &str| std::fs::read_to_string(path).ok();
    let machine = read("/proc/meminfo").and_then(|t| kib_field(&t, "MemAvailable:"));
    let address_space = read("/proc/self/limits")
        .and_then(|t| address_space_limit(&t))
        .map(|limit| {
            let size = read("/proc/self/status")
                .and_then(|t| kib_field(&t, "VmSize:"))
                .unwrap_or(0);
            limit.saturating_sub(size).saturating_sub(thread_reserve())
        });
    let cgroup = read("/proc/self/cgroup").and_then(|t| cgroup_room(&t, read));
    [machine, address_space, cgroup].into_iter().flatten().min()
}

/// The address space the worker threads reserve as they start, beyond the
/// arrays a set-up allocates (which the estimate counts): per thread of the
/// pool (`RAYON_NUM_THREADS`, else one per core) a glibc malloc arena (64
/// MiB reserved) and a stack (2 MiB). An address-space limit counts them
/// although little of them is used: without them, a set-up estimated just
/// under the limit aborted in a later small allocation (found by `cargo
/// xtask fuzz` under `ulimit -v`).
pub fn thread_reserve() -> u64 {
    let threads = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
        .filter(|&t| t > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get() as u64));
    threads.saturating_mul(66 << 20)
}

/// A `Name:   123 kB` field of a `/proc` file, in bytes.
fn kib_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The soft address-space limit of a `/proc/self/limits` text, in bytes
/// (`None` when unlimited).
fn address_space_limit(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// What the process's cgroup's memory limit leaves (bytes), from the
/// `/proc/self/cgroup` text and a reader of files: the cgroup's own files
/// (its path under `/sys/fs/cgroup`), or the mount's root ones (in a
/// container, where the process sees its cgroup as the root). `None` when
/// no limit is set or none can be read.
fn cgroup_room(text: &str, read: impl Fn(&str) -> Option<String>) -> Option<u64> {
    let number = |path: String| -> Option<u64> { read(&path)?.trim().parse().ok() };
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        let path = path.trim_end_matches('/');
        let (base, limit, usage) = if controllers.is_empty() {
            ("/sys/fs/cgroup", "memory.max", "memory.current")
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                "/sys/fs/cgroup/memory",
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
            )
        } else {
            continue;
        };
        for dir in [format!("{base}{path}"), base.to_string()] {
            if let Some(max) = number(format!("{dir}/{limit}")) {
                let used = number(format!("{dir}/{usage}")).unwrap_or(0);
                // v1 reports "no limit" as a huge number near i64::MAX.
                if max < 1 << 60 {
                    return Some(max.saturating_sub(used));
                }
                return None;
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ulimit -v 4000000` reads as 4,096,000,000 bytes; unlimited as none.
    #[test]
    fn the_address_space_limit_is_read_from_proc_self_limits() {
        let limited = "Limit                     Soft Limit           Hard Limit           Units     \n\
                       Max data size             unlimited            unlimited            bytes     \n\
                       Max address space         4096000000           unlimited            bytes     \n";
        assert_eq!(address_space_limit(limited), Some(4_096_000_000));
        let unlimited = limited.replace("4096000000 ", "unlimited  ");
        assert_eq!(address_space_limit(&unlimited), None);
    }

    /// A cgroup v2 limit of 1 GiB with 300 MiB used leaves 724 MiB; v1's
    /// "unlimited" (9223372036854771712) and v2's `max` leave no limit.
    #[test]
    fn the_cgroup_limit_is_read_for_v1_and_v2() {
        let files = |entries: &'static [(&'static str, &'static str)]| {
            move |path: &str| {
                entries
                    .iter()
                    .find(|(p, _)| *p == path)
                    .map(|(_, t)| t.to_string())
            }
        };
        let v2 = files(&[
            ("/sys/fs/cgroup/job/memory.max", "1073741824\n"),
            ("/sys/fs/cgroup/job/memory.current", "314572800\n"),
        ]);
        assert_eq!(cgroup_room("0::/job\n", v2), Some((1024 - 300) << 20));
        let v2_max = files(&[("/sys/fs/cgroup/memory.max", "max\n")]);
        assert_eq!(cgroup_room("0::/\n", v2_max), None);
        let v1 = files(&[
            (
                "/sys/fs/cgroup/memory/memory.limit_in_bytes",
                "2147483648\n",
            ),
            (
                "/sys/fs/cgroup/memory/memory.usage_in_bytes",
                "1073741824\n",
            ),
        ]);
        let text = "5:cpu,cpuacct:/x\n4:memory:/docker/abc\n";
        assert_eq!(cgroup_room(text, v1), Some(1 << 30));
        let v1_unlimited = files(&[(
            "/sys/fs/cgroup/memory/memory.limit_in_bytes",
            "9223372036854771712\n",
        )]);
        assert_eq!(cgroup_room(text, v1_unlimited), None);
    }
}
