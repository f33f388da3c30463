//! firmware-sim: replays test-rig recordings through estimator-core block by block.

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use estimator_core::estimator::{FaultSelect, Status};
use firmware_sim::raw::{RawFormat, RawLayout};
use firmware_sim::report::{RunReport, RunStatus};
use firmware_sim::run::{RefineSpeed, RunOptions, DEFAULT_BLOCK};

/// Exit codes, as `--help` states them (and README.md).
const EXIT_CODES: &str = "\
Exit codes:
  run:    0 a size is reported (status ok); 1 it ran but gives no size (the status and its
          why say why: no_fault_found, unpaired, outside_table, ...); 2 usage or input error
          (bad arguments; an unreadable or corrupt recording, table or conditions file; an
          output that cannot be written)
  batch:  0 every row ran (with or without a size); 1 some row could not run (status error:
          its file unreadable or not the manifest's sha256); 2 usage or input error (bad
          arguments; an unreadable manifest; a row whose table cannot be resolved or read;
          an output that cannot be written)
Errors are printed as `firmware-sim: error: <what>` and one `  caused by: <why>` line per
cause.";

const RUN_EXAMPLES: &str = "\
Examples:
  # the sample recording at its speed and load: size, bound, status
  firmware-sim run --table tables/NU1007.tbl \\
      --recording tables/samples/NU1007_outer_0.62mm_1200N_3Hz.wav --speed-hz 3 --load-n 1200
  # a MATLAB variable, nominal speed refined from the signal, load only known to a range
  firmware-sim run --table tables/HIT-SM.tbl --recording OR5_900.mat --signal z15_1 \\
      --speed-rpm 900 --refine-speed --load-range-n 20..200 --json
  # a CSV (no rate in the file), with plots and a trace of the estimate over time
  firmware-sim run --table tables/NU1007.tbl --recording rec.csv --fs-hz 20000 \\
      --speed-hz 3 --plot out/ --trace trace.csv
  # in a script: sized or not
  if firmware-sim run --table t.tbl --recording r.wav --speed-hz 3 --json > r.json; then ...
  # a live stream: raw samples on stdin, one JSON line every 5 s of stream and at the end
  arecord -f S16_LE -c 2 -r 48000 -t raw | firmware-sim run --table tables/6205.tbl \\
      --recording - --format s16le --channels 2 --channel 1 --fs-hz 48000 --speed-hz 24.8 \\
      --every-s 5

Exit codes: 0 a size is reported (status ok); 1 it ran, no size (the status says why);
2 usage or input error.";

const BATCH_EXAMPLES: &str = "\
Examples:
  # the shared recordings (each row's table from its bearing), results and a plot
  firmware-sim batch ../shared/recordings/manifest.csv --out results.csv --plot accuracy.png
  # your own manifest: `path,fs_hz,table` is enough (table: a .tbl path relative to the
  # manifest, or a name in --tables such as NU1007)
  firmware-sim batch my/manifest.csv --out results.json
  # one table for every row without a table cell
  firmware-sim batch my/manifest.csv --table tables/6205.tbl
  # a folder of WAVs from one machine (or a glob: 'pump/*.wav'), on 4 threads; a file's
  # sidecar pump/x.wav.json ({\"speed_hz\": 24.5}) overrides the flags for it
  firmware-sim batch pump/ --table 6205 --speed-hz 24.8 --load-n 800 --threads 4 --out r.csv

Manifest columns (by header name, any order): path (required); table; fs_hz (required where
the file states no rate: CSV, NPY); signal_variable; shaft_rpm or speed_hz; radial_load_n;
fault and size_mm (the truth: the summary scores what is given); sha256 (checked where
given); dataset, bearing, motor_load, rpm_variable, samples. A row's table: its table cell,
else --table, else its bearing's (the shared recordings' tables).

Exit codes: 0 every row ran; 1 some row could not run (status error); 2 usage or input
error (manifest, a table that cannot be resolved: before any row runs).";

