//! `batch` on all cores (issue 36): the same rows, lines and files whatever the thread count.

use super::{fsim, recordings};

/// `batch` over the shared manifest on `threads` threads, writing `out` (its extension
/// chooses CSV or JSON): stdout, stderr and the file's bytes.
fn batch_on(test: &str, threads: &str, out: &std::path::Path) -> (String, String, Vec<u8>) {
    let manifest = recordings(test).join("manifest.csv");
    let o = fsim(&[
        "batch",
        manifest.to_str().unwrap(),
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "--threads {threads}: {stderr}");
    let stdout = String::from_utf8_lossy(&o.stdout).replace(out.to_str().unwrap(), "OUT");
    (stdout, stderr, std::fs::read(out).unwrap())
}

#[test]
#[cfg_attr(
    no_shared_recordings,
    ignore = "needs ../shared/recordings (see recordings() in main.rs)"
)]
fn batch_on_two_threads_is_byte_identical_to_one() {
    let test = "batch_on_two_threads_is_byte_identical_to_one";
    let dir = tempfile::tempdir().unwrap();
    for ext in ["csv", "json"] {
        let one = batch_on(test, "1", &dir.path().join(format!("one.{ext}")));
        let two = batch_on(test, "2", &dir.path().join(format!("two.{ext}")));
        assert!(
            one.2 == two.2,
            "{ext}: --threads 2 differs from --threads 1:\n{}\n---\n{}",
            String::from_utf8_lossy(&one.2),
            String::from_utf8_lossy(&two.2)
        );
        // The lines printed too: in manifest order, the same text.
        assert_eq!(one.0, two.0, "{ext}: stdout");
        let rows = one.0.lines().filter(|l| l.contains(".mat")).count();
        assert_eq!(rows, 45, "{}", one.0);
        // The throughput line (stderr: it is the only output that depends on the run).
        for (threads, stderr) in [("1", &one.1), ("2", &two.1)] {
            assert!(
                stderr.contains("45 rows, ")
                    && stderr.contains(&format!("on {threads} thread"))
                    && stderr.contains("rows/s")
                    && stderr.contains("Msamples/s"),
                "--threads {threads}: {stderr}"
            );
        }
    }
}

#[test]
fn bad_thread_counts_are_usage_errors() {
    for bad in ["0", "many"] {
        let o = fsim(&["batch", "nowhere.csv", "--threads", bad]);
        assert_eq!(o.status.code(), Some(2), "--threads {bad}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains("--threads"), "--threads {bad}: {stderr}");
    }
}

#[test]
fn quiet_prints_no_row_lines_and_no_throughput() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.csv");
    let root = super::root();
    std::fs::write(
        &m,
        format!(
            "path,table,speed_hz,radial_load_n\n{},{},3,1200\n",
            root.join(super::SAMPLE).display(),
            root.join(super::NU1007).display()
        ),
    )
    .unwrap();
    let o = fsim(&["batch", m.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.starts_with("summary: "), "{stdout}");
    assert!(!stdout.contains(".wav"), "{stdout}");
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Without --quiet: the row's line and the throughput on stderr.
    let o = fsim(&["batch", m.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains(".wav"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("1 row, ") && stderr.contains("samples/s"),
        "{stderr}"
    );
}
