//! The single-failure analysis of a vehicle's thrusters (`hmauv vehicle
//! faults FILE`, and the report's fault section): for each thruster lost,
//! and each servo stuck at its zero angle, what B can still produce — its
//! rank, the wrench directions lost ([`hmauv_alloc::Actuation`]) and the
//! remaining authority along each body axis ([`axis_authority`]).
//!
//! A lost thruster keeps its column of B and gets thrust limits 0 and 0
//! ([`Layout::with_thrust_limits`]; [`Layout::working_actuation`] and the
//! allocators leave it out). A servo stuck at α = 0 makes its tilting
//! thruster a fixed one pushing along ê_a (the force direction at α = 0),
//! with the same position and limits.

use hmauv_alloc::{FixedSpec, Layout, Mount, Surfaces, Thruster};
use serde::Serialize;

use crate::sim::authority::axis_authority;

/// What fails in one row of the analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailedPart {
    /// The thruster pushes nothing.
    Thruster,
    /// Its servo is stuck at α = 0.
    Servo,
}

/// One single failure and what remains.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingleFailure {
    /// The thruster's name.
    pub thruster: String,
    /// What of it fails.
    pub part: FailedPart,
    /// rank B of what remains.
    pub rank: usize,
    /// The wrench directions (X Y Z K M N) lost.
    pub lost_directions: Vec<[f64; 6]>,
    /// The authority along each body axis, N (X Y Z) and N·m (K M N), of
    /// what remains ([`axis_authority`]); `None` for an axis it cannot
    /// produce in full (a lost direction has a component along it).
    pub authority: [Option<f64>; 6],
}

/// The authority along each body axis of `layout` with `lost` directions:
/// `None` where an axis has a component along a lost direction (above
/// 1e-9: the canonical basis rounds below 1e-12).
fn authority_of(layout: &Layout, lost: &[[f64; 6]]) -> [Option<f64>; 6] {
    let a = axis_authority(layout);
    std::array::from_fn(|i| lost.iter().all(|d| d[i].abs() <= 1e-9).then_some(a[i]))
}

/// The row of `layout` as it is (nothing failed), for comparison.
pub fn intact(layout: &Layout) -> SingleFailure {
    let act = layout.working_actuation();
    SingleFailure {
        thruster: String::new(),
        part: FailedPart::Thruster,
        rank: act.rank(),
        lost_directions: act.unreachable().to_vec(),
        authority: authority_of(layout, act.unreachable()),
    }
}

/// Every single failure of `layout` (module docs): each thruster lost, in
/// layout order, each tilting thruster's servo stuck after its thruster.
pub fn single_failures(layout: &Layout) -> Vec<SingleFailure> {
    let mut rows = Vec::new();
    for (i, t) in layout.thrusters().iter().enumerate() {
        let lost = layout
            .with_thrust_limits(i, 0.0, 0.0)
            .expect("zero limits are valid");
        let act = lost.working_actuation();
        rows.push(SingleFailure {
            thruster: t.name().to_owned(),
            part: FailedPart::Thruster,
            rank: act.rank(),
            lost_directions: act.unreachable().to_vec(),
            authority: authority_of(&lost, act.unreachable()),
        });
        if let Some(stuck) = servo_stuck(layout, i) {
            let act = stuck.working_actuation();
            rows.push(SingleFailure {
                thruster: t.name().to_owned(),
                part: FailedPart::Servo,
                rank: act.rank(),
                lost_directions: act.unreachable().to_vec(),
                authority: authority_of(&stuck, act.unreachable()),
            });
        }
    }
    rows
}

/// `layout` with tilting thruster `i` fixed along its ê_a (`None` for a
/// fixed thruster).
fn servo_stuck(layout: &Layout, i: usize) -> Option<Layout> {
    let t = &layout.thrusters()[i];
    let Mount::Tilting { e_a, .. } = t.mount() else {
        return None;
    };
    let spec = FixedSpec {
        position_m: t.position_m(),
        direction: e_a.xyz.into(),
        limits: *t.limits(),
    };
    let mut thrusters = layout.thrusters().to_vec();
    thrusters[i] = Thruster::fixed(t.name(), &spec, "<single failure>", "thruster")
        .expect("a thruster's own values");
    Layout::new(thrusters, "<single failure>").ok()
}

