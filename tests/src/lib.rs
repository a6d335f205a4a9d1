//! Tests only; see the `it` test target.
