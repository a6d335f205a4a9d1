//! The `rocketgram` binary: parse the arguments, run, print errors as one line.

use std::process::ExitCode;

use clap::Parser;

/// The error and its causes as one line, leaving out a cause whose text the message before it
/// already contains (our error types print their source inline).
fn one_line(err: &anyhow::Error) -> String {
    let mut line = err.to_string();
    for cause in err.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

fn main() -> ExitCode {
    let cli = rocketgram_cli::Cli::parse();
    let mut stdout = std::io::stdout().lock();
    match rocketgram_cli::run(cli, &mut stdout) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {}", one_line(&err));
            ExitCode::FAILURE
        }
    }
}
