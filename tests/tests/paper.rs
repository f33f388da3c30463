//! Reproduction of the paper's figures with the default NU1007 parameters (docs/model.md §9).
//! These are acceptance figures, not tuning targets: no parameter is adjusted per test.

use estimator_core::table::FaultKind;
use table_gen::model::{
    quasistatic, Excitation, FaultPath, FaultSpec, Integrator, Model, Scenario,
};
use table_gen::signal;

use crate::fixtures::nu1007;

fn scenario(
    kind: FaultKind,
    size_mm: f64,
    load_n: f64,
    speed_hz: f64,
    excitation: Excitation,
) -> Scenario {
    Scenario {
        fault: Some(FaultSpec {
            kind,
            size_m: size_mm * 1e-3,
            excitation,
        }),
        load_n,
        speed_hz,
        impact: false,
        dt_s: 1e-5,
        integrator: Integrator::default(),
    }
}

fn interval(model: &Model, sc: &Scenario) -> f64 {
    model
        .passage(sc, false)
        .unwrap()
        .events
        .interval_s()
        .unwrap()
}

fn within(value: f64, target: f64, rel: f64) -> bool {
    (value / target - 1.0).abs() <= rel
}

/// The regression guard at the model's own figure (README, "What it reproduces"): `value`
/// rounds to `figure` at the precision it is stated with, `half_unit` (half its last digit).
/// The model is deterministic (no noise, no seed), so rounding is the only margin: a change
/// that moves a figure past it makes the README's table out of date.
fn assert_model_figure(what: &str, value: f64, figure: f64, half_unit: f64) {
    eprintln!("{what}: {value} (README {figure})");
    assert!(
        (value - figure).abs() <= half_unit * (1.0 + 1e-9),
        "{what}: the model gives {value}, the README states {figure} (± {half_unit})"
    );
}

#[test]
fn fault_frequencies_at_4_hz() {
    let f = nu1007().geometry.frequencies(4.0);
    assert!(within(f.bpfo_hz, 27.71, 5e-4), "BPFO {}", f.bpfo_hz);
    assert!(within(f.bpfi_hz, 36.29, 5e-4), "BPFI {}", f.bpfi_hz);
}

#[test]
fn dominant_response_is_the_2800_hz_housing_mode() {
    let b = nu1007();
    let model = Model::new(&b);
    let sc = scenario(FaultKind::Outer, 0.48, 1000.0, 4.0, Excitation::Paper);
    let (lead, _, _) = model.window(&sc);
    let out = model.simulate(&sc, lead, 1.0, true).unwrap();
    let tr = out.trace.unwrap();
    let x = signal::resample(&tr.seat_accel_y_m_s2, tr.dt_s, 20_000.0);
    let f = signal::dominant_frequency_hz(&x, 20_000.0, 200.0).unwrap();
    // The paper reads ≈ 2800 Hz off a spectrum plot.
    assert!((2700.0..=2900.0).contains(&f), "dominant {f} Hz");
    assert_model_figure("dominant response, Hz", f, 2799.0, 0.5);
    assert_eq!(
        out.passages.len(),
        28,
        "27.7 Hz BPFO gives 27 or 28 passages in 1 s"
    );
}

#[test]
fn outer_interval_against_load_figure_14d() {
    let model = Model::new(&nu1007());
    // The paper's figures are read off its plot (figure 14d): 8 % against them; the model's
    // own (1.50 / 0.73 / 0.41 ms) to the 0.01 ms the README states them with.
    for (q, paper_ms, model_ms) in [
        (10.0, 1.42, 1.50),
        (1000.0, 0.70, 0.73),
        (2000.0, 0.40, 0.41),
    ] {
        let t = interval(
            &model,
            &scenario(FaultKind::Outer, 0.48, q, 4.0, Excitation::Paper),
        );
        assert!(
            within(t * 1e3, paper_ms, 0.08),
            "{q} N: {} ms vs paper {paper_ms}",
            t * 1e3
        );
        assert_model_figure(
            &format!("outer 0.48 mm, {q} N, ms"),
            t * 1e3,
            model_ms,
            0.005,
        );
    }
}

#[test]
fn inner_interval_at_1000_n() {
    let model = Model::new(&nu1007());
    let t = interval(
        &model,
        &scenario(FaultKind::Inner, 0.50, 1000.0, 4.0, Excitation::Paper),
    );
    assert!(within(t * 1e3, 0.91, 0.08), "{} ms", t * 1e3);
    assert_model_figure("inner 0.50 mm, 1000 N, ms", t * 1e3, 0.91, 0.005);
}

