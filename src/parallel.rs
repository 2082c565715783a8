//! Fork-join helpers over fixed partitions: the work is split into
//! contiguous runs decided by the input's size and the thread count alone,
//! and every element's result depends only on its own inputs, so the split
//! never changes a result (the determinism rule of `ARCHITECTURE.md`).
//!
//! What it does not do: work stealing or any scheduling that depends on
//! who finishes first; a thread pool (scoped threads are spawned per call,
//! which costs tens of microseconds against frames of milliseconds).

/// Runs `f` on every item, the items split into `threads` contiguous runs.
pub(crate) fn for_each<T: Send>(items: &mut [T], threads: usize, f: impl Fn(&mut T) + Sync) {
    if threads <= 1 || items.len() <= 1 {
        items.iter_mut().for_each(f);
        return;
    }
    let per = items.len().div_ceil(threads);
    std::thread::scope(|s| {
        for run in items.chunks_mut(per) {
            let f = &f;
            s.spawn(move || run.iter_mut().for_each(f));
        }
    });
}

/// Runs `f(first_row, rows)` over `buf` (rows of `width`) split into
/// contiguous runs of whole rows, one per thread.
pub(crate) fn rows<T: Send>(
    buf: &mut [T],
    width: usize,
    threads: usize,
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    let rows = buf.len() / width.max(1);
    let t = threads.clamp(1, rows.max(1));
    let per = rows.div_ceil(t).max(1) * width;
    if t == 1 {
        f(0, buf);
        return;
    }
    std::thread::scope(|s| {
        for (k, chunk) in buf.chunks_mut(per).enumerate() {
            let f = &f;
            s.spawn(move || f(k * per / width, chunk));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_once_whatever_the_thread_count() {
        for threads in [0, 1, 2, 3, 7, 64] {
            let mut items: Vec<u32> = (0..37).collect();
            for_each(&mut items, threads, |x| *x = *x * 2 + 1);
            let want: Vec<u32> = (0..37).map(|x| x * 2 + 1).collect();
            assert_eq!(items, want, "threads {threads}");
        }
    }

    #[test]
    fn rows_are_whole_and_numbered_from_their_first() {
        for threads in [1, 2, 3, 5, 16] {
            let (width, height) = (4, 11);
            let mut buf = vec![(0usize, 0usize); width * height];
            rows(&mut buf, width, threads, |first, run| {
                assert_eq!(run.len() % width, 0, "a run of whole rows");
                for (k, px) in run.iter_mut().enumerate() {
                    *px = (first + k / width, k % width);
                }
            });
            for (i, &(y, x)) in buf.iter().enumerate() {
                assert_eq!((y, x), (i / width, i % width), "threads {threads}");
            }
        }
    }
}
