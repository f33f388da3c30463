//! The estimator under changing conditions (issue 21): model recordings of NU1007 (outer
//! 0.62 mm, 1200 N, 3 Hz, 20 kHz, 6 dB SNR) whose speed, load, gain and fault size change
//! over time, with knocks, dropouts, NaN and clipping laid over, streamed in 512-sample
//! blocks with a tachometer and a load signal, the estimate read every second and judged
//! against the truth of its moment (`spallgauge_tests::scenario`, docs/scenarios.md):
//! * no `ok` more than 5 % off the truth of its moment, none on evidence older than the
//!   freshness bound (32 BPFO periods);
//! * after every change, and after every event, an `ok` within 5 % again within 100 fault
//!   passages (4.8 s at 3 Hz).

use estimator_core::estimator::Config;
use estimator_core::table::Table;
use spallgauge_tests::real_stream::{fault_change_trace, judge_fault_change, stream_files};
use spallgauge_tests::scenario::{bearing, event_ends, judge, render, stream, Feed, Report};
use table_gen::schedule::Schedule;

/// Size tolerance of an `ok`, relative.
const TOLERANCE: f64 = 0.05;
/// Passages within which a change must be recovered from.
const PASSAGES: f64 = 100.0;
/// The freshness bound, BPFO periods (`Config::max_evidence_age_periods`' default).
const MAX_AGE_PERIODS: f64 = 32.0;

/// Render `toml` on NU1007 and stream it as `feed` says.
fn run(toml: &str, feed: &Feed) -> (Schedule, Vec<Report>, Vec<u8>) {
    let (b, bytes) = bearing("NU1007");
    let s = Schedule::from_toml(toml).unwrap();
    let r = render(&b, &s);
    let t0 = r.truth[0];
    let table = Table::from_bytes(&bytes).unwrap();
    let cfg = Config::new(s.fs_hz as f32, t0.speed_hz as f32, t0.load_n as f32);
    let reps = stream(table, cfg, &r, s.fs_hz, feed);
    (s, reps, bytes)
}

/// Run and judge; panics with every failure.
fn assert_followed(toml: &str, feed: &Feed) -> Vec<Report> {
    let (s, reps, bytes) = run(toml, feed);
    let table = Table::from_bytes(&bytes).unwrap();
    let v = judge(
        &reps,
        &table,
        s.fault,
        TOLERANCE,
        PASSAGES,
        MAX_AGE_PERIODS,
        &event_ends(&s),
    );
    let f = v.failures();
    assert!(f.is_empty(), "{} failures:\n{}", f.len(), f.join("\n"));
    assert!(v.first_ok_s.is_some(), "never ok");
    reps
}

/// A stretch of the reference operating point.
const HEAD: &str = r#"
fault = "outer"
fs_hz = 20000
snr_db = 6
"#;

fn stretch(duration_s: f64, size_mm: f64, load_n: f64, speed_hz: f64, gain: f64) -> String {
    format!(
        "[[stretch]]\nduration_s = {duration_s}\nsize_mm = {size_mm}\nload_n = {load_n}\n\
         speed_hz = {speed_hz}\ngain = {gain}\n"
    )
}

#[test]
fn a_knock_does_not_stop_the_sizing() {
    let toml = format!(
        "{HEAD}{}[[event]]\nkind = \"knock\"\nat_s = 10\nduration_s = 0.001\npeak = 200\n\
         [[event]]\nkind = \"knock\"\nat_s = 30\nduration_s = 0.01\npeak = 1000\n",
        stretch(50.0, 0.62, 1200.0, 3.0, 1.0)
    );
    assert_followed(&toml, &Feed::default());
}

#[test]
fn gain_steps_from_a_hundredth_to_a_hundredfold_are_followed() {
    let mut toml = HEAD.to_string();
    for g in [1.0, 0.05, 1.0, 100.0, 1.0, 0.01, 1.0] {
        toml += &stretch(20.0, 0.62, 1200.0, 3.0, g);
    }
    assert_followed(&toml, &Feed::default());
}

#[test]
fn load_steps_and_ramps_are_followed() {
    let toml = format!(
        "{HEAD}{}{}{}steps = 8\nto_load_n = 1500\n{}",
        stretch(30.0, 0.62, 1200.0, 3.0, 1.0),
        stretch(30.0, 0.62, 300.0, 3.0, 1.0),
        stretch(40.0, 0.62, 300.0, 3.0, 1.0),
        stretch(30.0, 0.62, 1500.0, 3.0, 1.0),
    );
    assert_followed(&toml, &Feed::default());
}

