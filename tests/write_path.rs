//! The write path under faults (RELIABILITY.md, promise 2): a full disk — injected at byte N
//! and on a real tmpfs —, a signal mid-write, a read-only folder. The old output survives and
//! no temporary file is left.

mod common;
use common::*;
use std::path::Path;
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Mounts a tmpfs of `kib` KiB on a fresh folder, if this process may (root on Linux).
struct Tmpfs(tempfile::TempDir);

impl Tmpfs {
    fn mount(kib: u32) -> Option<Tmpfs> {
        let d = tempfile::tempdir().ok()?;
        let ok = std::process::Command::new("mount")
            .args([
                "-t",
                "tmpfs",
                "-o",
                &format!("size={kib}k"),
                "tmpfs",
                s(d.path()),
            ])
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(Tmpfs(d))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount")
            .arg(self.0.path())
            .status();
    }
}

#[test]
fn class_7_a_full_disk_keeps_the_old_file() {
    let scene = Path::new(ROOT).join("scenes/default.toml");
    // Injected: the writer fails at byte N, for N across the file.
    for at in ["0", "1", "100", "5000"] {
        let (_d, out) = out_dir("png");
        std::fs::write(&out, b"old output").unwrap();
        let out_s = s(&out).to_owned();
        let o = std::process::Command::new(weft_bin())
            .args(["render", s(&scene), "-o", &out_s, "--spp", "1", "-q"])
            .env("WEFT_FAULT_INJECT", format!("write-error-at={at}"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "at {at}: {err}");
        assert!(
            err.contains("No space left on device") && err.lines().count() == 1,
            "{err}"
        );
        assert_eq!(std::fs::read(&out).unwrap(), b"old output");
        assert_eq!(listing(out.parent().unwrap()), ["out.png"]);
    }
    // A real full file system, where this machine lets the test mount one.
    let Some(fs) = Tmpfs::mount(64) else {
        eprintln!("note: cannot mount a tmpfs here; the injected faults above still ran");
        return;
    };
    let out = fs.0.path().join("out.png");
    std::fs::write(&out, b"old output").unwrap();
    let filler = fs.0.path().join("filler");
    let mut f = std::fs::File::create(&filler).unwrap();
    let chunk = vec![0u8; 1024];
    while std::io::Write::write_all(&mut f, &chunk).is_ok() {}
    drop(f);
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&out), "--spp", "1", "-q"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("out.png") && err.lines().count() == 1, "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), b"old output");
    assert_eq!(listing(fs.0.path()), ["filler", "out.png"]);
}

#[test]
fn class_8_a_signal_mid_write_leaves_no_temporary_and_the_old_file() {
    let scene = Path::new(ROOT).join("scenes/default.toml");
    let (d, out) = out_dir("png");
    std::fs::write(&out, b"old output").unwrap();
    let mut child = std::process::Command::new(weft_bin())
        .args(["render", s(&scene), "-o", s(&out), "--spp", "1", "-q"])
        .env("WEFT_FAULT_INJECT", "pause-mid-write=20000")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the temporary file to appear: the write has begun.
    let start = Instant::now();
    while listing(d.path()).len() < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let tmp = listing(d.path())
        .into_iter()
        .find(|n| n != "out.png")
        .unwrap();
    assert!(
        tmp.starts_with(".out.png.") && tmp.ends_with(".tmp"),
        "{tmp}"
    );
    let ok = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(128 + 15));
    assert_eq!(listing(d.path()), ["out.png"], "temporary file left");
    assert_eq!(std::fs::read(&out).unwrap(), b"old output");
    // Synthesis writes through unique temporary names: a user's `out.tmp.png` is not touched.
    let ex = Path::new(ROOT).join("scenes/textures/brick.png");
    let (d, out) = out_dir("png");
    let mine = d.path().join("out.tmp.png");
    std::fs::write(&mine, b"mine").unwrap();
    let (code, _, err) = run_weft(&[
        "synth",
        "tile-blend",
        s(&ex),
        "-o",
        s(&out),
        "--size",
        "32x32",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&mine).unwrap(), b"mine");
    assert_eq!(listing(d.path()), ["out.png", "out.tmp.png"]);
}

#[test]
fn read_only_folders_are_refused_before_work() {
    let Some(fs) = Tmpfs::mount(256) else {
        eprintln!("note: cannot mount a tmpfs here; read-only folders untested");
        return;
    };
    let out = fs.0.path().join("out.png");
    std::fs::write(&out, b"old output").unwrap();
    let remounted = std::process::Command::new("mount")
        .args(["-o", "remount,ro", s(fs.0.path())])
        .status()
        .is_ok_and(|s| s.success());
    assert!(remounted);
    let scene = Path::new(ROOT).join("scenes/cornell.toml");
    weft_bin(); // built (once) before the clock starts
    let t = Instant::now();
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&out), "--spp", "100000"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("out.png") && err.contains("cannot create files"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        t.elapsed() < Duration::from_secs(20),
        "not refused before work"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"old output");
    let ex = Path::new(ROOT).join("scenes/textures/brick.png");
    let (code, _, err) = run_weft(&["synth", "quilt", s(&ex), "-o", s(&out), "--size", "64x64"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("Read-only file system"), "{err}");
}
