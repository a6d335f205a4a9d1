//! What runs the command line: the plain `rocketgram` binary ([`Binary`]) or the Python
//! package's `rocketgram` command, whose host (in the bindings) draws the commands that draw
//! (PDF pages with matplotlib, web sites). The command line is the same in both; only [`Host::draw`] differs.

use std::process::ExitCode;

use serde::Serialize;

/// An exit status: 0 done, 1 failure, 2 bad usage (clap's), 130 stopped by SIGINT (Ctrl-C),
/// 143 stopped by SIGTERM (the shell's `128 + signal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// 0: done.
    Success,
    /// 1: a failure, reported on stderr.
    Failure,
    /// 2: bad usage, reported by clap.
    Usage,
    /// 130: stopped by SIGINT (Ctrl-C), nothing left half-written.
    Interrupted,
    /// 143: stopped by SIGTERM, nothing left half-written.
    Terminated,
}

impl Exit {
    /// The process exit code.
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Self::Success => 0,
            Self::Failure => 1,
            Self::Usage => 2,
            Self::Interrupted => 130,
            Self::Terminated => 143,
        }
    }

    /// [`Exit::Success`] for 0, [`Exit::Usage`] for 2, [`Exit::Interrupted`] for 130,
    /// [`Exit::Terminated`] for 143, [`Exit::Failure`] otherwise.
    #[must_use]
    pub fn from_code(code: i64) -> Self {
        match code {
            0 => Self::Success,
            2 => Self::Usage,
            130 => Self::Interrupted,
            143 => Self::Terminated,
            _ => Self::Failure,
        }
    }

    /// The worse of two statuses (a failure anywhere fails the command).
    #[must_use]
    pub fn and(self, other: Self) -> Self {
        if self == Self::Success { other } else { self }
    }
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> Self {
        Self::from(e.code())
    }
}

/// A command drawn by the Python package: its name (the clap subcommand) and its parsed
/// arguments as a JSON object keyed by the clap argument ids.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// The subcommand, e.g. `render`.
    pub command: &'static str,
    /// The arguments.
    pub args: serde_json::Value,
}

impl Drawing {
    /// The drawing `command` with the arguments `args` (a struct serialising to an object).
    ///
    /// # Errors
    /// If `args` cannot be serialised (a path that is not UTF-8).
    pub fn new(command: &'static str, args: &impl Serialize) -> anyhow::Result<Self> {
        Ok(Self {
            command,
            args: serde_json::to_value(args)?,
        })
    }
}

/// What the command line runs in.
pub trait Host {
    /// Whether this host draws ([`Host::draw`] works); checked before any work.
    fn can_draw(&self) -> bool;

    /// Runs a drawing command and returns its exit status. Flush output before calling: the
    /// host writes to the same stdout.
    ///
    /// # Errors
    /// The host cannot draw ([`Binary`]), or the drawing failed in a way it does not report
    /// itself.
    fn draw(&mut self, drawing: &Drawing) -> anyhow::Result<Exit>;

    /// Starts (`true`) or ends (`false`) a stretch of work that stops cleanly on SIGINT and
    /// SIGTERM ([`crate::interrupt::run_stoppable`]): meanwhile the signals are noted for
    /// [`Host::interrupted`] instead of ending the process. The default does nothing (the
    /// signals keep their usual effect).
    fn catch_signals(&mut self, on: bool) {
        let _ = on;
    }

    /// The signal noted since `catch_signals(true)`, as the status it ends the command with
    /// ([`Exit::Interrupted`], [`Exit::Terminated`]); called on the thread that runs the
    /// command line, every few tens of milliseconds while the work runs.
    fn interrupted(&mut self) -> Option<Exit> {
        None
    }
}

/// Why the plain binary does not draw, and what to do.
pub const NEEDS_PYTHON: &str = "drawing (PDF pages with matplotlib, web sites) runs in the Python \
     package: `pip install 'rocketgram[plot]'` installs the same `rocketgram` command with \
     drawing (also `python3 -m rocketgram`)";

/// The plain binary: every command except the drawing ones.
#[derive(Debug, Clone, Copy, Default)]
pub struct Binary;

impl Host for Binary {
    fn can_draw(&self) -> bool {
        false
    }

    fn draw(&mut self, drawing: &Drawing) -> anyhow::Result<Exit> {
        anyhow::bail!("`rocketgram {}`: {NEEDS_PYTHON}", drawing.command)
    }

    fn catch_signals(&mut self, on: bool) {
        crate::interrupt::catch_process_signals(on);
    }

    fn interrupted(&mut self) -> Option<Exit> {
        crate::interrupt::process_signal()
    }
}

/// An error the host reports itself (a Python exception it raises once the command line
/// returns): [`crate::main_with`] prints nothing for it.
#[derive(Debug, thiserror::Error)]
#[error("the command was stopped by an exception of the host")]
pub struct HostError;