/// A tachometer read every 0.25 s with ±0.5 % jitter.
fn jittering_tachometer() -> Feed {
    Feed {
        tacho_every_s: Some(0.25),
        tacho_jitter: 0.005,
        ..Feed::default()
    }
}

#[test]
fn speed_steps_and_ramps_are_followed_with_a_tachometer() {
    let toml = format!(
        "{HEAD}{}{}steps = 8\nto_speed_hz = 4\n{}{}",
        stretch(30.0, 0.62, 1200.0, 3.0, 1.0),
        stretch(40.0, 0.62, 1200.0, 3.0, 1.0),
        stretch(30.0, 0.62, 1200.0, 4.0, 1.0),
        stretch(30.0, 0.62, 1200.0, 2.5, 1.0),
    );
    assert_followed(&toml, &jittering_tachometer());
}

#[test]
fn dropouts_nan_and_clipping_are_recovered_from() {
    let toml = format!(
        "{HEAD}{}\
         [[event]]\nkind = \"dropout\"\nat_s = 10\nduration_s = 5\n\
         [[event]]\nkind = \"nan\"\nat_s = 30\nduration_s = 5\n\
         [[event]]\nkind = \"nan\"\nat_s = 50\nduration_s = 0.05\n\
         [[event]]\nkind = \"nan\"\nat_s = 52\nduration_s = 0.05\n\
         [[event]]\nkind = \"clip\"\nat_s = 70\nduration_s = 10\nlevel = 0.3\n",
        stretch(100.0, 0.62, 1200.0, 3.0, 1.0)
    );
    assert_followed(&toml, &Feed::default());
}

/// A tachometer updating every 0.1–1 s with ±0.5 % jitter reaches `ok` as fast (within 20 %)
/// as a speed told once, and stays `ok`.
#[test]
fn tachometer_jitter_reaches_ok_as_fast_as_a_constant_speed() {
    let toml = format!("{HEAD}{}", stretch(40.0, 0.62, 1200.0, 3.0, 1.0));
    let fine = Feed {
        report_every_s: 0.05,
        ..Feed::default()
    };
    let first = |feed: &Feed| {
        let reps = assert_followed(&toml, feed);
        let t0 = reps
            .iter()
            .find(|r| r.ok_error().is_some_and(|e| e.abs() <= TOLERANCE))
            .map(|r| r.t_s)
            .unwrap();
        let after: Vec<_> = reps.iter().filter(|r| r.t_s >= t0).collect();
        let ok = after.iter().filter(|r| r.ok_error().is_some()).count();
        (t0, ok as f64 / after.len() as f64)
    };
    let (constant, _) = first(&fine);
    for every in [0.1, 0.25, 1.0] {
        let (t, kept) = first(&Feed {
            tacho_every_s: Some(every),
            tacho_jitter: 0.005,
            ..fine
        });
        assert!(
            t <= 1.2 * constant,
            "tachometer every {every} s: first ok at {t:.2} s, constant speed {constant:.2} s"
        );
        assert!(
            kept >= 0.99,
            "tachometer every {every} s: ok {kept:.3} of the time after"
        );
    }
}

