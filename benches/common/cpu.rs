//! CPU time from /proc (Linux; 0 elsewhere): on a machine other work shares, a wall time
//! says little, but CPU seconds are about what the wall time would be on an idle one.

/// Seconds of CPU, user and system, all threads, that process `pid` has had (`"self"`:
/// this one).
pub(crate) fn seconds(pid: &str) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    // After the command's name in parentheses (which may hold spaces): utime and stime are
    // fields 12 and 13, in ticks of 1/100 s.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map_or("", |(_, rest)| rest)
        .split_whitespace()
        .collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}
