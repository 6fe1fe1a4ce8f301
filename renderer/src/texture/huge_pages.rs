//! Huge pages for large read-mostly buffers: texture images and their pyramid levels.
//! Lookups read them at scattered positions; with 4 KiB pages a 1024² float texture's rows
//! are four pages each, so nearly every row a lookup touches is a TLB miss and a page walk,
//! where one 2 MiB page covers 32 rows. On the filter benchmark's 1024² texture bilinear
//! lookups took 44 ns instead of 50–64 ns; trilinear and EWA lookups, which read coarser
//! levels too, moved within noise (BENCHMARKS.md). A hint: contents never change, and where
//! the system has no transparent huge pages (or is not Linux) nothing happens.
//!
//! On Linux, [`advise`] marks the 2 MiB-aligned interior of a buffer `MADV_HUGEPAGE` and asks
//! for it to be collapsed into huge pages now (`MADV_COLLAPSE`, Linux 6.1), not whenever the
//! kernel's background scan gets to it. The BVH's nodes and triangle packs were advised the
//! same way and traced no faster (three alternating rounds against Embree), so they are not.
//! Hand-written: no crate offers it; `libc` supplies the call.

/// Buffers smaller than this are left alone: 4 KiB pages already reach that far from the TLB
/// (an AMD Zen core's second-level TLB holds 2048 of them, 8 MiB). Advising the 512² (4 MiB)
/// zone plate texture gave its render no gain in four alternating rounds.
pub const MIN_BYTES: usize = 8 << 20;

/// The huge page size on x86-64 and most aarch64 Linux systems.
const HUGE_PAGE: usize = 2 << 20;

/// Asks for `buf`'s memory to be backed by huge pages where the system offers them; returns
/// the bytes advised (0 for a small buffer or a system without them). Contents are unchanged.
pub fn advise<T>(buf: &[T]) -> usize {
    let bytes = std::mem::size_of_val(buf);
    if bytes < MIN_BYTES {
        return 0;
    }
    let start = buf.as_ptr() as usize;
    let (lo, hi) = (
        start.next_multiple_of(HUGE_PAGE),
        (start + bytes) / HUGE_PAGE * HUGE_PAGE,
    );
    if hi <= lo {
        return 0;
    }
    madvise_huge(lo, hi - lo)
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn madvise_huge(addr: usize, len: usize) -> usize {
    // SAFETY: [addr, addr + len) lies inside a live allocation (a slice the caller borrows).
    // Neither advice changes its contents: MADV_HUGEPAGE only marks the range, and
    // MADV_COLLAPSE copies its pages into huge pages and maps those in their place.
    unsafe {
        let p = addr as *mut libc::c_void;
        if libc::madvise(p, len, libc::MADV_HUGEPAGE) != 0 {
            return 0;
        }
        // Fails harmlessly (EINVAL on kernels before 6.1, EAGAIN without free huge pages):
        // the range stays marked for the background scan.
        libc::madvise(p, len, libc::MADV_COLLAPSE);
    }
    len
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn madvise_huge(_addr: usize, _len: usize) -> usize {
    0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advice_keeps_contents_and_skips_small_buffers() {
        let v: Vec<u64> = (0..(16 << 20) / 8).map(|i| i * 2654435761).collect();
        let small = vec![1u8; MIN_BYTES - 1];
        assert_eq!(advise(&small), 0);
        let advised = advise(&v);
        assert!(advised <= std::mem::size_of_val(&v[..]));
        assert_eq!(advised % HUGE_PAGE, 0);
        // Where the kernel has transparent huge pages, a 16 MiB buffer's aligned interior
        // (at least 14 MiB) is advised.
        let thp = std::path::Path::new("/sys/kernel/mm/transparent_hugepage/enabled").exists();
        if cfg!(all(target_os = "linux", target_env = "gnu")) && thp {
            assert!(advised >= 7 * HUGE_PAGE, "{advised}");
        }
        assert!(v
            .iter()
            .enumerate()
            .all(|(i, &x)| x == i as u64 * 2654435761));
    }
}
