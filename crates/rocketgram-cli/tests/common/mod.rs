//! What the binary's tests share: where the real catalogue is.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The real catalogue: `$ROCKETGRAM_CATALOG`, else `shared/catalog/thrustcurve.org` beside
/// the repository (as the test kit finds it).
pub fn catalog() -> PathBuf {
    std::env::var_os("ROCKETGRAM_CATALOG").map_or_else(
        || {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .ancestors()
                .nth(3)
                .expect("the repository has a parent folder")
                .join("shared/catalog/thrustcurve.org")
        },
        PathBuf::from,
    )
}
