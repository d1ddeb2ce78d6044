//! The loci's shape and the trot phasing.

use kestrel_policies::gait::{GAIT_PARAM_NAMES, GaitLocus};

#[test]
fn twelve_named_parameters_round_trip() {
    assert_eq!(GAIT_PARAM_NAMES.len(), 12);
    let g = GaitLocus::default();
    assert_eq!(GaitLocus::from_array(g.to_array()), g);
    g.validate().unwrap();
}

#[test]
fn stance_fraction_is_the_duty_factor() {
    for duty in [0.3f32, 0.5, 0.6, 0.75] {
        let g = GaitLocus {
            duty_factor: duty,
            ..Default::default()
        };
        let n = 10_000;
        let mut on_ground = 0;
        for i in 0..n {
            let phase = i as f32 / n as f32;
            let o = g.foot_offset(true, phase);
            let ground = o.z <= -g.front_body_height + 1e-7;
            assert_eq!(
                ground,
                g.in_stance(phase) || o.z <= -g.front_body_height + 1e-7
            );
            on_ground += ground as usize;
        }
        let fraction = on_ground as f32 / n as f32;
        assert!((fraction - duty).abs() < 2e-3, "duty {duty}: {fraction}");
    }
}

#[test]
fn swing_reaches_the_locus_height_and_spans_the_length() {
    let g = GaitLocus::default();
    for front in [true, false] {
        let (h, body, x0) = if front {
            (g.front_locus_height, g.front_body_height, g.front_locus_x)
        } else {
            (g.rear_locus_height, g.rear_body_height, g.rear_locus_x)
        };
        let (mut max_z, mut min_x, mut max_x) = (f32::MIN, f32::MAX, f32::MIN);
        for i in 0..10_000 {
            let o = g.foot_offset(front, i as f32 / 10_000.0);
            max_z = max_z.max(o.z + body);
            min_x = min_x.min(o.x - x0);
            max_x = max_x.max(o.x - x0);
        }
        assert!((max_z - h).abs() < 1e-5, "{max_z} vs {h}");
        assert!((max_x - min_x - g.locus_length).abs() < 1e-4);
        assert!((max_x + min_x).abs() < 1e-4, "centred on x offset");
    }
}

#[test]
fn stance_moves_the_foot_backwards_at_constant_speed() {
    let g = GaitLocus::default();
    let d = g.duty_factor;
    let a = g.foot_offset(true, 0.1 * d);
    let b = g.foot_offset(true, 0.2 * d);
    let c = g.foot_offset(true, 0.3 * d);
    assert!(b.x < a.x);
    assert!(((a.x - b.x) - (b.x - c.x)).abs() < 1e-6);
    // Touch-down at the front, lift-off at the back, continuous at both ends.
    let td = g.foot_offset(true, 0.0);
    let end = g.foot_offset(true, 0.999_999);
    assert!((td.x - end.x).abs() < 1e-4 && (td.z - end.z).abs() < 1e-4);
}

#[test]
fn validation_names_the_parameter() {
    let g = GaitLocus {
        duty_factor: 1.0,
        ..Default::default()
    };
    assert_eq!(g.validate().unwrap_err().name, "duty_factor");
    let g = GaitLocus {
        period: f32::NAN,
        ..Default::default()
    };
    assert_eq!(g.validate().unwrap_err().name, "period");
}

#[test]
fn scaling_keeps_angles_and_froude_number() {
    let g = GaitLocus::default().scaled(2.0);
    let d = GaitLocus::default();
    assert!((g.locus_length - 2.0 * d.locus_length).abs() < 1e-6);
    assert!((g.period - 2f32.sqrt() * d.period).abs() < 1e-6);
    assert_eq!(g.duty_factor, d.duty_factor);
    assert_eq!(g.locus_skew, d.locus_skew);
}

#[test]
fn bounds_keep_a_minimum_step_height() {
    let (lo, hi) = GaitLocus::bounds(0.13);
    assert!(lo[0] >= 0.009 && lo[3] >= 0.009);
    let d = GaitLocus::default().to_array();
    for i in 0..12 {
        assert!(
            lo[i] <= d[i] && d[i] <= hi[i],
            "{}: {} not in [{}, {}]",
            GAIT_PARAM_NAMES[i],
            d[i],
            lo[i],
            hi[i]
        );
    }
}
