//! The `ur5` command.
fn main() {}
