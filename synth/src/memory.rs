//! The memory limit of a weft process: every large allocation (film buffers, textures,
//! decoded images, synthesized outputs, volumes, meshes) is estimated first and refused with a
//! one-line message — the estimate and the limit — when it would not fit, instead of aborting
//! inside the allocator or swapping the machine to a halt.
//!
//! The limit is process-wide (one value, set once by the command line's `--max-memory`) and
//! defaults to three quarters of physical memory.

use std::sync::atomic::{AtomicU64, Ordering};

/// The limit in bytes; 0 means "not set yet" (the default is computed on first use).
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// Fraction of physical memory used as the default limit.
pub const DEFAULT_FRACTION: f64 = 0.75;

/// Physical memory in bytes (from `/proc/meminfo`; 8 GiB where that cannot be read).
pub fn physical() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib * 1024)
        })
        .unwrap_or(8 << 30)
}

/// The default limit: [`DEFAULT_FRACTION`] of [`physical`] memory.
pub fn default_limit() -> u64 {
    (physical() as f64 * DEFAULT_FRACTION) as u64
}

/// Sets the process's limit in bytes (at least 1 MiB).
pub fn set_limit(bytes: u64) {
    LIMIT.store(bytes.max(1 << 20), Ordering::Relaxed);
}

/// The process's limit in bytes.
pub fn limit() -> u64 {
    match LIMIT.load(Ordering::Relaxed) {
        0 => default_limit(),
        n => n,
    }
}

/// Refuses `bytes` (an estimate for `what`, e.g. "a 16384×16384 film with 5 layers") when it
/// exceeds the limit; the message gives both.
pub fn check(what: &str, bytes: u64) -> Result<(), String> {
    let limit = limit();
    if bytes > limit {
        Err(format!(
            "{what} needs about {}, more than the memory limit of {} (raise it with --max-memory)",
            format_bytes(bytes),
            format_bytes(limit)
        ))
    } else {
        Ok(())
    }
}

/// Bytes of `count` items of `size` bytes each, saturating (for estimates from untrusted sizes).
pub fn bytes_of(count: u64, size: u64) -> u64 {
    count.saturating_mul(size)
}

/// A byte count for people: "512 B", "3.2 MiB", "30.0 GiB".
pub fn format_bytes(b: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// Parses a size such as `512M`, `4G`, `4GiB`, `1.5g` or a plain byte count.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size (e.g. 512M, 4G)"))?;
    let mult = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1u64,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(format!("`{s}`: unknown unit (use K, M, G or T)")),
    };
    let bytes = v * mult as f64;
    if !bytes.is_finite() || bytes < 1.0 || bytes > u64::MAX as f64 {
        return Err(format!("`{s}` is not a usable size"));
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_size("512M").unwrap(), 512 << 20);
        assert_eq!(parse_size("4GiB").unwrap(), 4 << 30);
        assert_eq!(parse_size("1.5g").unwrap(), 3 << 29);
        assert_eq!(parse_size("1000").unwrap(), 1000);
        assert!(parse_size("lots").is_err());
        assert!(parse_size("3X").is_err());
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
        assert_eq!(format_bytes(12), "12 B");
    }

    #[test]
    fn the_default_is_a_fraction_of_physical_memory() {
        let p = physical();
        assert!(p > 1 << 28, "{p}");
        assert_eq!(default_limit(), (p as f64 * 0.75) as u64);
        let msg = check("a test", u64::MAX).unwrap_err();
        assert!(msg.contains("more than the memory limit"), "{msg}");
    }
}
