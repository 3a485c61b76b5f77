//! What the end-to-end tests of the `ur5` binary share: running it and reading what it printed.

// Each test binary uses a part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The `ur5` binary with one subcommand (`""` for none: the arguments then name it).
pub struct Program(pub &'static str);

impl Program {
    /// Runs it with `args` in `dir`, standard input closed.
    pub fn run_in(&self, dir: &Path, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_ur5"))
            .args(Some(self.0).filter(|s| !s.is_empty()))
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .output()
            .expect("the ur5 binary runs")
    }

    /// Runs it with `args` in [`Program::scratch`].
    pub fn run(&self, args: &[&str]) -> Output {
        self.run_in(&self.scratch(), args)
    }

    /// A scratch directory of this test process and subcommand, where the runs write their
    /// files.
    pub fn scratch(&self) -> PathBuf {
        let name = match self.0 {
            "" => format!("ur5-{}", std::process::id()),
            subcommand => format!("ur5-{subcommand}-{}", std::process::id()),
        };
        let dir = std::env::temp_dir().join(name);
        std::fs::create_dir_all(&dir).expect("a scratch directory");
        dir
    }
}

/// Bytes that must be UTF-8, as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8")
}

/// What a run printed on standard output.
pub fn stdout(o: &Output) -> String {
    text(&o.stdout)
}

/// What a run printed on standard error.
pub fn stderr(o: &Output) -> String {
    text(&o.stderr)
}