/// A direction as text: its axis when it is one (`Y`), else its
/// components rounded to two decimals (`[0, 0, 0.1, 0, 0.99, 0]`).
fn direction_text(d: &[f64; 6]) -> String {
    const NAMES: [&str; 6] = ["X", "Y", "Z", "K", "M", "N"];
    let axes: Vec<usize> = (0..6).filter(|&k| d[k].abs() > 1e-9).collect();
    if let [k] = axes[..] {
        return NAMES[k].to_owned();
    }
    let parts: Vec<String> = d
        .iter()
        .map(|x| {
            let r = (x * 100.0).round() / 100.0;
            if r == 0.0 {
                "0".to_owned()
            } else {
                format!("{r}")
            }
        })
        .collect();
    format!("[{}]", parts.join(", "))
}

/// The analysis as a Markdown table: one row for the intact layout, then
/// one per single failure; authorities in N (X Y Z) and N·m (K M N), "—"
/// for an axis not produced in full.
pub fn single_failure_table(layout: &Layout) -> String {
    let mut s = String::from(
        "| failed | rank B | directions lost | X (N) | Y (N) | Z (N) | K (N·m) | M (N·m) | N (N·m) |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let row = |s: &mut String, label: &str, f: &SingleFailure| {
        let lost = if f.lost_directions.is_empty() {
            "none".to_owned()
        } else {
            f.lost_directions
                .iter()
                .map(direction_text)
                .collect::<Vec<_>>()
                .join("; ")
        };
        let a: Vec<String> = f
            .authority
            .iter()
            .map(|a| a.map_or("—".to_owned(), |v| format!("{v:.1}")))
            .collect();
        s.push_str(&format!(
            "| {label} | {} | {lost} | {} |\n",
            f.rank,
            a.join(" | ")
        ));
    };
    row(&mut s, "none", &intact(layout));
    for f in single_failures(layout) {
        let label = match f.part {
            FailedPart::Thruster => format!("thruster {}", f.thruster),
            FailedPart::Servo => format!("servo {} (stuck at 0)", f.thruster),
        };
        row(&mut s, &label, &f);
    }
    s
}

/// One fin or propeller lost: the directions its layout steers
/// (`control_surfaces.controls`) that nothing else acts on any more
/// ([`Surfaces::lost_on_failure`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceFailure {
    /// The fin's or propeller's name.
    pub actuator: String,
    /// The steered directions lost (names as the file's `controls`).
    pub lost: Vec<&'static str>,
    /// The steered directions kept.
    pub kept: Vec<&'static str>,
}

/// The single failures of a finned vehicle's actuators, straight ahead
/// at `speed_m_s` (a fin acts only through the flow: at rest it steers
/// nothing, so the speed is part of the question).
pub fn surface_failures(s: &Surfaces, speed_m_s: f64) -> Vec<SurfaceFailure> {
    s.names()
        .into_iter()
        .enumerate()
        .map(|(k, actuator)| {
            let lost = s.lost_on_failure(k, speed_m_s);
            SurfaceFailure {
                actuator,
                kept: s
                    .controls()
                    .iter()
                    .filter(|d| !lost.contains(d))
                    .map(|d| d.name())
                    .collect(),
                lost: lost.iter().map(|d| d.name()).collect(),
            }
        })
        .collect()
}

/// [`surface_failures`] as a Markdown table.
pub fn surface_failure_table(s: &Surfaces, speed_m_s: f64) -> String {
    let mut out = String::from("| failed | steered directions lost | kept |\n|---|---|---|\n");
    let list = |v: &[&str]| {
        if v.is_empty() {
            "none".to_owned()
        } else {
            v.join(", ")
        }
    };
    for f in surface_failures(s, speed_m_s) {
        out.push_str(&format!(
            "| {} | {} | {} |\n",
            f.actuator,
            list(&f.lost),
            list(&f.kept)
        ));
    }
    out
}
