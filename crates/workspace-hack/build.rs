//! Present so that the `[build-dependencies]` of this crate (host features) take part in the
//! build; it does nothing.
fn main() {}
