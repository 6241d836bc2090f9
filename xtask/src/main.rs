//! Workspace automation: `cargo xtask <task>`.
//!
//! * `report`: regenerates `reports/` (REPORT.md, figures, CSV) — see the
//!   library docs. Every file is written atomically (temporary file in the
//!   same folder, then rename); files of an older report that this one no
//!   longer produces are removed.
//! * `help`: lists the tasks.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: cargo xtask <task>\n\ntasks:\n  report   regenerate reports/ (REPORT.md, figures/*.png|svg, *.csv) from the paper's claims, errata and ablations\n  help     this list";

fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn report() -> Result<(), String> {
    let start = Instant::now();
    let root = xtask::workspace_root();
    let out = root.join("reports");
    println!("xtask report: workspace {}", root.display());
    let progress = |s: &str| println!("  {s}");
    let report = xtask::generate(&root, &progress).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(out.join("figures")).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut changed = 0;
    for f in &report.files {
        let path = out.join(&f.path);
        if std::fs::read(&path).ok().as_deref() == Some(f.bytes.as_slice()) {
            continue;
        }
        write_atomic(&path, &f.bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        changed += 1;
    }
    // Remove stale outputs of an earlier version (only the kinds we write).
    let keep: std::collections::BTreeSet<_> =
        report.files.iter().map(|f| out.join(&f.path)).collect();
    for dir in [out.clone(), out.join("figures")] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            let ours = matches!(
                p.extension().and_then(|x| x.to_str()),
                Some("md" | "csv" | "png" | "svg")
            );
            if ours && p.is_file() && !keep.contains(&p) {
                println!("  removing stale {}", p.display());
                let _ = std::fs::remove_file(&p);
            }
        }
    }
    println!(
        "xtask report: {} files in {} ({changed} changed) in {:.1} s",
        report.files.len(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        None | Some("help") | Some("--help") | Some("-h") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some("report") => match report() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("xtask report: error: {e}");
                ExitCode::FAILURE
            }
        },
        Some(other) => {
            eprintln!("xtask: unknown task `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
