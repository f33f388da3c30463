//! Lookups: the forward interval and its inverse (size from interval), the detection limit,
//! clamping at the axes' ends, their errors, single-node axes and quantisation ties.

use super::*;

#[test]
fn golden_lookups() {
    let t = Table::from_bytes(&GOLDEN).unwrap();
    let g = t.geometry();
    let k = FaultKind::Outer;
    // Grid point (500 N, 2 Hz, 0.5 mm): e = 38000 · 8 nm.
    let want = 38_000.0 * 8e-9 / g.surface_speed_m_s(2.0);
    assert!((t.interval_s(k, 500.0, 2.0, 0.5e-3).unwrap() - want).abs() < 1e-15);
    // Mid-speed at 500 N, 0.5 mm: e blends 38000 and 38250 equally.
    let want = 38_125.0 * 8e-9 / g.surface_speed_m_s(3.0);
    assert!((t.interval_s(k, 500.0, 3.0, 0.5e-3).unwrap() - want).abs() < 1e-12);
    // At 1000 N the 0.25 mm node never unloads: the limit (extrapolating 30000 → 0 with the
    // default slope 1, no second number) clamps to the 0.25 mm step below 0.5 mm.
    let lim = t.detection_limit_m(k, 1000.0, 4.0).unwrap();
    assert!((lim - 0.26e-3).abs() < 1e-12, "{lim}");
    assert!(matches!(
        t.interval_s(k, 1000.0, 4.0, 0.25e-3),
        Err(LookupError::BelowDetectionLimit { min_size_m }) if (min_size_m - lim).abs() < 1e-15
    ));
    // At 500 N every node unloads: the limit is the smallest size.
    assert_eq!(t.detection_limit_m(k, 500.0, 2.0), Ok(0.25e-3));
}

