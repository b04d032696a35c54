//! What the tests that talk to `emss-sim stdio` through pipes share: the test room as a PNG file, the
//! child process, a reader thread for its stdout, and a clean shutdown.

#![allow(dead_code)] // each test file uses its own part

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use emss_emulator::physical::test_room_png;

/// The test room written to a temporary PNG (20 mm/px), one file per test thread.
pub fn room_png(tag: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("emss_{tag}_room_{}_{:?}.png", std::process::id(), std::thread::current().id()));
    std::fs::write(&path, test_room_png().expect("encode test room")).expect("write temp map");
    path
}

/// `emss-sim stdio` on `map` at 20 mm/px with `args`, all three pipes open.
pub fn spawn_stdio(map: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_emss-sim"))
        .arg("stdio")
        .args(["--map", map.to_str().unwrap(), "--mm-per-px", "20"])
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn emss-sim")
}

/// Everything the child writes, delivered on a channel so reads can time out.
pub fn reader(child: &mut Child) -> mpsc::Receiver<Vec<u8>> {
    let mut out = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = [0u8; 1024];
        while let Ok(n) = out.read(&mut buf) {
            if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                break;
            }
        }
    });
    rx
}

/// Closes stdin (EOF: the simulator exits), checks the exit status and returns what it logged.
pub fn finish(mut child: Child) -> String {
    drop(child.stdin.take());
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "exit status {status}");
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("emss-sim did not exit after stdin closed");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    err
}
