//! emss-sim: the emulated Create as a native program.
//!
//! Subcommands live one per file in `src/bin/emss_sim/` (a folder without `main.rs`, so Cargo does not
//! take it for another binary) and each exposes `pub fn main(args: &[String]) -> i32`:
//! - `stdio` (`emss_sim/stdio.rs`): OI bytes on stdin, the robot's bytes on stdout, in real time.
//! - `run` (`emss_sim/run.rs`): tasks against the emulator faster than real time.
//!
//! Every input error, in either subcommand, is a message on stderr and exit code 2.

#[path = "emss_sim/stdio.rs"]
mod stdio;
#[path = "emss_sim/run.rs"]
mod run;

const USAGE: &str = "usage: emss-sim <subcommand> [options]\n\
subcommands:\n  \
stdio   serve an emulated Create on stdin/stdout (emss-sim stdio --help)\n  \
run     run one task headless against the emulator (emss-sim run --help)\n";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = match args.first().map(String::as_str) {
        Some("stdio") => stdio::main(&args[1..]),
        Some("run") => run::main(&args[1..]),
        Some("-h") | Some("--help") | Some("help") => {
            // `print!` would panic on a closed stdout.
            use std::io::Write;
            let _ = std::io::stdout().write_all(USAGE.as_bytes());
            0
        }
        Some(other) => {
            eprintln!("emss-sim: unknown subcommand {other:?}\n{USAGE}");
            2
        }
        None => {
            eprint!("{USAGE}");
            2
        }
    };
    std::process::exit(code);
}
