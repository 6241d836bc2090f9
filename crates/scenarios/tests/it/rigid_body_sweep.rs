//! Sweeps over the rigid body: the mass, the principal moments and a point
//! payload (`Plant::perturbed` through `plant::rigid_body_change`) against
//! hand computations, and a sweep that draws them, sharded and merged.

// Exact comparisons are the point here: values bit for bit (or exactly
// zero by construction), not to a tolerance.
#![allow(clippy::float_cmp)]

use crate::kit::load::{scenario, setup};
use crate::kit::sweep::quietly;
use crate::kit::sweep::{assert_shards_merge_to_whole, fresh_dir, write_sweep_file};
use hmauv_scenarios::{Parameter, Sweep, run_to_dir};
use hmauv_scenarios::{PlantPerturbation, rigid_body_change};

/// A payload of 2 kg at (0.1, −0.05, 0.02) m on the default vehicle
/// (m = 21.4675 kg, CG at CO): m′ = m + 2, r_g′ = 2 r_p / m′, I_x′ =
/// I_x + 2 (y² + z²), I_xy′ = 2 x y (parallel axes about CO); the buoyancy
/// stays m g and the CB at CO. A mass scale of 1.1 scales m and every
/// moment by 1.1; an inertia scale stretches the second moments
/// S_k = ∫ x_k² dm (I_x = S_y + S_z, …).
#[test]
fn val_rigid_body_change_by_hand() {
    let sc = scenario("spiral.toml");
    let s = setup(&sc);
    let nominal = s.plant().vehicle().params().clone();
    let (m, g) = (
        nominal.rigid_body.mass_kg,
        nominal.hydrostatics.gravity_m_s2,
    );
    let i0 = nominal.rigid_body.inertia_kg_m2;
    let mut p = nominal.clone();
    let payload = PlantPerturbation {
        payload_mass_kg: 2.0,
        payload_position_m: [0.1, -0.05, 0.02],
        ..PlantPerturbation::NONE
    };
    rigid_body_change(&mut p, &payload);
    let rb = &p.rigid_body;
    approx::assert_relative_eq!(rb.mass_kg, m + 2.0, max_relative = 1e-15);
    approx::assert_relative_eq!(rb.cg_m[0], 0.2 / (m + 2.0), max_relative = 1e-14);
    approx::assert_relative_eq!(rb.cg_m[1], -0.1 / (m + 2.0), max_relative = 1e-14);
    approx::assert_relative_eq!(
        rb.inertia_kg_m2.ixx,
        i0.ixx + 2.0 * (0.0025 + 0.0004),
        max_relative = 1e-14
    );
    approx::assert_relative_eq!(
        rb.inertia_kg_m2.izz,
        i0.izz + 2.0 * (0.01 + 0.0025),
        max_relative = 1e-14
    );
    approx::assert_relative_eq!(
        rb.inertia_kg_m2.ixy,
        2.0 * 0.1 * -0.05,
        max_relative = 1e-14
    );
    approx::assert_relative_eq!(p.buoyancy_n(), m * g, max_relative = 1e-15);
    assert_eq!(p.cb_m(), [0.0; 3]);
    let mut q = nominal.clone();
    rigid_body_change(
        &mut q,
        &PlantPerturbation {
            mass_scale: 1.1,
            inertia_scale: [1.0, 1.2, 0.9],
            ..PlantPerturbation::NONE
        },
    );
    approx::assert_relative_eq!(q.rigid_body.mass_kg, 1.1 * m, max_relative = 1e-15);
    // Second moments of the (diagonal) nominal tensor, S_x = (I_y + I_z −
    // I_x)/2 etc., stretched by (1, 1.2, 0.9), then I_x = S_y + S_z etc.
    let (sx, sy, sz) = (
        1.1 * 0.5 * (i0.iyy + i0.izz - i0.ixx),
        1.1 * 1.2 * 0.5 * (i0.ixx + i0.izz - i0.iyy),
        1.1 * 0.9 * 0.5 * (i0.ixx + i0.iyy - i0.izz),
    );
    let iq = q.rigid_body.inertia_kg_m2;
    approx::assert_relative_eq!(iq.ixx, sy + sz, max_relative = 1e-12);
    approx::assert_relative_eq!(iq.iyy, sx + sz, max_relative = 1e-12);
    approx::assert_relative_eq!(iq.izz, sx + sy, max_relative = 1e-12);
    assert_eq!([iq.ixy, iq.ixz, iq.iyz], [0.0; 3]);
    approx::assert_relative_eq!(q.buoyancy_n(), m * g, max_relative = 1e-15);
    // The identity touches nothing.
    let mut r = nominal.clone();
    rigid_body_change(&mut r, &PlantPerturbation::NONE);
    assert_eq!(format!("{r:?}"), format!("{nominal:?}"));
    // And the perturbed plant is a valid vehicle with the new mass.
    let heavy = s.plant().perturbed(&payload).unwrap();
    approx::assert_relative_eq!(heavy.vehicle().params().rigid_body.mass_kg, m + 2.0);
}

/// A sweep over mass, inertia and payload: its CSV has the rigid-body
/// columns after the others (and a sweep without them has none), the
/// values are the draws', every run flies, and three shards merge to the
/// unsharded bytes.
#[test]
fn val_rigid_body_sweep_runs_and_merges() {
    let root = fresh_dir("rb-sweep");
    let scen = hmauv_testkit::paths::workspace_root().join("scenarios/step_yaw.toml");
    let path = write_sweep_file(
        &root,
        "rb",
        &scen,
        6,
        3,
        "mass_rel = 0.1\ninertia_rel = 0.2\npayload_mass_kg = [0.0, 1.0]\npayload_offset_m = 0.05\n",
    );
    let sweep = Sweep::load(&path).unwrap();
    let cols = sweep.columns();
    assert_eq!(
        cols.len(),
        Parameter::all().len() + Parameter::rigid_body().len()
    );
    let whole = root.join("whole");
    let done = run_to_dir(&path, &whole, &quietly(None)).unwrap();
    assert_eq!(done.summary.completed, 6, "{:?}", done.summary.failures);
    let csv = std::fs::read_to_string(whole.join("runs.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == "mass_scale")
        .expect("mass_scale column");
    assert_eq!(header[k - 1], "current_direction_rad");
    assert_eq!(header[k + 7], "payload_position_m_2");
    let row1: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    let d = hmauv_scenarios::draw(&sweep.spec().uncertainty, 3, 1, sweep.thrusters());
    assert_eq!(row1[k].parse::<f64>().unwrap(), d.plant.mass_scale);
    assert!(row1[k].parse::<f64>().unwrap() != 1.0);
    assert_shards_merge_to_whole(&path, &whole, &root, 3);
    // A sweep without rigid-body spreads keeps the columns it always had.
    let plain = Parameter::columns(&Default::default(), 3, false);
    assert_eq!(plain, Parameter::all());
}
