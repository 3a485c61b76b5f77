//! The `threads` keyword of the batched calls: how many threads a call may use.

use pyo3::prelude::*;
use rayon::ThreadPoolBuilder;

use crate::error;
use crate::sweep::whole;

/// The most threads a call may ask for.
const MAX_THREADS: usize = 1024;

/// How many threads a batched call may use: every core (rayon's global pool), or at most `k`
/// (a pool of its own of `k` threads, the calling thread waiting; the calling thread alone for
/// 1); either in parallel only for batches large enough to gain from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Threads {
    /// Every core, for a large enough batch.
    All,
    /// At most this many threads: the calling one for 1, a pool of its own beyond.
    Exactly(usize),
}

impl Threads {
    /// The keyword's value: None for every core, else a whole number from 1 to 1024.
    pub(crate) fn from_arg(threads: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(obj) = threads else {
            return Ok(Self::All);
        };
        let range = format!("from 1 to {MAX_THREADS}, or None for every core");
        match whole::<usize>(obj, "threads", &range)? {
            k @ 1..=MAX_THREADS => Ok(Self::Exactly(k)),
            k => Err(error(format!(
                "threads: expected a whole number {range}, got {k}"
            ))),
        }
    }

    /// Runs `work` (which uses rayon's parallel iterators) on the threads allowed: rayon's
    /// global pool for [`Threads::All`], a pool of `k` threads for [`Threads::Exactly`] (the
    /// batched calls run one thread's work on the calling thread instead, by
    /// [`Threads::parallel`]).
    pub(crate) fn install<R: Send>(self, work: impl FnOnce() -> R + Send) -> PyResult<R> {
        match self {
            Self::All => Ok(work()),
            Self::Exactly(k) => {
                let pool = ThreadPoolBuilder::new()
                    .num_threads(k)
                    .build()
                    .map_err(|e| error(format!("threads: cannot start {k} threads: {e}")))?;
                Ok(pool.install(work))
            }
        }
    }

    /// Whether a batch of `n` items runs in parallel ([`Threads::install`]) when `threshold`
    /// items are the least that gain from it: never on one thread.
    pub(crate) fn parallel(self, n: usize, threshold: usize) -> bool {
        match self {
            Self::All => n >= threshold,
            Self::Exactly(k) => k > 1 && n >= threshold,
        }
    }
}
