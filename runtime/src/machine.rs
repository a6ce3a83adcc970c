//! The machine a figure was measured on: printed beside every timing (`rodilc run`,
//! the benchmarks), so that numbers from different machines are not confused.

/// The CPU's model name (`model name` of `/proc/cpuinfo` on Linux), or `unknown cpu`.
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find_map(|l| l.strip_prefix("model name"))
                .and_then(|rest| rest.split_once(':'))
                .map(|(_, name)| name.trim().to_string())
        })
        .filter(|name| !name.is_empty())
        .unwrap_or_else(|| "unknown cpu".to_string())
}

/// The logical cores this process may use.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `Intel(R) Xeon(R) Processor, 2 cores, 2 threads`: the machine and the worker
/// threads (`threads`) a figure was measured with.
pub fn describe(threads: usize) -> String {
    let plural = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    format!(
        "{}, {}, {}",
        cpu_model(),
        plural(cores(), "core"),
        plural(threads, "thread")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_description_names_the_cpu_cores_and_threads() {
        let text = describe(1);
        assert!(
            text.ends_with(&format!(
                ", {} core{}, 1 thread",
                cores(),
                if cores() == 1 { "" } else { "s" }
            )),
            "{text}"
        );
        assert!(!text.starts_with(", "), "{text}");
        if std::path::Path::new("/proc/cpuinfo").exists() {
            assert_ne!(cpu_model(), "unknown cpu");
        }
    }
}