#[derive(Parser, Debug)]
#[command(
    name = "firmware-sim",
    version,
    about = "Replay recordings through the spall-size estimator, block by block, as firmware would",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Run one recording through the estimator and report the estimate
    #[command(after_help = RUN_EXAMPLES)]
    Run(RunArgs),
    /// Run every recording of a manifest (CSV) and summarise
    #[command(after_help = BATCH_EXAMPLES)]
    Batch(BatchArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug)]
enum FaultArg {
    /// Decide from the envelope spectrum
    Auto,
    /// Outer ring
    Outer,
    /// Inner ring
    Inner,
}

impl From<FaultArg> for FaultSelect {
    fn from(f: FaultArg) -> Self {
        match f {
            FaultArg::Auto => FaultSelect::Auto,
            FaultArg::Outer => FaultSelect::Outer,
            FaultArg::Inner => FaultSelect::Inner,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug)]
enum FormatArg {
    /// Signed 16-bit integers
    S16le,
    /// Signed 32-bit integers
    S32le,
    /// 32-bit floats
    F32le,
}

impl From<FormatArg> for RawFormat {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::S16le => RawFormat::S16le,
            FormatArg::S32le => RawFormat::S32le,
            FormatArg::F32le => RawFormat::F32le,
        }
    }
}

#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Calibration table (.tbl)
    #[arg(long)]
    table: PathBuf,
    /// Recording (.wav, .csv, .npy, .mat), or `-`: raw samples from stdin (a live stream:
    /// --format and --fs-hz required; one JSON line every --every-s)
    #[arg(long)]
    recording: PathBuf,
    /// `--recording -`: the samples' encoding (little-endian)
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    /// `--recording -`: interleaved channels per frame
    #[arg(long, value_name = "N")]
    channels: Option<usize>,
    /// `--recording -`: the channel to read, 0-based
    #[arg(long, value_name = "K")]
    channel: Option<usize>,
    /// `--recording -`: units per code (default: s16le 1/32768, s32le 1/2^31, i.e. ±1.0 at
    /// full scale as the WAV reader; f32le 1)
    #[arg(long)]
    scale: Option<f64>,
    /// `--recording -`: seconds of stream between the JSON lines (default 1)
    #[arg(long)]
    every_s: Option<f64>,
    /// Signal: WAV channel, CSV column, NPY column, MAT variable (struct.field)
    #[arg(long)]
    signal: Option<String>,
    /// Sampling rate, Hz: required where the file does not state it; where the file states
    /// another rate, an error unless --fs-hz-override
    #[arg(long)]
    fs_hz: Option<f64>,
    /// --fs-hz replaces the rate the file states (a header known to be wrong)
    #[arg(long, requires = "fs_hz")]
    fs_hz_override: bool,
    /// Shaft speed, Hz (else from the file)
    #[arg(long, conflicts_with = "speed_rpm")]
    speed_hz: Option<f64>,
    /// Shaft speed, rpm (else from the file)
    #[arg(long)]
    speed_rpm: Option<f64>,
    /// Radial load, N (else from the file, else unknown)
    #[arg(long, conflicts_with = "load_range_n")]
    load_n: Option<f64>,
    /// The radial load is only known to lie in LOW..HIGH, N (e.g. 0..150): the size is
    /// bounded over the range and given at both ends
    #[arg(long, value_name = "LOW..HIGH", value_parser = parse_range)]
    load_range_n: Option<(f64, f64)>,
    /// The speed is nominal (no tachometer): refine it from the envelope spectrum (±12 %)
    #[arg(long)]
    refine_speed: bool,
    /// Fault kind
    #[arg(long, value_enum, default_value_t = FaultArg::Auto)]
    fault: FaultArg,
    /// Samples per process() call (a DMA half-buffer)
    #[arg(long, default_value_t = DEFAULT_BLOCK, value_parser = parse_block)]
    block: usize,
    /// |sample| at or above this counts as clipped
    #[arg(long)]
    clip_level: Option<f32>,
    /// Print one JSON object instead of text
    #[arg(long)]
    json: bool,
    /// Write PNG plots (envelope spectrum, averaged pulse, size over time) into DIR
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Time-varying speed and load: a CSV `t_s,speed_hz,load_n` (header required, rows in
    /// time order, an empty cell keeps the previous value), applied between blocks as the
    /// stream reaches each row. Its rows at t = 0 give the initial values, else
    /// --speed-hz/--speed-rpm/--load-n (or the file) do
    #[arg(long, value_name = "FILE.csv", conflicts_with = "load_range_n")]
    conditions: Option<PathBuf>,
    /// Write the estimate every --trace-every-s of stream (and at the end) to FILE as CSV:
    /// t_s,status,input_problem,kind,size_mm,size_low_mm,size_high_mm,interval_s,
    /// evidence_age_s,speed_hz,load_n,pulses,pulses_used,unpaired_pulses
    #[arg(long, value_name = "FILE.csv")]
    trace: Option<PathBuf>,
    /// Seconds of stream between the rows of --trace
    #[arg(long, default_value_t = 1.0, requires = "trace")]
    trace_every_s: f64,
}

