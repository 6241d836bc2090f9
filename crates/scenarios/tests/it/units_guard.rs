//! Guards against units and frames: a reference above the surface (z < 0
//! in NED) is refused unless the file allows it, and an angle beyond 2π
//! warns that it looks like degrees; neither fires on a bundled scenario.

use std::path::{Path, PathBuf};

use hmauv_scenarios::Scenario;

use crate::kit::sweep::fresh_dir;

fn bundled_dir(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(sub)
}

/// A station-keeping scenario at `pose` with `extra` lines in
/// `[simulation]`, written in `dir`.
fn station(dir: &Path, pose: &str, extra: &str) -> PathBuf {
    let vehicle = bundled_dir("vehicles/hm_auv.toml").display().to_string();
    let text = format!(
        "[scenario]\nname = \"s\"\nvehicle = {vehicle:?}\nduration_s = 2.0\ntransient_s = 1.0\n\n\
         [trajectory]\nkind = \"station_keeping\"\npose = {pose}\n\n[simulation]\n{extra}\n\
         [controller]\nkind = \"pid\"\ngains = {{ source = \"pole_placement\", omega_n_rad_s = 2.0, zeta = 1.0, integral_ratio = 5.0 }}\n"
    );
    let path = dir.join("station.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// z = −10 (the vehicle 10 m above the water, metrics identical to z = +10)
/// is refused in one line naming the trajectory and the key that allows
/// it; `simulation.allow_surface = true` accepts it; z = 0 (the surface,
/// where the spiral starts) and below are accepted. Would catch the sign of
/// the check reversed, or the check skipped.
#[test]
fn val_reference_above_the_surface_is_refused() {
    let dir = fresh_dir("surface");
    let err = Scenario::load(&station(&dir, "[0.0, 0.0, -10.0, 0.0, 0.0, 0.0]", ""))
        .unwrap_err()
        .to_string();
    assert!(!err.contains('\n'), "{err}");
    for part in [
        "station.toml: trajectory:",
        "z = -10 m",
        "simulation.allow_surface = true",
    ] {
        assert!(err.contains(part), "{part}: {err}");
    }
    let allowed = station(
        &dir,
        "[0.0, 0.0, -10.0, 0.0, 0.0, 0.0]",
        "allow_surface = true\n",
    );
    Scenario::load(&allowed).unwrap();
    for z in ["0.0", "10.0"] {
        Scenario::load(&station(
            &dir,
            &format!("[0.0, 0.0, {z}, 0.0, 0.0, 0.0]"),
            "",
        ))
        .unwrap();
    }
    // A reference that starts below and rises above is refused at the
    // instant it does: a step of z by −3 m from 2 m depth.
    let path = dir.join("step.toml");
    let text = std::fs::read_to_string(station(&dir, "[0.0, 0.0, 2.0, 0.0, 0.0, 0.0]", ""))
        .unwrap()
        .replace(
            "kind = \"station_keeping\"\npose = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]",
            "kind = \"step\"\ndof = 2\namplitude = -3.0\nstart_s = 0.5\nrise_s = 0.5",
        );
    std::fs::write(&path, text).unwrap();
    let err = Scenario::load(&path).unwrap_err().to_string();
    assert!(err.contains("above the surface"), "{err}");
}

/// An attitude of 90 (degrees typed where radians are read) warns naming
/// the key, for a waypoint's `attitude_rad`, a station-keeping pose and a
/// table's ψ column; 1.5 rad does not. Would catch the guard comparing
/// with π (a legitimate −π..π heading would warn) or reading positions.
#[test]
fn val_angles_beyond_a_turn_warn_of_degrees() {
    let dir = fresh_dir("degrees");
    let sc = Scenario::load(&station(&dir, "[0.0, 0.0, 2.0, 0.0, 0.0, 90.0]", "")).unwrap();
    let w = sc.unit_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("trajectory.pose") && w[0].contains("looks like degrees"),
        "{w:?}"
    );
    let sc = Scenario::load(&station(&dir, "[0.0, 0.0, 2.0, 0.0, 0.0, 1.5]", "")).unwrap();
    assert!(sc.unit_warnings().is_empty());

    let vehicle = bundled_dir("vehicles/hm_auv.toml").display().to_string();
    let csv = dir.join("lane.csv");
    std::fs::write(
        &csv,
        "t,x,y,z,phi,theta,psi\n0,0,0,2,0,0,0\n10,5,0,2,0,0,90\n",
    )
    .unwrap();
    let text = format!(
        "[scenario]\nname = \"w\"\nvehicle = {vehicle:?}\nduration_s = 10.0\ntransient_s = 1.0\n\n\
         [trajectory]\nkind = \"waypoints\"\nwaypoints = [\n  {{ position_m = [0.0, 0.0, 2.0], t_s = 0.0 }},\n  \
         {{ position_m = [5.0, 0.0, 2.0], attitude_rad = [0.0, 0.0, 90.0], t_s = 10.0 }},\n]\n\n\
         [controller]\nkind = \"pid\"\ngains = {{ source = \"pole_placement\", omega_n_rad_s = 2.0, zeta = 1.0, integral_ratio = 5.0 }}\n"
    );
    let path = dir.join("waypoints.toml");
    std::fs::write(&path, &text).unwrap();
    let w = Scenario::load(&path).unwrap().unit_warnings();
    assert!(
        w.len() == 1 && w[0].contains("trajectory.waypoints[1].attitude_rad"),
        "{w:?}"
    );
    let table = text.replace(
        "kind = \"waypoints\"\nwaypoints = [\n  { position_m = [0.0, 0.0, 2.0], t_s = 0.0 },\n  { position_m = [5.0, 0.0, 2.0], attitude_rad = [0.0, 0.0, 90.0], t_s = 10.0 },\n]",
        "kind = \"csv\"\nfile = \"lane.csv\"",
    );
    std::fs::write(&path, table).unwrap();
    let w = Scenario::load(&path).unwrap().unit_warnings();
    assert!(w.len() == 1 && w[0].contains("lane.csv"), "{w:?}");
}

/// No bundled scenario is refused by the surface guard or warned by the
/// degrees guard (the acrobatic loop, which climbs to z = −4 m, says
/// `allow_surface = true` in its file).
#[test]
fn regress_no_bundled_scenario_trips_a_guard() {
    let mut checked = 0;
    for sub in ["scenarios", "scenarios/tuning"] {
        for entry in std::fs::read_dir(bundled_dir(sub)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "toml") {
                continue;
            }
            let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(sc.unit_warnings().is_empty(), "{:?}", sc.unit_warnings());
            checked += 1;
        }
    }
    assert!(checked > 30, "{checked} scenarios");
    let lifted = Scenario::load(&bundled_dir("scenarios/acrobatic_loop.toml")).unwrap();
    assert!(lifted.spec.simulation.allow_surface);
}
