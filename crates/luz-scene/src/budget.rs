//! One memory budget for everything a scene makes while it is parsed and
//! rendered. The `luz` binary's allocator counts the bytes in use
//! ([`allocated`], [`freed`]); the parser looks at the count at every token,
//! and the places that make large things at once (arrays, include files,
//! strings, the frame buffer) ask [`would_exceed`] before they do. Passing the
//! budget is then a located error, never an allocation abort.
//!
//! Without the counting allocator (a library user, the tests) the count stays
//! 0 and only the up-front checks apply.

use std::sync::atomic::{AtomicUsize, Ordering};

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static LIMIT: AtomicUsize = AtomicUsize::new(usize::MAX);

/// The allocator handed out `n` bytes.
#[inline]
pub fn allocated(n: usize) {
    IN_USE.fetch_add(n, Ordering::Relaxed);
}

/// The allocator took back `n` bytes.
#[inline]
pub fn freed(n: usize) {
    IN_USE.fetch_sub(n, Ordering::Relaxed);
}

/// Bytes in use now (0 without the counting allocator).
#[inline]
pub fn in_use() -> usize {
    IN_USE.load(Ordering::Relaxed)
}

/// The budget in bytes (`usize::MAX`: none).
pub fn limit() -> usize {
    LIMIT.load(Ordering::Relaxed)
}

/// Set the budget.
pub fn set_limit(bytes: usize) {
    LIMIT.store(bytes, Ordering::Relaxed);
}

/// True once more is in use than the budget allows.
#[inline]
pub fn exceeded() -> bool {
    in_use() > limit()
}

/// True when `more` bytes on top of what is in use would pass the budget.
pub fn would_exceed(more: usize) -> bool {
    in_use().saturating_add(more) > limit()
}

/// `bytes` for people: "512 MB", "3.2 GB".
pub fn describe(bytes: usize) -> String {
    let b = bytes as f64;
    if b >= 1e12 {
        format!("{:.1} TB", b / 1e12)
    } else if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", b / 1e3)
    }
}

/// The message for a thing of `bytes` that would not fit.
pub fn refusal(what: &str, bytes: usize) -> String {
    format!(
        "{what} needs about {}, which with the {} in use passes the memory budget of {} (--max-memory SIZE sets it)",
        describe(bytes),
        describe(in_use()),
        describe(limit())
    )
}

/// Parse `--max-memory`'s value: a number of bytes with an optional `K`, `M`,
/// `G` or `T` (powers of 1024), e.g. `512M`, `4G`.
pub fn parse_size(text: &str) -> Option<usize> {
    let t = text.trim();
    let (num, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => (&t[..i], t[i..].to_ascii_uppercase()),
        None => (t, String::new()),
    };
    let shift = match unit.trim_end_matches('B').trim_end_matches('I') {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => return None,
    };
    let v: f64 = num.trim().parse().ok()?;
    (v.is_finite() && v > 0.0).then(|| (v * (1u64 << shift) as f64).min(usize::MAX as f64) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_with_their_units() {
        assert_eq!(parse_size("512M"), Some(512 << 20));
        assert_eq!(parse_size("4G"), Some(4 << 30));
        assert_eq!(parse_size("1.5g"), Some(3 << 29));
        assert_eq!(parse_size("2GiB"), Some(2 << 30));
        assert_eq!(parse_size("1000"), Some(1000));
        assert_eq!(parse_size("0"), None);
        assert_eq!(parse_size("-1G"), None);
        assert_eq!(parse_size("3X"), None);
        assert_eq!(describe(3_200_000_000), "3.2 GB");
    }
}