#[test]
fn step_baseline_is_load_independent() {
    let b = nu1007();
    let model = Model::new(&b);
    let a = FaultPath::new(
        &b.geometry,
        FaultKind::Outer,
        0.48e-3,
        b.fault_depth_m,
        Excitation::Paper,
    )
    .max_drop_m();
    let step = Excitation::Step { amplitude_m: a };
    let t10 = interval(&model, &scenario(FaultKind::Outer, 0.48, 10.0, 4.0, step));
    let t2000 = interval(&model, &scenario(FaultKind::Outer, 0.48, 2000.0, 4.0, step));
    for t in [t10, t2000] {
        assert!((1.56e-3..=1.62e-3).contains(&t), "step interval {t}");
    }
    assert!((t10 / t2000 - 1.0).abs() < 0.02);
    assert_model_figure("step baseline, 10 N, ms", t10 * 1e3, 1.604, 0.0005);
    assert_model_figure("step baseline, 2000 N, ms", t2000 * 1e3, 1.604, 0.0005);
}

#[test]
fn half_sine_baseline_with_12_um_amplitude() {
    // docs/model.md §8: A = 12 µm reproduces the paper's 1.41 ms (88 % error) at 1000 N.
    let model = Model::new(&nu1007());
    let hs = Excitation::HalfSine { amplitude_m: 12e-6 };
    let t = interval(&model, &scenario(FaultKind::Outer, 0.48, 1000.0, 4.0, hs));
    assert!(within(t * 1e3, 1.41, 0.08), "{} ms", t * 1e3);
    assert_model_figure("half-sine baseline, 1000 N, ms", t * 1e3, 1.40, 0.005);
}

#[test]
fn interval_times_speed_is_constant_at_low_speed() {
    let model = Model::new(&nu1007());
    let g: Vec<f64> = [1.0, 2.0, 4.0]
        .iter()
        .map(|&n| {
            n * interval(
                &model,
                &scenario(FaultKind::Outer, 0.48, 1000.0, n, Excitation::Paper),
            )
        })
        .collect();
    for v in &g {
        assert!(within(*v, g[0], 0.02), "T·n = {g:?}");
    }
}

#[test]
fn interval_is_linear_in_size_with_slope_one_over_v() {
    let b = nu1007();
    let model = Model::new(&b);
    let v = b.geometry.surface_speed_m_s(4.0);
    let offsets: Vec<f64> = [0.3, 0.4, 0.48, 0.6, 0.8, 1.1]
        .iter()
        .map(|&l| {
            let t = interval(
                &model,
                &scenario(FaultKind::Outer, l, 1000.0, 4.0, Excitation::Paper),
            );
            l * 1e-3 - v * t
        })
        .collect();
    let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
    assert!(within(mean, 0.2618e-3, 0.03), "offset {mean}");
    assert_model_figure("L − v·T, mm", mean * 1e3, 0.261, 0.0005);
    for o in &offsets {
        assert!(within(*o, mean, 0.01), "L − vT = {offsets:?}");
    }
}

#[test]
fn quasi_static_closed_form_agrees_with_dynamics() {
    let b = nu1007();
    let model = Model::new(&b);
    for (kind, size) in [
        (FaultKind::Outer, 0.48),
        (FaultKind::Inner, 0.50),
        (FaultKind::Outer, 0.9),
    ] {
        for q in [10.0, 500.0, 1000.0, 2000.0] {
            let dynamic = interval(&model, &scenario(kind, size, q, 4.0, Excitation::Paper));
            let closed = quasistatic::interval_s(&b, kind, size * 1e-3, q, 4.0).unwrap();
            assert!(
                within(dynamic, closed, 0.02),
                "{kind} {size} mm {q} N: {dynamic} vs {closed}"
            );
        }
    }
}

#[test]
fn small_fault_under_heavy_load_never_unloads() {
    let model = Model::new(&nu1007());
    let out = model
        .passage(
            &scenario(FaultKind::Outer, 0.2, 2000.0, 4.0, Excitation::Paper),
            false,
        )
        .unwrap();
    assert!(out.events.enter.is_some() && out.events.leave.is_some());
    assert_eq!(out.events.lose, None);
    assert_eq!(out.events.interval_s(), None);
}

#[test]
fn back_edge_impact_adds_a_mid_pulse_at_light_load() {
    // docs/model.md §9 row 13: at 10 N / 1 Hz the impact is visible between the two impulses.
    let model = Model::new(&nu1007());
    let peak_between = |impact: bool| {
        let mut sc = scenario(FaultKind::Outer, 0.48, 10.0, 1.0, Excitation::Paper);
        sc.impact = impact;
        let out = model.passage(&sc, true).unwrap();
        let tr = out.trace.unwrap();
        let (lose, regain) = (out.events.lose.unwrap(), out.events.regain.unwrap());
        let mid = 0.5 * (lose + regain);
        tr.t_s
            .iter()
            .zip(&tr.seat_accel_y_m_s2)
            .filter(|(t, _)| (**t - mid).abs() < 0.25 * (regain - lose))
            .map(|(_, a)| a.abs())
            .fold(0.0, f64::max)
    };
    let (without, with) = (peak_between(false), peak_between(true));
    assert!(
        with > 2.0 * without,
        "mid-pulse peak {with} vs {without} m/s²"
    );
}
