//! The `rocketgram` binary: parse the arguments, run, print errors as one line.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = rocketgram_cli::Cli::parse();
    let mut stdout = std::io::stdout().lock();
    match rocketgram_cli::run(cli, &mut stdout) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {}", rocketgram_cli::error_line(&err));
            ExitCode::FAILURE
        }
    }
}