#[derive(clap::Args, Debug)]
struct BatchArgs {
    /// The manifest (CSV): one row per recording, only `path` required (see README); or a
    /// folder, or a glob such as 'recs/pump_*.wav': one row per recording file, its
    /// conditions from its sidecar <file>.json (manifest columns as keys) or the flags below
    manifest: PathBuf,
    /// Sampling rate, Hz, of every row that gives none (its cell, its file)
    #[arg(long)]
    fs_hz: Option<f64>,
    /// Shaft speed, Hz, of every row that gives none (nominal: refined from the signal where
    /// the file records none)
    #[arg(long, conflicts_with = "speed_rpm")]
    speed_hz: Option<f64>,
    /// As --speed-hz, in rpm
    #[arg(long)]
    speed_rpm: Option<f64>,
    /// Radial load, N, of every row that gives none
    #[arg(long)]
    load_n: Option<f64>,
    /// The signal (WAV channel, CSV / NPY column, MAT variable) of every row that gives none
    #[arg(long)]
    signal: Option<String>,
    /// The table of every row without a `table` cell: a .tbl path or a table's name
    /// (NU1007: <TABLES>/NU1007.tbl)
    #[arg(long, value_name = "PATH|NAME")]
    table: Option<String>,
    /// Folder the table names are looked up in
    #[arg(long, value_name = "DIR", default_value = "tables")]
    tables: PathBuf,
    /// Write the results to FILE (.csv or .json)
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Samples per process() call
    #[arg(long, default_value_t = DEFAULT_BLOCK, value_parser = parse_block)]
    block: usize,
    /// Write a PNG of estimated against documented size (ok rows; naive v*T hollow) to FILE
    #[arg(long, value_name = "FILE.png", conflicts_with = "plot_dir")]
    plot: Option<PathBuf>,
    /// As --plot, into DIR/size_accuracy.png
    #[arg(long, value_name = "DIR")]
    plot_dir: Option<PathBuf>,
    /// Threads the rows run on (default: one per core); the results are the same whatever
    /// the count (rows in manifest order)
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    threads: Option<usize>,
    /// No per-row lines, no progress bar, no throughput line: only the summary (and what
    /// was written)
    #[arg(long, short)]
    quiet: bool,
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("expected LOW..HIGH, got {s:?}"))?;
    let num = |x: &str| {
        x.trim()
            .parse::<f64>()
            .map_err(|e| format!("{x:?} is not a number: {e}"))
    };
    let (lo, hi) = (num(a)?, num(b)?);
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi) {
        return Err(format!("need 0 <= LOW <= HIGH, got {lo}..{hi}"));
    }
    Ok((lo, hi))
}

fn parse_block(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1 sample".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("not a sample count: {e}")),
    }
}

