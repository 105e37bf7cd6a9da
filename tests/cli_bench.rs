//! `meshshot bench` as a process: a workload filter (and llvmpipe figures) in; exit 0 and a table
//! or JSON with the workload's row out. No timing is checked.

use std::process::{Command, Output};

fn bench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshshot"))
        .arg("bench")
        .args(args)
        .env_remove("MESHSHOT_REFDATA")
        .output()
        .expect("run meshshot")
}

#[test]
fn table_has_the_row_and_the_peer_ratio() {
    let dir = std::env::temp_dir().join(format!("meshshot-cli-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let peer = dir.join("peer.txt");
    std::fs::write(&peer, "# test\ntorus_10k.frame_s=0.0087\n").unwrap();
    let out = bench(&[
        "--only",
        "torus 10k",
        "--repeat",
        "1",
        "--threads",
        "2",
        "--peer",
        peer.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let row = stdout
        .lines()
        .find(|l| l.starts_with("torus 10k "))
        .unwrap_or_else(|| panic!("no torus 10k row in\n{stdout}"));
    assert!(row.contains("10000") && row.contains("1000x1000"), "{row}");
    assert!(row.contains("8.70"), "llvmpipe's 8.70 ms missing: {row}");
    assert!(row.trim_end().ends_with('x'), "no ratio: {row}");
    assert!(!stdout.contains("torus 100k"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn json_and_errors() {
    let file = std::env::temp_dir().join(format!("meshshot-cli-bench-{}.json", std::process::id()));
    let out = bench(&[
        "--only",
        "=torus 10k",
        "--repeat",
        "1",
        "--json",
        "--json-out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.trim_start().starts_with('['), "{stdout}");
    assert!(stdout.contains("\"workload\": \"torus 10k\""), "{stdout}");
    assert!(stdout.contains("\"render\": "), "{stdout}");
    let written = std::fs::read_to_string(&file).unwrap();
    assert!(written.contains("\"workload\": \"torus 10k\""), "{written}");
    let _ = std::fs::remove_file(&file);

    let out = bench(&["--only", "no such workload"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no workload matches"));
}