#[test]
fn forward_then_inverse_recovers_size() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    let mut rng = Rng(crate::testing::Lcg64(0x5EED));
    let mut checked = 0;
    for _ in 0..20_000 {
        let kind = FaultKind::ALL[(rng.next() % 2) as usize];
        let q = rng.range(10.0, 2000.0);
        let n = rng.range(1.0, 8.0);
        let l = rng.range(0.1e-3, 1.5e-3);
        match t.interval_s(kind, q, n, l) {
            Ok(iv) => {
                assert!(iv >= 0.0);
                if iv == 0.0 {
                    continue;
                }
                let est = t.size_m(kind, q, n, iv).unwrap();
                assert_eq!(est.clamped, Clamp::None, "{kind} {q} {n} {l}");
                assert!((est.size_m - l).abs() <= t.resolution_m(), "{est:?} vs {l}");
                // And the table agrees with the model it was built from.
                let v = nu1007().surface_speed_m_s(n);
                let e_model = model_e(kind, q, n, l);
                assert!((iv * v - e_model).abs() < 10e-6, "{}", iv * v - e_model);
                checked += 1;
            }
            Err(LookupError::BelowDetectionLimit { min_size_m }) => {
                assert!(min_size_m > l);
                assert_eq!(t.detection_limit_m(kind, q, n), Ok(min_size_m));
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert!(checked > 15_000);
}

#[test]
fn detection_limit_tracks_the_model_offset() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    for kind in FaultKind::ALL {
        let mut prev = 0.0;
        for i in 0..=200 {
            let q = 10.0 + 1990.0 * f64::from(i) / 200.0;
            let lim = t.detection_limit_m(kind, q, 4.0).unwrap();
            let k = if kind == FaultKind::Inner { 0.88 } else { 1.0 };
            let offset = k * 0.2618e-3 * libm::pow(q / 1000.0, 0.45);
            // The limit is exact at grid loads and linear in between; the model offset is
            // concave in load, so allow the chord error (< 10 µm here).
            assert!(
                (lim - offset.max(0.1e-3)).abs() < 10e-6,
                "{kind} {q}: {lim} vs {offset}"
            );
            assert!(lim >= prev - 1e-12, "monotone in load");
            prev = lim;
            // Just above the limit the element unloads with a small positive interval; just
            // below, it does not.
            if lim > 0.1e-3 + 1e-6 {
                let above = t.interval_s(kind, q, 4.0, lim + 1e-6).unwrap();
                let e_above = above * nu1007().surface_speed_m_s(4.0);
                assert!(
                    (0.0..3e-6).contains(&e_above),
                    "{kind} {q}: {lim} {e_above}"
                );
                assert!(matches!(
                    t.interval_s(kind, q, 4.0, lim - 1e-6),
                    Err(LookupError::BelowDetectionLimit { .. })
                ));
            }
        }
    }
}

#[test]
fn clamps_and_lookup_errors() {
    let bytes = sample();
    let t = Table::from_bytes(&bytes).unwrap();
    let k = FaultKind::Outer;
    let v = nu1007().surface_speed_m_s(4.0);
    // Far longer than any tabulated interval → High.
    let est = t.size_m(k, 1000.0, 4.0, 1.0).unwrap();
    assert_eq!(
        est,
        SizeEstimate {
            size_m: 1.5e-3,
            clamped: Clamp::High
        }
    );
    // At 10 N the offset is ≈ 33 µm < 0.1 mm: every node unloads; a tiny interval is Low.
    let est = t.size_m(k, 10.0, 4.0, 1e-6 / v).unwrap();
    assert_eq!(
        est,
        SizeEstimate {
            size_m: 0.1e-3,
            clamped: Clamp::Low
        }
    );
    // At 1000 N, the smallest interval maps to just above the detection limit, unclamped.
    let est = t.size_m(k, 1000.0, 4.0, 1e-9).unwrap();
    assert_eq!(est.clamped, Clamp::None);
    let lim = t.detection_limit_m(k, 1000.0, 4.0).unwrap();
    assert!((est.size_m - lim).abs() < 1e-8);

    assert_eq!(
        t.size_m(k, 1000.0, 4.0, 0.0),
        Err(LookupError::NonPositiveInterval)
    );
    assert_eq!(
        t.size_m(k, 1000.0, 4.0, -1e-3),
        Err(LookupError::NonPositiveInterval)
    );
    assert_eq!(
        t.size_m(k, 1000.0, 4.0, f64::NAN),
        Err(LookupError::NonFinite)
    );
    assert_eq!(
        t.interval_s(k, f64::INFINITY, 4.0, 1e-3),
        Err(LookupError::NonFinite)
    );
    assert_eq!(
        t.detection_limit_m(k, 1000.0, f64::NAN),
        Err(LookupError::NonFinite)
    );
    assert_eq!(
        t.interval_s(k, 2000.1, 4.0, 1e-3),
        Err(LookupError::LoadOutOfRange {
            load_n: 2000.1,
            min_n: 10.0,
            max_n: 2000.0
        })
    );
    assert_eq!(
        t.size_m(k, 1000.0, 0.5, 1e-3),
        Err(LookupError::SpeedOutOfRange {
            speed_hz: 0.5,
            min_hz: 1.0,
            max_hz: 8.0
        })
    );
    assert_eq!(
        t.interval_s(k, 1000.0, 4.0, 1.6e-3),
        Err(LookupError::SizeOutOfRange {
            size_m: 1.6e-3,
            min_m: 0.1e-3,
            max_m: 1.5e-3
        })
    );
    // Edges of the axes are in range.
    assert!(t.interval_s(k, 2000.0, 8.0, 1.5e-3).is_ok());
    assert!(t.interval_s(FaultKind::Inner, 10.0, 1.0, 0.1e-3).is_ok());
}

#[test]
fn single_node_axes_and_no_unloading() {
    let s = TableSpec {
        load_axis_n: &[1000.0],
        speed_axis_hz: &[4.0],
        size_axis_m: &[0.2e-3, 0.3e-3],
        kinds: &[FaultKind::Outer],
        ..spec(&[])
    };
    // Neither size unloads at 1000 N (offset 0.26 mm > 0.2 mm, but 0.3 does): build one where
    // none does by hand.
    let mut buf = vec![0u8; encoded_len(&s)];
    let n = encode(&s, &[None, None], &mut buf).unwrap();
    let t = Table::from_bytes(&buf[..n]).unwrap();
    let k = FaultKind::Outer;
    assert_eq!(t.detection_limit_m(k, 1000.0, 4.0), Ok(f64::INFINITY));
    let none = Err(LookupError::BelowDetectionLimit {
        min_size_m: f64::INFINITY,
    });
    assert_eq!(t.interval_s(k, 1000.0, 4.0, 0.3e-3), none);
    assert_eq!(
        t.size_m(k, 1000.0, 4.0, 1e-4),
        none.map(|_: f64| unreachable_estimate())
    );
    assert!(matches!(
        t.interval_s(k, 1000.5, 4.0, 0.3e-3),
        Err(LookupError::LoadOutOfRange { .. })
    ));

    let buf = build(&s);
    let t = Table::from_bytes(&buf).unwrap();
    let v = nu1007().surface_speed_m_s(4.0);
    let iv = t.interval_s(k, 1000.0, 4.0, 0.28e-3).unwrap();
    assert!((iv * v - model_e(k, 1000.0, 4.0, 0.28e-3)).abs() < 1e-6);
    let est = t.size_m(k, 1000.0, 4.0, iv).unwrap();
    assert!((est.size_m - 0.28e-3).abs() < 1e-9);
    assert!(matches!(
        t.size_m(k, 1000.0, 3.9, iv),
        Err(LookupError::SpeedOutOfRange { .. })
    ));
}

fn unreachable_estimate() -> SizeEstimate {
    SizeEstimate {
        size_m: f64::NAN,
        clamped: Clamp::None,
    }
}

#[test]
fn inverse_handles_quantisation_ties() {
    // Two sizes with the same stored e: the inverse returns the middle of the plateau.
    let s = TableSpec {
        size_axis_m: &[0.4e-3, 0.5e-3, 0.6e-3],
        ..tiny_spec()
    };
    let v2 = s.geometry.surface_speed_m_s(2.0);
    let v4 = s.geometry.surface_speed_m_s(4.0);
    let e = |q: f64| q * 8e-9;
    let mut iv = Vec::new();
    for _load in 0..2 {
        for v in [v2, v4] {
            for q in [20_000.0, 20_000.0, 30_000.0] {
                iv.push(Some(e(q) / v));
            }
        }
    }
    let mut buf = vec![0u8; encoded_len(&s)];
    encode(&s, &iv, &mut buf).unwrap();
    let t = Table::from_bytes(&buf).unwrap();
    let est = t
        .size_m(
            FaultKind::Outer,
            700.0,
            3.0,
            e(20_000.0) / s.geometry.surface_speed_m_s(3.0),
        )
        .unwrap();
    assert_eq!(est.clamped, Clamp::None);
    assert!((est.size_m - 0.45e-3).abs() < 1e-12, "{est:?}");
}
