//! Fixtures shared by the engine's integration tests.

#![allow(dead_code)] // each test binary uses a different part

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh directory under the system temp dir, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// A new empty directory whose name starts with `sparta-{tag}`.
    pub fn new(tag: &str) -> Self {
        static N: AtomicUsize = AtomicUsize::new(0);
        let nanos =
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let dir = std::env::temp_dir().join(format!(
            "sparta-{tag}-{}-{nanos}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        TempDir(dir)
    }

    /// Write `contents` to `name` inside the directory and return its path.
    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let p = self.0.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).expect("create parent dir");
        }
        std::fs::write(&p, contents).expect("write file");
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Run the `sparta` binary with `args` from the repository root: exit code (−1 when killed by a
/// signal), stdout and stderr.
pub fn sparta_in_repo(args: &[&str]) -> (i32, String, String) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sparta"))
        .args(args)
        .current_dir(root)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Generous limit after which a run of the binary counts as hung (a hang guard, not a timing
/// assertion).
pub const HANG_GUARD: std::time::Duration = std::time::Duration::from_secs(20);

/// Run `sparta check path` under [`HANG_GUARD`] (killed and failed on overrun); returns the exit
/// code, stderr and the time taken. Stderr goes to `stderr_path`, not a pipe, so a long report
/// can never fill a pipe and stall the child.
pub fn check_guarded(
    path: &std::path::Path,
    stderr_path: &std::path::Path,
) -> (Option<i32>, String, std::time::Duration) {
    use std::process::{Command, Stdio};
    let err_file = std::fs::File::create(stderr_path).expect("create stderr file");
    let start = std::time::Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_sparta"))
        .arg("check")
        .arg(path)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::from(err_file))
        .spawn()
        .expect("spawn sparta");
    let status = loop {
        match child.try_wait().expect("wait for sparta") {
            Some(s) => break s,
            None if start.elapsed() > HANG_GUARD => {
                let _ = child.kill();
                let _ = child.wait();
                panic!("`sparta check {}` did not finish within {HANG_GUARD:?} (killed)", path.display());
            }
            None => std::thread::sleep(std::time::Duration::from_millis(5)),
        }
    };
    let elapsed = start.elapsed();
    let stderr = String::from_utf8_lossy(&std::fs::read(stderr_path).expect("read stderr")).into_owned();
    (status.code(), stderr, elapsed)
}
