//! The rows on a pool of threads (rayon), their results handed on in manifest order: each
//! row's result as soon as it and every row before it are done, so the lines printed and the
//! results written are the same whatever the thread count.

use std::io::IsTerminal as _;
use std::sync::mpsc;

/// Run `job` for each of `0..count` on `threads` threads (`None`: one per core), calling
/// `done` with each result in index order, on the calling thread.
pub(super) fn ordered<T: Send>(
    count: usize,
    threads: Option<usize>,
    job: impl Fn(usize) -> T + Sync,
    mut done: impl FnMut(usize, T),
) -> Result<usize, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .thread_name(|i| format!("batch-{i}"))
        .build()?;
    let used = pool.current_num_threads();
    let (tx, rx) = mpsc::channel::<(usize, T)>();
    std::thread::scope(|s| {
        let job = &job;
        s.spawn(move || {
            pool.install(|| {
                use rayon::prelude::*;
                (0..count).into_par_iter().for_each_with(tx, |tx, i| {
                    // The receiver lives until every result is in: a send cannot fail.
                    let _ = tx.send((i, job(i)));
                });
            });
        });
        // Results that came in ahead of an earlier row's wait here.
        let mut waiting: Vec<Option<T>> = (0..count).map(|_| None).collect();
        let mut next = 0;
        for (i, r) in rx {
            if let Some(slot) = waiting.get_mut(i) {
                *slot = Some(r);
            }
            while let Some(r) = waiting.get_mut(next).and_then(Option::take) {
                done(next, r);
                next += 1;
            }
        }
    });
    Ok(used)
}

/// A bar of rows done on stderr, where both stdout and stderr are terminals and one is
/// wanted (`--quiet` wants none).
pub(super) fn progress_bar(wanted: bool, rows: usize) -> Option<indicatif::ProgressBar> {
    if !wanted || !std::io::stderr().is_terminal() || !std::io::stdout().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(rows as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{spinner} [{bar:40}] {pos}/{len} rows ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    Some(bar)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::ordered;

    #[test]
    fn results_come_in_index_order_whatever_the_thread_count() {
        for threads in [1, 2, 4] {
            let mut got = Vec::new();
            // Later rows finish first: the early ones sleep longest.
            let used = ordered(
                12,
                Some(threads),
                |i| {
                    std::thread::sleep(std::time::Duration::from_millis((12 - i as u64) * 2));
                    i * 10
                },
                |i, r| got.push((i, r)),
            )
            .unwrap();
            assert_eq!(used, threads);
            let want: Vec<(usize, usize)> = (0..12).map(|i| (i, i * 10)).collect();
            assert_eq!(got, want, "{threads} threads");
        }
    }
}
