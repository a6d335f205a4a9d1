//! (stub) Loading the whole shared catalogue.
fn main() {}
