//! `hmauv`: run scenarios, inspect vehicles, compare runs, list the bundled
//! scenarios, write the input files' schemas. The command line is the
//! library's `cli` module; this binary only calls it.

fn main() -> std::process::ExitCode {
    hmauv_scenarios::cli_main()
}
