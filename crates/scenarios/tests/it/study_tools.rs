//! A researcher's tools on finished runs and changed scenarios: `hmauv
//! plot RUN_DIR`, `hmauv animate`, `compare --label --pass --columns
//! --plot`, and `--set` / `--vehicle` on `run`.

use std::path::{Path, PathBuf};

use crate::kit::cli::hmauv;
use crate::kit::sweep::fresh_dir;

fn ok(o: &std::process::Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn err_line(o: &std::process::Output) -> String {
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

fn run_into(scenario: &str, dir: &Path, extra: &[&str]) {
    let mut args = vec!["run", scenario, "--out", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    ok(&hmauv(&args));
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The figures drawn from a run folder are byte for byte those drawn from
/// the run itself (`hmauv plot SCENARIO`): every column the figures read
/// comes back from the time series exactly. A later run into the folder
/// replaces the figures with the run (they were of the earlier one). Would
/// catch a column read from the wrong place (η for η_d, a thrust for a
/// tilt), or figures left beside a run they do not show.
#[test]
fn val_plot_of_a_run_folder_is_the_runs_own() {
    let root = fresh_dir("plot-run-dir");
    let (run, direct) = (root.join("run"), root.join("direct"));
    run_into("scenarios/step_yaw.toml", &run, &[]);
    ok(&hmauv(&["plot", s(&run), "--frame-step-s", "2"]));
    ok(&hmauv(&[
        "plot",
        "scenarios/step_yaw.toml",
        "--out",
        s(&direct),
        "--frame-step-s",
        "2",
    ]));
    let names = [
        "trajectory.png",
        "trajectory.svg",
        "translation.png",
        "translation.svg",
        "rotation.png",
        "rotation.svg",
        "actuators.png",
        "actuators.svg",
        "roll.gif",
    ];
    for name in names {
        let a = std::fs::read(run.join(name)).unwrap();
        let b = std::fs::read(direct.join(name)).unwrap();
        assert!(a == b, "{name} differs between the run folder and the run");
    }
    run_into("scenarios/step_yaw.toml", &run, &[]);
    let left: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
    // A scenario file needs --out; a folder without a run is one line.
    err_line(&hmauv(&["plot", "scenarios/step_yaw.toml"]));
    let empty = fresh_dir("plot-empty");
    assert!(err_line(&hmauv(&["plot", s(&empty)])).contains("summary.json"));
}

/// `hmauv animate` writes the GIF `hmauv plot` writes as roll.gif (the same
/// drawing, frame step and size), replaces a GIF and nothing else, and
/// refuses a run folder whose time series is not its summary's.
#[test]
fn val_animate_draws_the_plot_animation() {
    let root = fresh_dir("animate");
    let run = root.join("run");
    run_into("scenarios/step_yaw.toml", &run, &[]);
    let gif = root.join("step.gif");
    for _ in 0..2 {
        ok(&hmauv(&[
            "animate",
            s(&run),
            "--out",
            s(&gif),
            "--frame-step-s",
            "2",
        ]));
    }
    ok(&hmauv(&["plot", s(&run), "--frame-step-s", "2"]));
    assert!(std::fs::read(&gif).unwrap() == std::fs::read(run.join("roll.gif")).unwrap());
    let note = root.join("note.txt");
    std::fs::write(&note, "my notes").unwrap();
    let err = err_line(&hmauv(&["animate", s(&run), "--out", s(&note)]));
    assert!(err.contains("not replaced"), "{err}");
    assert_eq!(std::fs::read_to_string(&note).unwrap(), "my notes");
    // Half a time series: not the summary's run.
    let csv = std::fs::read_to_string(run.join("timeseries.csv")).unwrap();
    let half: Vec<&str> = csv.lines().take(csv.lines().count() / 2).collect();
    std::fs::write(run.join("timeseries.csv"), half.join("\n") + "\n").unwrap();
    let err = err_line(&hmauv(&["animate", s(&run), "--out", s(&gif)]));
    assert!(err.contains("control_steps"), "{err}");
}

/// `compare` labels its runs, puts a pass column per `--pass` (the claim
/// by default) after the label, with the verdict of the summary's own
/// metric, prints the chosen columns and overlays the errors with
/// `--plot`; mistakes are one line. Would catch a verdict taken from
/// another metric, or a label put on another run.
#[test]
fn val_compare_reads_like_a_comparison() {
    let root = fresh_dir("compare-tools");
    let (a, b) = (root.join("a"), root.join("b"));
    run_into("scenarios/step_yaw.toml", &a, &[]);
    run_into(
        "scenarios/step_yaw.toml",
        &b,
        &[
            "--set",
            "controller={kind=\"sliding_mode\", lambda_rad_s=1.5, uncertainty_accel=0.2, boundary_layer=0.1}",
        ],
    );
    let out = root.join("out");
    let stdout = ok(&hmauv(&[
        "compare",
        s(&a),
        s(&b),
        "--label",
        "pid",
        "--label",
        "smc",
        "--pass",
        "translational_rms_max_m<0.001",
        "--columns",
        "run,controller,translational_rms_max_m",
        "--plot",
        "--out",
        s(&out),
    ]));
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        "| run | pass: translational_rms_max_m < 0.001 | controller | translational_rms_max_m |"
    );
    let trans = |dir: &Path| {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        v["translational_rms_max_m"].as_f64().unwrap()
    };
    for (line, (label, dir)) in lines[2..].iter().zip([("pid", &a), ("smc", &b)]) {
        let verdict = if trans(dir) < 0.001 { "yes" } else { "no" };
        assert!(
            line.starts_with(&format!("| {label} | {verdict} |")),
            "{line}"
        );
    }
    // The two runs must differ on the criterion for the test to mean
    // anything.
    assert!((trans(&a) < 0.001) != (trans(&b) < 0.001));
    let png = std::fs::read(out.join("compare_errors.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    // The CSV keeps every column, the folders beside the labels.
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    let verdict_a = if trans(&a) < 0.001 { "yes" } else { "no" };
    let row = csv.lines().nth(1).unwrap();
    assert!(
        row.starts_with(&format!("pid,{verdict_a},{},", s(&a))),
        "{row}"
    );
    for (args, says) in [
        (vec!["--label", "only-one"], "--label"),
        (vec!["--label", "a\nb", "--label", "c"], "one line of text"),
        (vec!["--label", "x", "--label", "x"], "given twice"),
        (vec!["--columns", "run,bogus"], "bogus"),
        (vec!["--pass", "rms<0.1"], "unknown metric"),
        (vec!["--pass", "settling_time_s"], "METRIC<BOUND"),
    ] {
        let mut all = vec!["compare", s(&a), s(&b)];
        all.extend(args);
        assert!(err_line(&hmauv(&all)).contains(says), "{says}");
    }
}

/// `--set` and `--vehicle` change the scenario before it is checked, as
/// the same change written in the file does (the same metrics, bit for
/// bit), and `summary.json` records them as typed. Would catch a setting
/// applied after validation, or to the wrong table.
#[test]
fn val_set_and_vehicle_change_the_run_and_are_recorded() {
    let root = fresh_dir("set-vehicle");
    let edited = root.join("edited.toml");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/step_yaw.toml"),
    )
    .unwrap();
    let vehicle = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../vehicles/bluerov2_heavy.toml")
        .canonicalize()
        .unwrap();
    let edited_text = text
        .replace("duration_s = 20.0", "duration_s = 6.0")
        .replace(
            "vehicle = \"../vehicles/hm_auv.toml\"",
            &format!("vehicle = {:?}", vehicle.display().to_string()),
        );
    assert_ne!(edited_text, text);
    std::fs::write(&edited, edited_text).unwrap();
    let (by_flags, by_file) = (root.join("flags"), root.join("file"));
    run_into(
        "scenarios/step_yaw.toml",
        &by_flags,
        &[
            "--set",
            "scenario.duration_s=6.0",
            "--vehicle",
            "vehicles/bluerov2_heavy.toml",
        ],
    );
    run_into(s(&edited), &by_file, &[]);
    let summary = |dir: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
    };
    let (f, e) = (summary(&by_flags), summary(&by_file));
    assert_eq!(f["metrics"], e["metrics"]);
    assert_eq!(f["final_eta"], e["final_eta"]);
    assert_eq!(
        f["overrides"],
        serde_json::json!({
            "vehicle": "vehicles/bluerov2_heavy.toml",
            "set": [{"key": "scenario.duration_s", "value": "6.0"}]
        })
    );
    assert!(e.get("overrides").is_none());
    // `tune` writes the changes into its gains file's command, and a
    // sweep's summary records them.
    let gains = root.join("gains.toml");
    ok(&hmauv(&[
        "tune",
        "scenarios/step_yaw.toml",
        "--out",
        s(&gains),
        "--max-evals",
        "1",
        "--set",
        "scenario.duration_s=8.0",
    ]));
    let text = std::fs::read_to_string(&gains).unwrap();
    assert!(
        text.contains("--max-evals 1 --set scenario.duration_s=8.0"),
        "{text}"
    );
    let sweep_file = crate::kit::sweep::write_sweep_file(
        &root,
        "tiny",
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/step_yaw.toml"),
        2,
        3,
        "added_mass_rel = 0.1\n",
    );
    let sweep_out = root.join("sweep");
    ok(&hmauv(&[
        "sweep",
        s(&sweep_file),
        "--out",
        s(&sweep_out),
        "--quiet",
        "--set",
        "scenario.duration_s=8.0",
    ]));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sweep_out.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["overrides"], "--set scenario.duration_s=8.0");
    for (set, says) in [
        ("duration_s", "table.key=value"),
        ("scenario.duraton_s=6", "unknown field `duraton_s`"),
        ("scenario.duration_s.x=1", "is a value, not a table"),
        ("scenario.duration_s=-1", "scenario.duration_s"),
    ] {
        let err = err_line(&hmauv(&[
            "run",
            "scenarios/step_yaw.toml",
            "--out",
            s(&root.join("bad")),
            "--set",
            set,
        ]));
        assert!(err.contains(says), "{set}: {err}");
    }
}

/// A command blocked outside its checks (a sweep opening a fifo nobody
/// writes to, as its `--vehicle`) records the first SIGTERM and is ended
/// by the second, with 143; before, only SIGKILL stopped it. Would catch
/// the second signal recorded like the first.
#[test]
fn val_a_second_signal_ends_a_blocked_command() {
    use std::os::unix::process::ExitStatusExt as _;
    let root = fresh_dir("second-signal");
    let fifo = root.join("vehicle.toml");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let sweep = crate::kit::sweep::write_sweep_file(
        &root,
        "blocked",
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/step_yaw.toml"),
        2,
        1,
        "",
    );
    let mut child = crate::kit::cli::spawn_hmauv(&[
        "sweep",
        s(&sweep),
        "--out",
        s(&root.join("out")),
        "--quiet",
        "--vehicle",
        s(&fifo),
    ]);
    let term = |pid: u32| {
        std::process::Command::new("kill")
            .args(["-TERM", &pid.to_string()])
            .status()
            .unwrap()
    };
    std::thread::sleep(std::time::Duration::from_millis(500));
    term(child.id());
    std::thread::sleep(std::time::Duration::from_millis(500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the first signal is only recorded"
    );
    term(child.id());
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > std::time::Duration::from_secs(20) {
            let _ = child.kill();
            panic!("still blocked 20 s after the second SIGTERM");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert_eq!((status.code(), status.signal()), (Some(143), None));
}
