//! The one worker pool of training: `count` jobs on a few scoped threads, each worker pulling the
//! next index, results returned in index order whatever the scheduling. Episode collection and
//! the held-out evaluation both run on it, so their results do not depend on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// Runs `work(&mut state, i)` for every `i` in `0..count` on `threads` workers (at least one,
/// at most `count`) and returns the results in index order; the error of the lowest failing
/// index, if any. Each worker makes its own `state` with `init` when it starts (a controller
/// reused across its jobs, say) and keeps it for every job it takes.
pub fn run_indexed<S, T, I, W>(count: usize, threads: usize, init: I, work: W) -> Result<Vec<T>>
where
    I: Fn() -> S + Sync,
    W: Fn(&mut S, usize) -> Result<T> + Sync,
    T: Send,
{
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..count).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, count.max(1)) {
            scope.spawn(|| {
                let mut state = init();
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= count {
                        break;
                    }
                    let r = work(&mut state, i);
                    if let Ok(mut guard) = results.lock() {
                        guard[i] = Some(r);
                    }
                }
            });
        }
    });
    let results = results.into_inner().map_err(|_| Error::Internal("a worker panicked".into()))?;
    results.into_iter().enumerate().map(|(i, r)| r.unwrap_or_else(|| Err(Error::Internal(format!("job {i} was not run"))))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn results_come_back_in_index_order_whatever_the_thread_count() {
        let expected: Vec<usize> = (0..37).map(|i| i * i).collect();
        for threads in [1, 2, 3, 8, 100] {
            let inits = AtomicUsize::new(0);
            let out = run_indexed(
                37,
                threads,
                || {
                    inits.fetch_add(1, Ordering::SeqCst);
                    0usize
                },
                |jobs, i| {
                    *jobs += 1;
                    // Uneven job lengths, so that workers finish out of order.
                    std::thread::sleep(Duration::from_micros(((i * 7919) % 13) as u64 * 40));
                    Ok(i * i)
                },
            )
            .unwrap();
            assert_eq!(out, expected, "{threads} threads");
            let made = inits.load(Ordering::SeqCst);
            assert!(made >= 1 && made <= threads.min(37), "{threads} threads made {made} worker states");
        }
        assert!(run_indexed(0, 4, || (), |_, i| Ok(i)).unwrap().is_empty());
    }

    #[test]
    fn the_lowest_failing_index_is_the_error() {
        for threads in [1, 3] {
            let r = run_indexed(10, threads, || (), |_, i| if i == 4 || i == 7 { Err(Error::invalid(format!("job {i}"))) } else { Ok(i) });
            assert!(matches!(&r, Err(Error::InvalidArgument(m)) if m == "job 4"), "{r:?}");
        }
    }
}
