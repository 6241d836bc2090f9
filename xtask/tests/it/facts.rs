//! Facts in prose stay true: README.md states results only in its
//! generated block (checked against the report by
//! `report::regress_committed_report_is_current`), the user guide
//! (docs/guide.md) timings only in its Timings and Reproducibility
//! sections, which name the machine, and no TOML file of the workspace
//! keeps a measured figure in a comment (a measured figure goes stale when
//! the code moves; the report and `summary.json` hold them, computed).

use std::path::Path;

use xtask::workspace_root;

/// README.md's text outside its results block.
fn readme_prose() -> String {
    let text = std::fs::read_to_string(workspace_root().expect("the workspace").join("README.md"))
        .unwrap();
    let begin = text
        .find(xtask::report::readme::BEGIN)
        .expect("README.md has its results block");
    let end = text.find(xtask::report::readme::END).expect("and its end");
    format!("{}{}", &text[..begin], &text[end..])
}

/// docs/guide.md split into the text outside its Timings and
/// Reproducibility sections, and those sections.
fn guide_parts() -> (String, String) {
    let text = std::fs::read_to_string(
        workspace_root()
            .expect("the workspace")
            .join("docs/guide.md"),
    )
    .unwrap();
    let t0 = text
        .find("\n## Timings\n")
        .expect("the guide has a Timings section");
    let t1 = text[t0 + 1..]
        .find("\n## Layout")
        .map(|i| t0 + 1 + i)
        .expect("followed by the Layout section");
    (
        format!("{}{}", &text[..t0], &text[t1..]),
        text[t0..t1].to_owned(),
    )
}

/// The lines of `prose` that state a timing or a measured figure.
fn measured_lines(prose: &str) -> Vec<&str> {
    prose
        .lines()
        .filter(|l| {
            has_timing(l)
                || (l.to_lowercase().contains("measured") && l.chars().any(|c| c.is_ascii_digit()))
        })
        .collect()
}

/// Whether `line` holds a wall-clock or throughput figure: a number
/// followed by a unit no simulation setting uses (µs, ns, min, steps/s,
/// runs/s, vehicle-steps/s) or by "s of wall".
fn has_timing(line: &str) -> bool {
    let units = [
        "µs",
        "us ",
        "ns ",
        "ns,",
        "min",
        "steps/s",
        "runs/s",
        "s of wall",
    ];
    let bytes: Vec<char> = line.chars().collect();
    for (i, c) in bytes.iter().enumerate() {
        if !c.is_ascii_digit() {
            continue;
        }
        let rest: String = bytes[i + 1..].iter().collect();
        let rest = rest.trim_start_matches(|c: char| c.is_ascii_digit() || ",.–-".contains(c));
        let rest = rest.strip_prefix(' ').unwrap_or(rest);
        if units.iter().any(|u| rest.starts_with(u)) {
            return true;
        }
    }
    false
}

/// A timing or a measured figure in README.md's prose, or in the guide
/// outside its Timings and Reproducibility sections, fails: a line with a
/// wall-clock figure, or "measured" beside a digit. Catches a timing typed
/// into the prose without its machine, or a result typed by hand instead
/// of generated.
#[test]
fn val_readme_results_are_generated_and_timings_carry_the_machine() {
    let readme = readme_prose();
    let offending = measured_lines(&readme);
    assert!(
        offending.is_empty(),
        "README.md states timings or measured figures outside its results block:\n{}",
        offending.join("\n")
    );
    let (prose, timings) = guide_parts();
    let offending = measured_lines(&prose);
    assert!(
        offending.is_empty(),
        "docs/guide.md states timings or measured figures outside its Timings section:\n{}",
        offending.join("\n")
    );
    assert!(
        timings.contains("AMD EPYC") && timings.contains("2 cores"),
        "the Timings section names its machine"
    );
}