/// The soak: a spall growing linearly 0.5 → 1.0 mm over a simulated hour, with the load,
/// the speed and the gain changing every few minutes; followed with a lag under a minute.
#[test]
fn soak_an_hour_of_growth_under_changing_conditions() {
    let mut toml = HEAD.to_string();
    // 24 stretches of 150 s; the size grows by the same step each, inside each stretch in
    // 3 steps (0.5 → 1.0 mm over 3600 s).
    let conditions = [
        (1200.0, 3.0, 1.0),
        (800.0, 3.0, 1.0),
        (800.0, 3.5, 0.5),
        (1200.0, 3.5, 2.0),
    ];
    let n = 24;
    for k in 0..n {
        let (a, b) = (
            0.5 + 0.5 * k as f64 / n as f64,
            0.5 + 0.5 * (k + 1) as f64 / n as f64,
        );
        let (load, speed, gain) = conditions[k % conditions.len()];
        toml += &stretch(150.0, a, load, speed, gain);
        toml += &format!("to_size_mm = {b}\nsteps = 3\n");
    }
    toml += "[[event]]\nkind = \"knock\"\nat_s = 1000\nduration_s = 0.002\npeak = 300\n";
    toml += "[[event]]\nkind = \"nan\"\nat_s = 2000\nduration_s = 3\n";
    let feed = Feed {
        tacho_every_s: Some(0.5),
        tacho_jitter: 0.005,
        ..Feed::default()
    };
    let reps = assert_followed(&toml, &feed);
    // Lag: after each size step, an ok within 5 % within 60 s.
    let mut t = 0.0;
    while t < 3600.0 {
        let back = reps
            .iter()
            .filter(|r| r.t_s > t && r.t_s <= t + 60.0)
            .any(|r| r.ok_error().is_some_and(|e| e.abs() <= TOLERANCE));
        assert!(back, "no ok within 5 % in the minute after {t} s");
        t += 50.0;
    }
}

/// Scale invariance: the same stream scaled by 10⁻⁶…10⁹ (the model's peak is 4.7 m/s²: a
/// float ADC reading in g, or 24-bit counts left-aligned in an `i32`, 2·10⁹) gives the same
/// status and size, with the band learnt. Above about 10¹⁰ the band bank's fourth powers
/// overflow `f32` and no band is learnt (`measuring`): the limit is said in docs/design.md.
#[test]
fn the_same_signal_scaled_from_1e_minus_6_to_1e9_gives_the_same_estimate() {
    let at = |gain: f64| {
        let toml = format!("{HEAD}{}", stretch(12.0, 0.62, 1200.0, 3.0, gain));
        let (_, reps, _) = run(&toml, &Feed::default());
        reps.last().map(|r| r.est).unwrap()
    };
    let one = at(1.0);
    assert_eq!(one.status, estimator_core::estimator::Status::Ok, "{one:?}");
    for gain in [1e-6, 1e-3, 1e3, 1e6, 1e9] {
        let e = at(gain);
        assert_eq!(e.status, one.status, "gain {gain}: {e:?}");
        assert_eq!(e.band_hz, one.band_hz, "gain {gain}");
        let (a, b) = (e.size_m.unwrap(), one.size_m.unwrap());
        assert!((a / b - 1.0).abs() < 1e-4, "gain {gain}: {a} against {b}");
    }
}

/// At 48 kHz the capture of 1024 samples holds NU1007's longest interval at 3 Hz, not at
/// 1.05 Hz (just above the table's lowest speed, which the tachometer's jitter would cross): a slow-down with a tachometer (±0.5 % jitter) takes the estimator from the
/// full-rate capture to a long one (cells of several samples) and back, and every estimate
/// is judged against the truth of its moment, through the ramps where the cell changes.
#[test]
fn a_slow_down_into_a_long_capture_and_back_is_followed() {
    let head = HEAD.replace("fs_hz = 20000", "fs_hz = 48000");
    let toml = format!(
        "{head}{}{}steps = 6\nto_speed_hz = 1.05\n{}{}steps = 4\nto_speed_hz = 3\n{}",
        stretch(20.0, 0.62, 1200.0, 3.0, 1.0),
        stretch(24.0, 0.62, 1200.0, 3.0, 1.0),
        stretch(30.0, 0.62, 1200.0, 1.05, 1.0),
        stretch(16.0, 0.62, 1200.0, 1.05, 1.0),
        stretch(20.0, 0.62, 1200.0, 3.0, 1.0),
    );
    let reps = assert_followed(&toml, &jittering_tachometer());
    // The cells in use at `speed_hz`, a second after the speed got there (the tachometer
    // reads every 0.25 s).
    let cells = |speed_hz: f64| {
        let mut c: Vec<u32> = reps
            .windows(2)
            .filter(|w| w[0].truth.speed_hz == speed_hz && w[1].truth.speed_hz == speed_hz)
            .map(|w| w[1].est.capture_cell_samples)
            .collect();
        c.sort_unstable();
        c.dedup();
        c
    };
    // Full rate at 3 Hz (before and after), one cell size through the slow stretches (the
    // tachometer's jitter does not switch it).
    assert_eq!(cells(3.0), [1], "{:?}", cells(3.0));
    let slow = cells(1.05);
    assert!(slow.len() == 1 && slow[0] > 1, "{slow:?}");
    let ok_slow = reps
        .iter()
        .filter(|r| r.truth.speed_hz == 1.05 && r.ok_error().is_some())
        .count();
    assert!(ok_slow >= 30, "{ok_slow} ok estimates at 1.05 Hz");
}