fn parse_threads(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1 thread".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("not a thread count: {e}")),
    }
}

/// Exit code: `run` gave no size; `batch`: some row could not run.
const NO_SIZE_OR_ROW_FAILED: u8 = 1;
/// Exit code: a usage or input error (clap's own usage errors exit 2 as well).
const USAGE_OR_INPUT_ERROR: u8 = 2;

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("firmware-sim: error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(USAGE_OR_INPUT_ERROR)
        }
    }
}

fn positive(name: &str, v: Option<f64>) -> Result<Option<f64>> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => {
            anyhow::bail!("--{name} must be finite and positive, got {x}")
        }
        v => Ok(v),
    }
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Run(a) => cmd_run(a),
        Cmd::Batch(a) => cmd_batch(a),
    }
}

/// The exit code of a run: sized (status ok) or not.
fn run_exit(report: &RunReport) -> ExitCode {
    if report.status == RunStatus::Estimator(Status::Ok) && report.size_mm.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(NO_SIZE_OR_ROW_FAILED)
    }
}

/// The raw stream's layout, where the recording is `-`; its flags refused for a file.
fn live_layout(a: &RunArgs) -> Result<Option<(RawLayout, f64)>> {
    let live = a.recording.as_os_str() == "-";
    if !live {
        let given = [
            ("--format", a.format.is_some()),
            ("--channels", a.channels.is_some()),
            ("--channel", a.channel.is_some()),
            ("--scale", a.scale.is_some()),
            ("--every-s", a.every_s.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            anyhow::bail!("{flag} is for a raw stream (--recording -), not a file");
        }
        return Ok(None);
    }
    let format = a
        .format
        .context("--recording - (raw samples from stdin) needs --format s16le|s32le|f32le")?;
    anyhow::ensure!(
        a.fs_hz.is_some(),
        "--recording - (raw samples from stdin) needs --fs-hz"
    );
    anyhow::ensure!(
        a.plot.is_none(),
        "--plot needs a recording file (a stream is not kept)"
    );
    anyhow::ensure!(
        !std::io::stdin().is_terminal(),
        "--recording -: stdin is a terminal; pipe raw {} samples into it",
        RawFormat::from(format)
    );
    let layout = RawLayout {
        format: format.into(),
        channels: a.channels.unwrap_or(1),
        channel: a.channel.unwrap_or(0),
        scale: a.scale,
    };
    Ok(Some((layout, a.every_s.unwrap_or(1.0))))
}

fn cmd_run(a: RunArgs) -> Result<ExitCode> {
    let live = live_layout(&a)?;
    let speed_hz =
        positive("speed-hz", a.speed_hz)?.or(positive("speed-rpm", a.speed_rpm)?.map(|r| r / 60.0));
    let fs_hz = positive("fs-hz", a.fs_hz)?;
    if let Some(q) = a.load_n {
        anyhow::ensure!(
            q.is_finite() && q >= 0.0,
            "--load-n must be finite and >= 0, got {q}"
        );
    }
    let opts = RunOptions {
        signal: a.signal,
        fs_hz,
        fs_hz_override: a.fs_hz_override,
        speed_hz,
        load_n: a.load_n,
        load_range_n: a.load_range_n,
        refine_speed: if a.refine_speed {
            RefineSpeed::Yes
        } else {
            RefineSpeed::No
        },
        fault: a.fault.into(),
        block: a.block,
        clip_level: a.clip_level,
        keep_trace: a.plot.is_some(),
        conditions: a.conditions,
        trace_every_s: a.trace.is_some().then_some(a.trace_every_s),
        progress: true,
        ..RunOptions::new(a.table, a.recording.clone())
    };
    if let Some((layout, every_s)) = live {
        return cmd_live(&opts, layout, every_s, a.trace.as_deref());
    }
    let mut out = firmware_sim::run::run(&opts).context("run failed")?;
    if let Some(dir) = &a.plot {
        let files = firmware_sim::plots::write_all(dir, &out)
            .with_context(|| format!("writing plots to {}", dir.display()))?;
        out.report.plots = files.iter().map(|p| p.display().to_string()).collect();
    }
    if let (Some(path), Some(t)) = (&a.trace, &out.trace) {
        t.write_csv(path)
            .with_context(|| format!("writing the trace {}", path.display()))?;
        out.report.trace = Some(path.display().to_string());
    }
    if a.json {
        println!("{}", out.report.to_json());
    } else {
        print!("{}", out.report);
    }
    Ok(run_exit(&out.report))
}

/// `run --recording -`: the live stream from stdin, JSON lines on stdout.
fn cmd_live(
    opts: &RunOptions,
    layout: RawLayout,
    every_s: f64,
    trace: Option<&std::path::Path>,
) -> Result<ExitCode> {
    let opts = RunOptions {
        progress: false,
        ..opts.clone()
    };
    let table = firmware_sim::run::read_table(&opts.table).context("run failed")?;
    let end = firmware_sim::run::run_live(
        &opts,
        &table,
        std::io::stdin().lock(),
        layout,
        every_s,
        std::io::stdout().lock(),
    )
    .context("run failed")?;
    if let (Some(path), Some(t)) = (trace, &end.trace) {
        t.write_csv(path)
            .with_context(|| format!("writing the trace {}", path.display()))?;
    }
    Ok(run_exit(&end.report))
}

fn cmd_batch(a: BatchArgs) -> Result<ExitCode> {
    if let Some(q) = a.load_n {
        anyhow::ensure!(
            q.is_finite() && q >= 0.0,
            "--load-n must be finite and >= 0, got {q}"
        );
    }
    let defaults = firmware_sim::batch::RowDefaults {
        fs_hz: positive("fs-hz", a.fs_hz)?,
        speed_hz: positive("speed-hz", a.speed_hz)?
            .or(positive("speed-rpm", a.speed_rpm)?.map(|r| r / 60.0)),
        load_n: a.load_n,
        signal: a.signal,
    };
    let opts = firmware_sim::batch::BatchOptions {
        table: a.table,
        threads: a.threads,
        progress: !a.quiet,
        defaults,
        ..firmware_sim::batch::BatchOptions::new(a.tables, a.block)
    };
    let start = std::time::Instant::now();
    let quiet = a.quiet;
    let done = firmware_sim::batch::run_manifest(&a.manifest, &opts, |line| {
        if !quiet {
            println!("{line}");
        }
    })
    .context("batch failed")?;
    let elapsed_s = start.elapsed().as_secs_f64();
    let results = &done.results;
    println!("{}", results.summary());
    if !quiet {
        // On stderr: stdout stays the same whatever the thread count and the machine.
        let rows = results.rows.len();
        eprintln!(
            "firmware-sim: batch: {rows} row{}, {:.2} Msamples in {elapsed_s:.2} s on {} thread{}: \
             {:.1} rows/s, {:.2} Msamples/s",
            if rows == 1 { "" } else { "s" },
            done.samples as f64 / 1e6,
            done.threads,
            if done.threads == 1 { "" } else { "s" },
            rows as f64 / elapsed_s,
            done.samples as f64 / elapsed_s / 1e6
        );
    }
    if let Some(out) = &a.out {
        results
            .write(out)
            .with_context(|| format!("writing {}", out.display()))?;
        println!("results written to {}", out.display());
    }
    let plot = a.plot.or_else(|| {
        a.plot_dir
            .map(|d| d.join(firmware_sim::batch_plot::PLOT_FILE))
    });
    if let Some(p) = &plot {
        firmware_sim::batch_plot::plot_size_accuracy(p, results)
            .with_context(|| format!("writing {}", p.display()))?;
        println!("plot written to {}", p.display());
    }
    Ok(if results.failed() == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(NO_SIZE_OR_ROW_FAILED)
    })
}
