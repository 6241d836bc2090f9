//! A sweep's pass criteria of the user's choosing: each criterion's pass
//! rate and the joint one, with their Wilson intervals, re-derived from
//! the rows; merged and resumed as the claim is; bad criteria refused in
//! one line.

use std::path::{Path, PathBuf};

use hmauv_scenarios::{Overrides, Sweep, Z95, run_to_dir, wilson_interval};

use crate::kit::sweep::{assert_shards_merge_to_whole, fresh_dir, quietly};

fn bundled(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// The bundled survey sweep (`sweeps/criteria/survey_pid.toml`), shortened
/// with `runs` runs of `scenario` (its criteria and draws as they are),
/// written to `dir`; `combine` replaces its `combine = "all"`.
fn survey_sweep(dir: &Path, runs: usize, combine: &str, scenario: &Path) -> PathBuf {
    let text = std::fs::read_to_string(bundled("sweeps/criteria/survey_pid.toml")).unwrap();
    let text = text
        .replace("runs = 200", &format!("runs = {runs}"))
        .replace("combine = \"all\"", &format!("combine = \"{combine}\""))
        .replace(
            "\"../../scenarios/lawnmower_survey.toml\"",
            &format!("{:?}", scenario.display().to_string()),
        );
    let path = dir.join("survey.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A change through `--set` that leaves the runs as they are, so that the
/// summary records it.
fn renamed() -> Overrides {
    Overrides::parse(None, &["scenario.description=renamed".into()]).unwrap()
}

/// Each run's `pass_NAME` is its `value_NAME` below the bound (and not
/// lost), `pass` is their conjunction (or disjunction with `any`), and the
/// summary's counts and Wilson intervals are those of the columns. Would
/// catch a criterion judged on another metric's value, the joint pass taken
/// from the claim, or `any` read as `all`.
#[test]
fn val_each_criterion_and_the_joint_pass_rate() {
    let dir = fresh_dir("criteria-rates");
    for combine in ["all", "any"] {
        let path = survey_sweep(
            &dir,
            16,
            combine,
            &bundled("scenarios/lawnmower_survey.toml"),
        );
        let out = dir.join(format!("out-{combine}"));
        let options = hmauv_scenarios::SweepOptions {
            overrides: renamed(),
            ..quietly(None)
        };
        run_to_dir(&path, &out, &options).unwrap();
        let mut csv = csv::Reader::from_path(out.join("runs.csv")).unwrap();
        let header: Vec<String> = csv.headers().unwrap().iter().map(str::to_owned).collect();
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (mut rot, mut trans, mut joint) = (0, 0, 0);
        let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
        for r in &rows {
            let lost = &r[col("status")] != "ok";
            let value = |name: &str| r[col(&format!("value_{name}"))].parse::<f64>().unwrap();
            let pass = |name: &str| &r[col(name)] == "true";
            let want_rot = !lost && value("rotational") < 0.05;
            let want_trans = !lost && value("translational_5mm") < 0.005;
            assert_eq!(pass("pass_rotational"), want_rot, "run {}", &r[0]);
            assert_eq!(pass("pass_translational_5mm"), want_trans, "run {}", &r[0]);
            // The criterion's value is the metric column of the same name.
            assert_eq!(
                value("rotational").to_bits(),
                r[col("rotational_nrmse_range_max")]
                    .parse::<f64>()
                    .unwrap()
                    .to_bits()
            );
            let want = match combine {
                "all" => want_rot && want_trans,
                _ => want_rot || want_trans,
            };
            assert_eq!(pass("pass"), want, "run {}", &r[0]);
            rot += usize::from(want_rot);
            trans += usize::from(want_trans);
            joint += usize::from(want);
        }
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let share = |v: &serde_json::Value, count: usize| {
            assert_eq!(v["count"], count);
            let [lo, hi] = wilson_interval(count, rows.len(), Z95).unwrap();
            assert_eq!(v["ci95"][0].as_f64().unwrap().to_bits(), lo.to_bits());
            assert_eq!(v["ci95"][1].as_f64().unwrap().to_bits(), hi.to_bits());
        };
        share(&summary["criteria"][0]["pass"], rot);
        share(&summary["criteria"][1]["pass"], trans);
        share(&summary["outcomes"]["pass"], joint);
        assert_eq!(summary["passes"], joint);
        assert_eq!(summary["combine"], combine);
        assert_eq!(summary["overrides"], "--set scenario.description=renamed");
        // The survey must tell the criteria apart for this test to mean
        // anything: some runs pass the rotational criterion, and not all.
        assert!(0 < rot && rot < rows.len(), "rotational passes {rot}");
    }
}

/// A sweep with criteria merges from its shards to the unsharded bytes (the
/// merge re-derives every verdict from the criteria its shards record),
/// and a row whose verdict was edited is refused naming its column.
#[test]
fn regress_criteria_sweeps_merge_and_check_their_rows() {
    let dir = fresh_dir("criteria-merge");
    // The survey shortened in its file, as a shard on another node reads
    // it: a merge sees only what the shards wrote.
    let scenario = dir.join("survey_30s.toml");
    let vehicle = bundled("vehicles/hm_auv.toml").display().to_string();
    std::fs::write(
        &scenario,
        std::fs::read_to_string(bundled("scenarios/lawnmower_survey.toml"))
            .unwrap()
            .replace("\"../vehicles/hm_auv.toml\"", &format!("{vehicle:?}"))
            .replace("duration_s = 210.0", "duration_s = 30.0"),
    )
    .unwrap();
    let path = survey_sweep(&dir, 5, "all", &scenario);
    let whole = dir.join("whole");
    run_to_dir(&path, &whole, &quietly(None)).unwrap();
    assert_shards_merge_to_whole(&path, &whole, &dir, 2);

    let sweep = Sweep::load(&path).unwrap();
    let judge = sweep.judge();
    let text = std::fs::read_to_string(whole.join("runs.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    assert_eq!(sweep.columns().len() + 4 + 16 + 4, header.len());
    let record = reader.records().next().unwrap().unwrap();
    hmauv_scenarios::check_record(&record, &header, &judge).unwrap();
    let i = header.iter().position(|h| h == "pass_rotational").unwrap();
    let mut edited: Vec<String> = record.iter().map(str::to_owned).collect();
    edited[i] = if edited[i] == "true" { "false" } else { "true" }.into();
    let err = hmauv_scenarios::check_record(&csv::StringRecord::from(edited), &header, &judge)
        .unwrap_err();
    assert_eq!(err.column.as_deref(), Some("pass_rotational"), "{err}");
}

/// Bad criteria are refused in one line naming the file and the key.
#[test]
fn val_bad_criteria_are_refused_naming_the_key() {
    let dir = fresh_dir("criteria-bad");
    let scenario = bundled("scenarios/step_yaw.toml");
    let head = format!(
        "[sweep]\nname = \"b\"\nscenario = {:?}\nruns = 2\n\n",
        scenario.display().to_string()
    );
    for (criteria, key, says) in [
        (
            "[[criteria]]\nname = \"Rot\"\nmetric = \"rotational_nrmse_range_max\"\nbelow = 0.05\n",
            "criteria[0].name",
            "lowercase",
        ),
        (
            "[[criteria]]\nname = \"a\"\nmetric = \"settling_time_s\"\nbelow = 5.0\n[[criteria]]\nname = \"a\"\nmetric = \"cross_track_rms_m\"\nbelow = 0.1\n",
            "criteria[1].name",
            "named twice",
        ),
        (
            "[[criteria]]\nname = \"a\"\nmetric = \"settling_time_s\"\nbelow = inf\n",
            "criteria[0].below",
            "finite",
        ),
        (
            "[[criteria]]\nname = \"a\"\nmetric = \"rotational_nrmse\"\nbelow = 0.05\n",
            "",
            "unknown variant",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, format!("{head}{criteria}")).unwrap();
        let err = Sweep::load(&path).unwrap_err().to_string();
        assert!(!err.contains('\n'), "{err}");
        assert!(
            err.contains("bad.toml") && err.contains(key) && err.contains(says),
            "{err}"
        );
    }
    // `combine` without criteria would be ignored: refused instead.
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        head.replace("runs = 2\n", "runs = 2\ncombine = \"any\"\n"),
    )
    .unwrap();
    let err = Sweep::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("sweep.combine") && err.contains("has none"),
        "{err}"
    );
}

/// The bundled survey sweep says in its comments what its keys are: the
/// spreads (10 %, 2 mm), the criteria (claim 3's 5 %, 5 mm), and an
/// observer variant whose `--set` loads. Would catch a comment left behind
/// by an edit of the keys.
#[test]
fn regress_survey_sweep_says_what_it_does() {
    let path = bundled("sweeps/criteria/survey_pid.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let sweep = Sweep::load(&path).unwrap();
    let u = &sweep.spec().uncertainty;
    assert_eq!((u.added_mass_rel, u.damping_rel), (0.1, 0.1));
    assert_eq!((u.cg_offset_m, u.cb_offset_m), (0.002, 0.002));
    assert!(text.contains("off by up to 10 %") && text.contains("each up to 2 mm off"));
    let c = &sweep.spec().criteria;
    assert_eq!(
        c[0].metric,
        hmauv_scenarios::CriterionMetric::RotationalNrmseRangeMax
    );
    assert_eq!((c[0].below, c[1].below), (0.05, 0.005));
    assert!(text.contains("track within 5 mm"));
    let set = text
        .lines()
        .find_map(|l| l.split("--set '").nth(1))
        .and_then(|rest| rest.split('\'').next())
        .unwrap();
    let observer = Overrides::parse(None, &[set.to_owned()]).unwrap();
    let with = Sweep::load_with(&path, &hmauv_model::Files::disk(), &observer).unwrap();
    assert!(with.scenario().spec.observer.is_some());
}