/// Issue 34, the bug: a tachometer read ten times a second with ±0.5 % jitter (NU1007,
/// outer 0.7 mm, 800 N, 4 Hz, 6 dB, 60 s). Two readings of the same speed differ by up to
/// 1 %, which moves the envelope spectrum's third BPFI harmonic by up to 1.3 bins: beyond
/// `RETUNE_CLEAR_BINS`, the retune at the block's end cleared the kind's evidence, and the
/// estimate fell back to `measuring` for a block (1 s) two or three times a minute (the
/// more often, the more readings a block sees). The estimate must reach `ok` within 5 % in
/// 20 s and hold it in every later per-second report, whatever the jitter's draws.
#[test]
fn tachometer_jitter_ten_times_a_second_does_not_clear_the_fault_kind() {
    let (b, bytes) = bearing("NU1007");
    let toml = format!("{HEAD}{}", stretch(60.0, 0.7, 800.0, 4.0, 1.0));
    let s = Schedule::from_toml(&toml).unwrap();
    let r = render(&b, &s);
    let table = Table::from_bytes(&bytes).unwrap();
    for seed in 1..=3 {
        let feed = Feed {
            tacho_every_s: Some(0.1),
            tacho_jitter: 0.005,
            seed,
            ..Feed::default()
        };
        let reps = stream(table, Config::new(20_000.0, 4.0, 800.0), &r, s.fs_hz, &feed);
        let good = |r: &Report| r.ok_error().is_some_and(|e| e.abs() <= TOLERANCE);
        let trace: String = reps
            .iter()
            .map(|r| if good(r) { 'o' } else { '.' })
            .collect();
        let first = reps.iter().position(good);
        assert!(
            first.is_some_and(|i| reps[i].t_s <= 20.0),
            "seed {seed}: no ok within 5 % in 20 s: {trace}"
        );
        let lost: Vec<String> = reps[first.unwrap_or(0)..]
            .iter()
            .filter(|r| !good(r))
            .map(|r| {
                format!(
                    "{:.0} s {} {:?}",
                    r.t_s,
                    r.est.status.as_str(),
                    r.est.evidence
                )
            })
            .collect();
        assert!(lost.is_empty(), "seed {seed}: {trace}\n{}", lost.join("\n"));
    }
}

/// Issue 34, the bug: a real fault change kept the old size. The HIT-SM outer faults at
/// 900 rpm, 3.28 mm, 2.05 mm, 3.28 mm, 2.05 mm (5.12 s each), streamed as one signal through
/// one estimator: the template (a horizon of 256 captures) went on showing the old entry,
/// the captures found none near it, and the estimate went `stale`, then `ok` at the old
/// 3.28 mm in the 2.05 mm segment, and the last segment ended `ambiguous` (the template
/// holding both entries). After each change the estimate must be `ok` within 15 % of the
/// new size within 100 fault passages (1.9 s), never `ok` nearer the old size after that,
/// and end `ok` at the 2.05 mm reading (within 5 % of that recording's own).
#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings or $SPALLGAUGE_RECORDINGS (see tests/build.rs)"
)]
fn a_fault_change_on_a_real_rig_restarts_the_template_instead_of_keeping_the_old_size() {
    let (segments, trace, bpfo_hz) =
        fault_change_trace().expect("this test needs the shared recordings (../shared/recordings)");
    let last = segments.last().map(|s| s.file).unwrap();
    let alone = stream_files(&[last])
        .and_then(|(_, t, _)| t.last().and_then(|p| p.ok_mm()))
        .unwrap_or_else(|| panic!("{last} alone is not ok"));
    let f = judge_fault_change(&segments, &trace, bpfo_hz, alone);
    let lines: Vec<String> = trace.iter().map(|p| p.line(&segments)).collect();
    assert!(
        f.is_empty(),
        "{}\n{} failures:\n{}",
        lines.join("\n"),
        f.len(),
        f.join("\n")
    );
}