/// The detector itself, by hand: timings are found, settings are not.
#[test]
fn val_timing_detector_by_hand() {
    for t in [
        "takes about 3.5 min on 2 cores",
        "solves median 49 µs",
        "290,000–313,000 steps/s",
        "80 s in 0.74 s of wall time",
        "a 1000-run sweep at 12 runs/s",
    ] {
        assert!(has_timing(t), "{t}");
    }
    for s in [
        "one step = one 10 ms control period",
        "the 80 s spiral at 100 Hz",
        "RK4 at 1 kHz",
        "transient_s = 10",
    ] {
        assert!(!has_timing(s), "{s}");
    }
}

/// Every TOML file under `dir` (recursively).
fn toml_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

/// No TOML comment of the inputs states a measured figure ("measured"
/// beside a digit, or a wall-clock figure). Catches the "Measured on this
/// file: …" blocks that went stale when the code moved.
#[test]
fn val_toml_comments_state_no_measured_figures() {
    let root = workspace_root().expect("the workspace");
    let mut files = Vec::new();
    for d in [
        "scenarios",
        "sweeps",
        "gains",
        "vehicles",
        "deploy",
        "bench",
    ] {
        toml_files(&root.join(d), &mut files);
    }
    assert!(files.len() > 50, "the inputs are found ({})", files.len());
    let mut offending = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let Some(comment) = line.trim_start().strip_prefix('#') else {
                continue;
            };
            let measured = comment.to_lowercase().contains("measured")
                && comment.chars().any(|c| c.is_ascii_digit());
            if measured || has_timing(comment) {
                offending.push(format!("{}:{}: {line}", f.display(), i + 1));
            }
        }
    }
    assert!(
        offending.is_empty(),
        "measured figures in TOML comments:\n{}",
        offending.join("\n")
    );
}

/// The committed report's Markdown pages, REPORT.md and every appendix,
/// as (path under the workspace, text); at least REPORT.md and one
/// appendix, so that a moved folder fails rather than checks nothing.
fn report_pages() -> Vec<(String, String)> {
    let root = workspace_root().expect("the workspace");
    let mut pages = vec!["reports/REPORT.md".to_owned()];
    let mut appendices: Vec<String> = std::fs::read_dir(root.join("reports/appendix"))
        .expect("reports/appendix/")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("reports/appendix/{n}"))
        .collect();
    assert!(!appendices.is_empty(), "reports/appendix/ has no page");
    appendices.sort();
    pages.extend(appendices);
    pages
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(root.join(&p)).unwrap();
            (p, text)
        })
        .collect()
}

/// The lines of Markdown `text` outside fenced code blocks, with their
/// 0-based index.
fn prose_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut in_code = false;
    text.lines().enumerate().filter(move |(_, line)| {
        let fence = line.trim_start().starts_with("```");
        if fence {
            in_code = !in_code;
        }
        !fence && !in_code
    })
}

/// The most significant figures a number in the report's prose and tables
/// may have: the report states its figures (3 in tables, up to 6 in the
/// errors it quotes, `hmauv_model::sig6`); a float printed raw has 15–17.
const MAX_SIGNIFICANT_FIGURES: usize = 6;

/// The numbers of `text` outside fenced code blocks (the embedded vehicle
/// file keeps full precision, as any input file does) with more than
/// [`MAX_SIGNIFICANT_FIGURES`], each with its line.
fn raw_floats(text: &str) -> Vec<(usize, String)> {
    floats_over(text, MAX_SIGNIFICANT_FIGURES)
}

/// The numbers with a decimal point and more than `limit` significant
/// figures in the prose of `text`, each with its line.
fn floats_over(text: &str, limit: usize) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in prose_lines(text) {
        let bytes: Vec<char> = line.chars().collect();
        let mut k = 0;
        while k < bytes.len() {
            let starts = bytes[k].is_ascii_digit()
                && (k == 0 || !(bytes[k - 1].is_alphanumeric() || bytes[k - 1] == '_'));
            if !starts {
                k += 1;
                continue;
            }
            let begin = k;
            while k < bytes.len() && (bytes[k].is_ascii_digit() || bytes[k] == '.') {
                k += 1;
            }
            let number: String = bytes[begin..k].iter().collect();
            let figures = number
                .trim_end_matches('.')
                .replace('.', "")
                .trim_start_matches('0')
                .len();
            if figures > limit && number.contains('.') {
                found.push((i + 1, number));
            }
        }
    }
    found
}

