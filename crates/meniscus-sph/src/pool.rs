//! How a step uses the rayon pool. A DFSPH step is ~30 short parallel loops with serial code between them;
//! rayon's idle workers yield to the operating system and then sleep, so each loop's second half would reach
//! them late. Here the other workers keep polling the pool for the step's whole duration (as OpenMP's active
//! wait does); the measured gain is in `bench/RESULTS.md` ("Polling workers").

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How long a polling worker goes on without finding work before it stops polling and idles as rayon's
/// workers do. It bounds the CPU time burnt in a long serial stretch, and it guarantees that steps running at
/// once in one pool (tests) never wait on each other for good: a worker may be polling for one step while a
/// step it interrupted waits underneath.
const IDLE_LIMIT: Duration = Duration::from_micros(500);

/// Runs `step` on a worker of the current rayon pool while the pool's other workers poll for its parallel
/// work, and returns its result. Results do not depend on it: which thread runs which part never changes a
/// sum (`solver::chunked`). Nothing is allocated (the polling jobs are `rayon::join` halves, on the stack).
pub(crate) fn with_polling_workers<R: Send>(step: impl FnOnce() -> R + Send) -> R {
    let done = AtomicBool::new(false);
    let pollers = rayon::current_num_threads().saturating_sub(1);
    // `scope` moves the step onto a worker first (with one thread too): the loops are then not handed from
    // the calling thread to the pool and back one by one.
    rayon::scope(|_| with_pollers(pollers, &done, step))
}

/// `step` with `pollers` polling jobs queued underneath it (each `join` queues its second half for another
/// worker to take and runs the first itself); `done` is set when `step` returns.
fn with_pollers<R: Send>(pollers: usize, done: &AtomicBool, step: impl FnOnce() -> R + Send) -> R {
    if pollers == 0 {
        let result = step();
        done.store(true, Ordering::Release);
        return result;
    }
    rayon::join(|| with_pollers(pollers - 1, done, step), || poll_until(done)).0
}

/// Runs the pool's pending jobs until `done` is set or no job has come for [`IDLE_LIMIT`].
fn poll_until(done: &AtomicBool) {
    let mut idle_since = Instant::now();
    while !done.load(Ordering::Acquire) {
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => idle_since = Instant::now(),
            _ if idle_since.elapsed() > IDLE_LIMIT => return,
            _ => std::hint::spin_loop(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn parallel_work_inside_gives_its_result() {
        let sum: u64 = with_polling_workers(|| (0..100_000u64).into_par_iter().map(|i| i * i).sum());
        assert_eq!(sum, (0..100_000u64).map(|i| i * i).sum());
    }

    #[test]
    fn steps_in_many_threads_at_once_all_finish() {
        // Concurrent callers share one pool; each call's workers may be polling for another's step.
        let totals: Vec<u64> = (0..8u64)
            .into_par_iter()
            .map(|k| {
                (0..20)
                    .map(|_| with_polling_workers(|| (0..10_000u64).into_par_iter().map(|i| i ^ k).sum::<u64>()))
                    .sum()
            })
            .collect();
        let expected: Vec<u64> = (0..8u64).map(|k| 20 * (0..10_000u64).map(|i| i ^ k).sum::<u64>()).collect();
        assert_eq!(totals, expected);
    }
}
