//! The command's allocator: the system allocator, with every large block
//! (4 MiB and up: frame buffers, masks, light maps) advised to the kernel
//! as a candidate for transparent huge pages (`madvise(MADV_HUGEPAGE)`,
//! Linux only; elsewhere it is the system allocator unchanged).
//!
//! Why: a one-shot render touches every page of its fresh buffers once,
//! and on a virtual machine each 4 KiB page fault costs microseconds. With
//! the kernel's huge pages in `madvise` mode (the common default), a
//! 1920 × 1080 frame of two triangles took 0.07 s from start to PNG on
//! disk, 0.03 s with huge pages (this machine, 2026-12-17; `README.md`,
//! Performance). The library itself has no `unsafe`; a library user picks
//! their own allocator.
//!
//! What it does not do: change where or how memory is allocated, or
//! anything a render computes (the bytes are the same with or without).

#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, advising large blocks for huge pages.
pub struct HugePages;

/// Blocks of at least this many bytes are advised.
const LARGE: usize = 4 << 20;

// SAFETY: every operation is the system allocator's own, with the same
// arguments, and its result is returned unchanged, so the `GlobalAlloc`
// contract holds as it does for `System`. `advise` only gives the kernel
// advice about memory the block already owns (see there).
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on as is.
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through this allocator.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `ptr` came from `System` through this allocator; the
        // caller's contract for `realloc` is passed on as is.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        advise(p, new_size);
        p
    }
}

/// Advises the pages of the block at `p` of `size` bytes for huge pages.
#[cfg(target_os = "linux")]
fn advise(p: *mut u8, size: usize) {
    const PAGE: usize = 4096;
    if p.is_null() || size < LARGE {
        return;
    }
    // From the start of the block's first page (madvise wants a page
    // boundary; that page holds the block's start, so it is mapped) to
    // the block's end.
    let start = p as usize & !(PAGE - 1);
    let len = p as usize + size - start;
    // SAFETY: MADV_HUGEPAGE neither frees, moves nor changes the contents
    // of any memory: it marks the mapping so that later page faults (and
    // the kernel's background collapsing, which copies contents exactly)
    // may use 2 MiB pages. The range lies in mappings this process owns
    // (the block, and the rest of its first page, which is the same
    // mapping). Where the advice cannot be taken (a page size other than
    // 4 KiB, no huge pages in the kernel) madvise returns an error, which
    // is ignored: it is only advice.
    unsafe {
        libc::madvise(start as *mut libc::c_void, len, libc::MADV_HUGEPAGE);
    }
}

/// Elsewhere: nothing to advise.
#[cfg(not(target_os = "linux"))]
fn advise(_p: *mut u8, _size: usize) {}