/// REPORT.md and its appendices print no float raw: no number outside
/// their code blocks has
/// more than [`MAX_SIGNIFICANT_FIGURES`] (integers such as run counts and
/// seeds are not floats and may be long). Fails on `t = 49.568999999999996 s`.
#[test]
fn val_report_prints_no_raw_float() {
    for (path, text) in report_pages() {
        let found = raw_floats(&text);
        assert!(
            found.is_empty(),
            "{path} prints floats raw (line, number): {found:?}"
        );
    }
}

/// The most significant figures a number in a figure's text may have:
/// axis ticks print 4 (`hmauv_plot::tick`), titles and captions 3.
const MAX_FIGURE_FIGURES: usize = 4;

/// The text of an SVG's `<text>` elements, one per line, with the XML
/// entities plotters writes undone.
fn svg_texts(svg: &str) -> String {
    let mut out = String::new();
    let mut rest = svg;
    while let Some(open) = rest.find("<text") {
        let after = &rest[open..];
        let Some(gt) = after.find('>') else { break };
        let Some(close) = after.find("</text>") else {
            break;
        };
        let inner = &after[gt + 1..close];
        out.push_str(
            &inner
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&#39;", "'")
                .replace("&amp;", "&"),
        );
        out.push('\n');
        rest = &after[close + "</text>".len()..];
    }
    out
}

/// No figure prints a float raw: every number in the text of every
/// generated SVG (titles, legends, ticks; the PNGs draw the same text) has
/// at most [`MAX_FIGURE_FIGURES`] significant figures. Fails on a tick
/// label such as plotters' own `0.30000000000000004` or a title with
/// `t = 9.123999999999999 s`.
#[test]
fn val_figures_print_no_raw_float() {
    let dir = workspace_root()
        .expect("the workspace")
        .join("reports/figures");
    let mut svgs = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "svg") {
            svgs += 1;
            let texts = svg_texts(&std::fs::read_to_string(&path).unwrap());
            assert!(!texts.is_empty(), "{}: no text read", path.display());
            let found = floats_over(&texts, MAX_FIGURE_FIGURES);
            assert!(
                found.is_empty(),
                "{} prints floats raw: {found:?}",
                path.display()
            );
        }
    }
    assert!(svgs >= 10, "only {svgs} SVGs under {}", dir.display());
}

/// The SVG text reader and the figure limit by hand.
#[test]
fn val_svg_float_detector_by_hand() {
    let svg = r#"<svg><text x="1" y="2">t = 9.123999999999999 s</text><g><text a="b">0.05 &amp; 40</text></g><text>1.2345</text></svg>"#;
    let texts = svg_texts(svg);
    assert_eq!(texts, "t = 9.123999999999999 s\n0.05 & 40\n1.2345\n");
    assert_eq!(
        floats_over(&texts, MAX_FIGURE_FIGURES),
        vec![
            (1, "9.123999999999999".to_owned()),
            (3, "1.2345".to_owned())
        ]
    );
}

/// The detector by hand: raw floats found, stated figures, integers, code
/// blocks and numbers inside names left alone.
#[test]
fn val_raw_float_detector_by_hand() {
    let text = "at t = 49.568999999999996 s\n\
                pitch -1.57002 rad, 0.00145 m, 2.40 %\n\
                seed 12345678901, sha 1a2b3c4d5e6f7\n\
                ```toml\nmass_kg = 21.467549799530254\n```\n\
                x1.2345678 and 3.1415926";
    assert_eq!(
        raw_floats(text),
        vec![
            (1, "49.568999999999996".to_owned()),
            (7, "3.1415926".to_owned())
        ]
    );
}

/// Abbreviations the report uses mid-sentence: a lower-case word after
/// them continues the sentence.
const ABBREVIATIONS: [&str; 10] = [
    "incl", "rot", "att", "trans", "e.g", "i.e", "vs", "cf", "approx", "resp",
];

