//! The animation: its frames, its bytes, its refusals; and the figures
//! drawn from a synthetic run.

use hmauv_model::Dof;
use hmauv_plot::{
    ActuatorFigure, Animation, DofFigure, ErrorWindow, MAX_FRAMES, render, render_gif,
};
use image::AnimationDecoder;

use crate::common::{Row, hm_auv, row};

/// Ten seconds at 10 Hz, rolling once around, thrusters at changing
/// thrust and tilt.
fn roll_log() -> Vec<Row> {
    (0..=100)
        .map(|k| {
            let t = 0.1 * k as f64;
            let f = 20.0 * (0.3 * t).sin();
            row(t, 0.6 * t, &[f, -f, 0.5 * f], &[0.2 * t, -0.1 * t, 0.0])
        })
        .collect()
}

fn animation<'a>(log: &'a [Row], layout: &'a hmauv_alloc::Layout, step: f64) -> Animation<'a, Row> {
    Animation {
        log,
        layout,
        title: "test",
        span_s: (0.0, 10.0),
        frame_step_s: step,
        frame_delay_ms: 100,
        size_px: (160, 160),
    }
}

/// One frame per step over the span (0, 2.5, 5, 7.5, 10 s: 5), of the
/// asked size, and the same bytes twice. A frame count off by one (the
/// span's end left out) or a nondeterministic encoder fails it.
#[test]
fn val_gif_has_one_frame_per_step_and_is_deterministic() {
    let (log, layout) = (roll_log(), hm_auv());
    let a = animation(&log, &layout, 2.5);
    let bytes = render_gif(&a).unwrap();
    assert_eq!(bytes, render_gif(&a).unwrap());
    let dec = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&bytes)).unwrap();
    let frames = dec.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 5);
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), (160, 160));
        assert_eq!(f.delay().numer_denom_ms(), (100, 1));
    }
    // Frames differ (the vehicle rolls): a frame drawn from a fixed
    // sample would repeat.
    assert_ne!(frames[0].buffer().as_raw(), frames[2].buffer().as_raw());
}

/// A run that stops inside the span ends the animation at its last
/// sample instead of repeating it.
#[test]
fn val_gif_stops_where_the_run_stops() {
    let (log, layout) = (roll_log(), hm_auv());
    let short = &log[..51]; // to t = 5 s
    let bytes = render_gif(&animation(short, &layout, 2.5)).unwrap();
    let dec = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&bytes)).unwrap();
    assert_eq!(dec.into_frames().collect_frames().unwrap().len(), 3);
}

/// A step that is not positive, a span out of order or more than
/// MAX_FRAMES frames are refused with a message, before any drawing.
#[test]
fn val_gif_refuses_bad_steps() {
    let (log, layout) = (roll_log(), hm_auv());
    for step in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = render_gif(&animation(&log, &layout, step))
            .unwrap_err()
            .to_string();
        assert!(err.contains("frame step"), "{step}: {err}");
    }
    let tiny = 10.0 / (MAX_FRAMES as f64 + 5.0);
    let err = render_gif(&animation(&log, &layout, tiny))
        .unwrap_err()
        .to_string();
    assert!(err.contains("frames asked for"), "{err}");
    let mut a = animation(&log, &layout, 1.0);
    a.span_s = (5.0, 1.0);
    assert!(render_gif(&a).is_err());
}

/// The figures draw from any `Sample` log with a claim window and the
/// actuators' limits, and give a PNG and an SVG.
#[test]
fn val_figures_render_from_a_synthetic_run() {
    let (log, layout) = (roll_log(), hm_auv());
    let (png, svg) = render(&DofFigure {
        log: &log,
        dofs: Dof::ROTATIONAL,
        title: "rotation",
        window: Some(ErrorWindow {
            start_s: 2.0,
            bands: [Some(3.0), None, Some(1.0)],
            band_label: "bound".into(),
        }),
    })
    .unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    assert!(String::from_utf8(svg).unwrap().contains("transient"));
    let (_, svg) = render(&ActuatorFigure {
        log: &log,
        layout: &layout,
        title: "actuators",
    })
    .unwrap();
    let svg = String::from_utf8(svg).unwrap();
    assert!(svg.contains("servo rate limit") && svg.contains("thrust limits"));
}

/// The held-allocation marker is drawn over the held steps only, at the
/// height asked, and the actuator figure shows it exactly when a step held:
/// a marker drawn for every step, at none, or in a run that never held
/// fails here.
#[test]
fn val_held_marker_spans_the_held_steps_only() {
    let layout = hm_auv();
    let mut log = roll_log();
    assert!(hmauv_plot::held_marker(&log, -1.0).is_none());
    let (_, svg) = render(&ActuatorFigure {
        log: &log,
        layout: &layout,
        title: "actuators",
    })
    .unwrap();
    assert!(
        !String::from_utf8(svg)
            .unwrap()
            .contains("last command held")
    );
    for r in &mut log[3..6] {
        r.held = true;
    }
    let line = hmauv_plot::held_marker(&log, -1.0).expect("three steps held");
    let drawn: Vec<usize> = line
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.1.is_finite())
        .map(|(i, _)| i)
        .collect();
    assert_eq!(drawn, vec![3, 4, 5]);
    assert!(
        line.points
            .iter()
            .filter(|p| p.1.is_finite())
            .all(|p| p.1.to_bits() == (-1.0_f64).to_bits())
    );
    let (_, svg) = render(&ActuatorFigure {
        log: &log,
        layout: &layout,
        title: "actuators",
    })
    .unwrap();
    assert!(
        String::from_utf8(svg)
            .unwrap()
            .contains("last command held")
    );
}
