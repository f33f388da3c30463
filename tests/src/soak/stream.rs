//! The month through the estimator as firmware would run it: the samples made on one thread
//! ([`Source`]) in fixed chunks through a bounded channel (the chunks handed back and
//! reused), fed to one `Estimator<'_, 1024>` on another in 512-sample blocks, with a
//! tachometer and a load signal, every estimate read and checked ([`Tally`]).

use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::time::Instant;

use estimator_core::estimator::{Config, Estimator};
use estimator_core::table::Table;
use estimator_core::testing::Lcg64;
use table_gen::bearing::Bearing;

use super::plan::{Plan, SHIFTS};
use super::signal::{Error, Source};
use super::tally::Tally;

/// The estimator the soak runs (the harness's `PULSE` 1024).
pub type SoakEstimator<'a> = Estimator<'a, 1024>;
/// Samples per chunk between the threads (64 blocks of 512, 1.6 s at 20 kHz).
pub const CHUNK: usize = 64 * 512;
/// Chunks in existence (filled, in the channel or being read): 8 × 128 KiB, 1 MiB.
pub const CHUNKS: usize = 8;

/// How the stream reaches the estimator and how it is read.
#[derive(Debug, Clone, Copy)]
pub struct Feed {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Samples per `process` call.
    pub block: usize,
    /// A tachometer reading (`set_speed_hz`) every this many seconds.
    pub tacho_every_s: f64,
    /// The tachometer's relative jitter: each reading the truth × (1 + u), u uniform in ±it.
    pub tacho_jitter: f64,
    /// The estimate is read every this many seconds.
    pub report_every_s: f64,
}

impl Default for Feed {
    /// 20 kHz in 512-sample blocks, a tachometer every 0.5 s with ±0.5 % jitter (the hour's
    /// soak of the suite), an estimate a second.
    fn default() -> Self {
        Self {
            fs_hz: 20_000.0,
            block: 512,
            tacho_every_s: 0.5,
            tacho_jitter: 0.005,
            report_every_s: 1.0,
        }
    }
}

/// Where the run stands, at each checkpoint.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Stream time, s.
    pub t_s: f64,
    /// Samples so far.
    pub samples: u64,
    /// Wall time so far, s.
    pub wall_s: f64,
    /// The process's resident set, KiB.
    pub rss_kib: Option<u64>,
    /// The checks so far.
    pub tally: &'a Tally,
}

/// What the run measured.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Samples streamed.
    pub samples: u64,
    /// Wall time of the stream (the source's set-up excluded), s.
    pub wall_s: f64,
    /// Wall time the source spent rendering tiles, s (on its thread).
    pub render_s: f64,
    /// The checks.
    pub tally: Tally,
    /// `size_of` the estimator at the start and the end, B.
    pub estimator_bytes: (usize, usize),
    /// The process's resident set at the stream's start, after the warm-up checkpoint and
    /// at the end, KiB.
    pub rss_kib: (Option<u64>, Option<u64>, Option<u64>),
}

/// The process's resident set (`VmRSS` of /proc/self/status), KiB.
pub fn rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// A filled chunk: its first sample's index and the samples (or why it could not be made).
type Chunk = Result<(u64, Vec<f32>), Error>;

/// Fill chunks of the `total` samples from `source` until done or the receiver is gone.
fn produce(
    mut source: Source,
    total: u64,
    free: &Receiver<Vec<f32>>,
    full: &SyncSender<Chunk>,
) -> f64 {
    let mut n0 = 0u64;
    while n0 < total {
        let Ok(mut buf) = free.recv() else { break };
        let len = (CHUNK as u64).min(total - n0) as usize;
        buf.resize(len, 0.0);
        let r = source.fill(n0, &mut buf).map(|()| (n0, buf));
        let failed = r.is_err();
        if full.send(r).is_err() || failed {
            break;
        }
        n0 += len as u64;
    }
    source.render_s
}

