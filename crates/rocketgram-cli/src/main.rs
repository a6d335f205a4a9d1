//! The `rocketgram` binary: the command line without the drawing commands (those need the
//! Python package, whose `rocketgram` command is the same command line with them).

use std::process::ExitCode;

fn main() -> ExitCode {
    rocketgram_cli::main_with(std::env::args_os(), &mut rocketgram_cli::Binary).into()
}