/// Nouns the report counts: "1 runs" is a plural slip.
const COUNTED: [&str; 10] = [
    "runs",
    "points",
    "periods",
    "sweeps",
    "failures",
    "configurations",
    "thrusters",
    "steps",
    "conditions",
    "controllers",
];

/// Slips of grammar outside code blocks, each with its line: a sentence
/// that starts in lower case after a full stop (but not after an
/// abbreviation), and a count of one with a plural noun.
fn grammar_slips(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in prose_lines(text) {
        let words: Vec<&str> = line.split(' ').collect();
        for pair in words.windows(2) {
            let (before, after) = (pair[0], pair[1]);
            let stop = before.len() > 1
                && before.ends_with('.')
                && !ABBREVIATIONS.contains(&before.trim_end_matches('.').trim_start_matches('('));
            if stop && after.chars().next().is_some_and(char::is_lowercase) {
                found.push((i + 1, format!("{before} {after}")));
            }
            if before == "1" && COUNTED.contains(&after.trim_end_matches([',', '.', ';', ')'])) {
                found.push((i + 1, format!("{before} {after}")));
            }
        }
    }
    found
}

/// REPORT.md and its appendices have no sentence that starts in lower
/// case and no "1 runs":
/// the patterns its generator once printed.
#[test]
fn val_report_has_no_plural_or_sentence_case_slip() {
    for (path, text) in report_pages() {
        let found = grammar_slips(&text);
        assert!(found.is_empty(), "{path} (line, words): {found:?}");
    }
}

/// The grammar detector by hand: both slips found, abbreviations, numbers
/// ending a sentence and code blocks left alone.
#[test]
fn val_grammar_detector_by_hand() {
    let text = "Each row changes one thing. the baseline settles.\n\
                whole run incl. transient, rot. by range (e.g. ω)\n\
                1 runs failed; 2 runs failed; 1 run failed; of 1 points.\n\
                ```\nx. y\n```";
    assert_eq!(
        grammar_slips(text),
        vec![
            (1, "thing. the".to_owned()),
            (3, "1 runs".to_owned()),
            (3, "1 points.".to_owned()),
        ]
    );
}

/// REPORT.md is a page a reader can decide from: at most 250 lines, the
/// summary (one row per claim, each with a verdict) before the contents,
/// both before the first section; every link to an appendix resolves, and
/// every figure under reports/figures (PNG or GIF) is shown in REPORT.md or
/// an appendix. Fails on a figure drawn but not embedded, or on a long
/// table put back into REPORT.md.
#[test]
fn val_report_answers_first_and_shows_every_figure() {
    let root = workspace_root().expect("the workspace");
    let pages = report_pages();
    let report = &pages[0].1;
    let lines = report.lines().count();
    assert!(
        lines <= 250,
        "reports/REPORT.md has {lines} lines, more than 250"
    );
    let at = |needle: &str| {
        report
            .find(needle)
            .unwrap_or_else(|| panic!("REPORT.md lacks {needle:?}"))
    };
    assert!(at("## Summary") < at("## Contents") && at("## Contents") < at("## 1. Claims"));
    let summary = &report[at("## Summary")..at("## Contents")];
    for n in 1..=5 {
        let row = summary
            .lines()
            .find(|l| l.starts_with(&format!("| {n}: ")))
            .unwrap_or_else(|| panic!("the summary has no row for claim {n}"));
        assert!(
            row.contains("| **"),
            "claim {n}'s summary row has no verdict: {row}"
        );
    }
    for link in report.split("](appendix/").skip(1) {
        let file = &link[..link.find(')').unwrap()];
        assert!(
            root.join("reports/appendix").join(file).is_file(),
            "REPORT.md links to a missing appendix/{file}"
        );
    }
    let shown: String = pages.iter().map(|(_, t)| t.as_str()).collect();
    for e in std::fs::read_dir(root.join("reports/figures")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".png") || name.ends_with(".gif") {
            assert!(
                shown.contains(&format!("figures/{name})")),
                "reports/figures/{name} is embedded in no report page"
            );
        }
    }
}
