//! The delay field of RASP and RockSim files. (Owned by the parser work; stub.)

use rocketgram_core::Delays;

/// Interprets a delay field (`6-10-14`, `P`, `4,7`, `1000`, ...).
#[must_use]
pub fn parse_delays(_raw: &str) -> Delays {
    Delays::default()
}
