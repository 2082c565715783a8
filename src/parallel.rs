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

/// Runs `f` on each item on a thread of its own and returns the results
/// in the items' order. A panic on any thread is resumed on the caller
/// (with its own payload) once every thread has finished, so a bug never
/// gives a half-finished result.
pub(crate) fn map_threads<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    std::thread::scope(|s| {
        let f = &f;
        let handles: Vec<_> = items
            .into_iter()
            .map(|item| s.spawn(move || f(item)))
            .collect();
        let results: Vec<_> = handles.into_iter().map(|h| h.join()).collect();
        results
            .into_iter()
            .map(|r| r.unwrap_or_else(|payload| std::panic::resume_unwind(payload)))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_threads_keeps_the_order() {
        let out = map_threads((0..5u64).collect(), |x| x * x);
        assert_eq!(out, vec![0, 1, 4, 9, 16]);
    }

    #[test]
    fn a_worker_panic_reaches_the_caller() {
        // The fill's workers once returned 0 for a panicked thread
        // (`join().unwrap_or(0)`): a bug gave a half-drawn frame and exit
        // 0. Every fork-join helper must resume the panic instead.
        let quiet = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let mapped = std::panic::catch_unwind(|| {
            map_threads(vec![1u32, 2, 3], |x| {
                assert!(x != 2, "worker 2 fails");
                x
            })
        });
        let each = std::panic::catch_unwind(|| {
            let mut items = vec![1u32, 2, 3, 4];
            for_each(&mut items, 2, |x| assert!(*x != 3, "item 3 fails"));
        });
        let rows_run = std::panic::catch_unwind(|| {
            let mut buf = vec![0u8; 8];
            rows(&mut buf, 2, 2, |first, _| {
                assert!(first == 0, "second run fails")
            });
        });
        std::panic::set_hook(quiet);
        let message = |r: std::thread::Result<_>| {
            let payload = r.expect_err("the panic must reach the caller");
            payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default()
        };
        assert_eq!(message(mapped.map(|_| ())), "worker 2 fails");
        // `thread::scope` re-panics for threads nobody joined (with its
        // own message): the failure is not lost either.
        assert!(each.is_err(), "for_each lost a worker's panic");
        assert!(rows_run.is_err(), "rows lost a worker's panic");
    }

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