/// Stream `plan` on `bearing` (table `bytes`) as `feed` says, calling `progress` at every
/// `checkpoint_s` of stream; the warm-up's resident set is the one at the first checkpoint.
pub fn run(
    bearing: Bearing,
    bytes: &[u8],
    plan: Plan,
    feed: &Feed,
    checkpoint_s: f64,
    mut progress: impl FnMut(&Progress<'_>),
) -> Result<Summary, Error> {
    let table = Table::from_bytes(bytes).map_err(|e| format!("table: {e:?}"))?;
    let source = Source::new(bearing, plan, feed.fs_hz)?;
    let total = (plan.duration_s * feed.fs_hz).round() as u64;
    let (free_tx, free_rx) = sync_channel::<Vec<f32>>(CHUNKS);
    let (full_tx, full_rx) = sync_channel::<Chunk>(CHUNKS - 2);
    for _ in 0..CHUNKS {
        free_tx.send(Vec::with_capacity(CHUNK))?;
    }
    std::thread::scope(|s| {
        let producer = s.spawn(move || produce(source, total, &free_rx, &full_tx));
        let r = consume(
            table,
            plan,
            feed,
            checkpoint_s,
            &full_rx,
            &free_tx,
            &mut progress,
        );
        drop(full_rx);
        let render_s = producer
            .join()
            .map_err(|_| "the source's thread panicked")?;
        r.map(|mut sum| {
            sum.render_s = render_s;
            sum
        })
    })
}

/// The estimator's side: every chunk from `full` in blocks through the estimator, checked.
fn consume(
    table: Table<'_>,
    plan: Plan,
    feed: &Feed,
    checkpoint_s: f64,
    full: &Receiver<Chunk>,
    free: &SyncSender<Vec<f32>>,
    progress: &mut impl FnMut(&Progress<'_>),
) -> Result<Summary, Error> {
    let g = table.geometry();
    let (load0, speed0) = SHIFTS[0];
    let cfg = Config::new(feed.fs_hz as f32, speed0 as f32, load0 as f32);
    let mut est = SoakEstimator::new(cfg, table).map_err(|e| format!("estimator: {e:?}"))?;
    let bytes0 = std::mem::size_of_val(&est);
    let mut tacho = Lcg64(plan.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) | 1);
    let mut tally = Tally::new(0.05, 32.0, 100.0);
    let (mut load, mut prev) = (load0, plan.truth_at(0.0));
    let (mut next_tacho, mut next_report, mut next_check) =
        (0.0, feed.report_every_s, checkpoint_s);
    let mut day = None;
    let rss0 = rss_kib();
    let mut rss_warm = None;
    let t0 = Instant::now();
    let mut samples = 0u64;
    for chunk in full.iter() {
        let (n0, buf) = chunk?;
        for (i, x) in buf.chunks(feed.block).enumerate() {
            let n = n0 + (i * feed.block) as u64;
            let t = n as f64 / feed.fs_hz;
            let now = plan.truth_at(t);
            if day != Some(plan.day_of(t)) {
                day = Some(plan.day_of(t));
                for e in plan.events_of_day(plan.day_of(t)) {
                    let (a, d) = e.span();
                    tally.change(a + d, plan.truth_at(a + d).speed_hz, &g, "event end");
                }
            }
            if now.size_m != prev.size_m {
                tally.change(now.start_s, now.speed_hz, &g, "size step");
            } else if now.load_n != prev.load_n || now.speed_hz != prev.speed_hz {
                tally.change(now.start_s, now.speed_hz, &g, "shift");
            }
            prev = now;
            if now.load_n != load {
                load = now.load_n;
                est.set_load_n(load as f32)
                    .map_err(|e| format!("set_load_n: {e:?}"))?;
            }
            if t >= next_tacho {
                let u = tacho.uniform() - 0.5;
                let reading = now.speed_hz * (1.0 + 2.0 * feed.tacho_jitter * u);
                est.set_speed_hz(reading as f32)
                    .map_err(|e| format!("set_speed_hz: {e:?}"))?;
                next_tacho += feed.tacho_every_s;
            }
            est.process(x);
            let end = (n + x.len() as u64) as f64 / feed.fs_hz;
            while end >= next_report {
                tally.check(end, &est.estimate(), &plan.truth_at(end), &g);
                next_report += feed.report_every_s;
            }
        }
        samples += buf.len() as u64;
        let end = samples as f64 / feed.fs_hz;
        if end >= next_check {
            let rss = rss_kib();
            rss_warm = rss_warm.or(Some(rss));
            progress(&Progress {
                t_s: end,
                samples,
                wall_s: t0.elapsed().as_secs_f64(),
                rss_kib: rss,
                tally: &tally,
            });
            next_check += checkpoint_s;
        }
        // The receiver is gone only once the source stopped; nothing to hand back to then.
        let _ = free.send(buf);
    }
    Ok(Summary {
        samples,
        wall_s: t0.elapsed().as_secs_f64(),
        render_s: 0.0,
        tally,
        estimator_bytes: (bytes0, std::mem::size_of_val(&est)),
        rss_kib: (rss0, rss_warm.flatten(), rss_kib()),
    })
}
