//! Nothing lost: every writer leaves the previous outputs as they were when it fails or
//! is killed part way, and a bad input never touches them.

mod common;

use common::loadplan;
use loadplan_testkit::{self as tk, TempDir};
use std::path::Path;
use std::process::Command;

/// The files of a folder with their bytes, by name; `report.json` without its timings
/// (the one part that measures the machine).
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let mut bytes = std::fs::read(e.path()).unwrap();
            if name == "report.json" {
                let mut report: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                report.as_object_mut().unwrap().remove("timings_ms");
                bytes = report.to_string().into_bytes();
            }
            (name, bytes)
        })
        .collect();
    files.sort();
    files
}

fn plan(out: &Path, dt: &str) {
    loadplan(&["plan", "--out", out.to_str().unwrap(), "--dt", dt]).expect_code(0);
}

#[test]
fn a_plan_killed_at_any_moment_leaves_the_previous_outputs_or_the_new_ones_whole() {
    let dir = TempDir::new("plan-killed");
    // Two complete sets that differ in every sampled file (the CSV and the plots).
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    plan(&a, "0.004");
    plan(&b, "0.02");
    let (set_a, set_b) = (snapshot(&a), snapshot(&b));
    assert_ne!(set_a, set_b);
    let out = dir.path().join("out");
    let whole = std::time::Instant::now();
    plan(&out, "0.004");
    // Kills spread over three times what a whole run takes here (other tests load the
    // machine as well).
    let span = 3.0 * whole.elapsed().as_secs_f64();
    let mut rng = tk::TestRng::new(11);
    let mut seen_new = false;
    for round in 0..16 {
        let dt = if round % 2 == 0 { "0.02" } else { "0.004" };
        let mut child = Command::new(env!("CARGO_BIN_EXE_loadplan"))
            .args(["plan", "--out", out.to_str().unwrap(), "--dt", dt])
            .current_dir(tk::workspace_root())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_secs_f64(rng.unit() * span));
        let _ = child.kill();
        let _ = child.wait();
        let now = snapshot(&out);
        assert!(
            now == set_a || now == set_b,
            "round {round}: the output folder mixes two runs: {:?}",
            now.iter().map(|(n, _)| n).collect::<Vec<_>>()
        );
        seen_new |= now == set_b;
    }
    // The kills landed on both sides of the swap at least once in 16 tries (the delays
    // span three runs).
    assert!(seen_new, "no killed run got as far as its swap");
    // A complete run clears what killed runs left beside the folder.
    plan(&out, "0.004");
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("staging"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_bad_task_never_touches_an_earlier_plan() {
    let dir = TempDir::new("plan-kept");
    let out = dir.path().join("out");
    plan(&out, "0.004");
    let before = snapshot(&out);
    let task = dir.write("bad.toml", "name = \"bad\"\nrobot = \"nowhere.urdf\"\n");
    loadplan(&[
        "plan",
        task.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(2);
    assert_eq!(snapshot(&out), before);
}

#[test]
fn plan_refuses_an_output_folder_that_holds_other_files() {
    let dir = TempDir::new("plan-foreign");
    let out = dir.path().join("mine");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "keep me").unwrap();
    let run = loadplan(&["plan", "--out", out.to_str().unwrap()]).expect_code(2);
    assert!(run.stderr.contains("thesis.tex"), "{}", run.stderr);
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "keep me"
    );
}

#[test]
fn fit_writes_both_of_its_files_or_neither() {
    let dir = TempDir::new("fit-both");
    let points = tk::workspace_root().join("docs/table1.csv");
    let csv = dir.write("q.csv", "the previous samples");
    let blocked = dir.write("blocked", "a file where a folder is needed");
    let json = blocked.join("q.json");
    let run = loadplan(&[
        "fit",
        "--points",
        points.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
        "--trajectory",
        json.to_str().unwrap(),
    ])
    .expect_code(2);
    assert!(run.stderr.contains("blocked"), "{}", run.stderr);
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap(),
        "the previous samples"
    );
}

#[test]
fn compare_replaces_its_folder_whole_or_not_at_all() {
    let dir = TempDir::new("compare-kept");
    let out = dir.path().join("cmp");
    loadplan(&["compare", "--out", out.to_str().unwrap()]).expect_code(0);
    let before = snapshot(&out);
    // A bad points file: the folder is left as it was.
    let bad = dir.write("bad.csv", "t,j1\n0,0\n0,1\n");
    loadplan(&[
        "compare",
        "--points",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .expect_code(2);
    assert_eq!(snapshot(&out), before);
}

#[test]
fn regress_junit_to_a_path_that_cannot_be_written_exits_2() {
    let dir = TempDir::new("junit-blocked");
    let blocked = dir.write("blocked", "a file");
    let run = loadplan(&[
        "regress",
        "--only",
        "loader6_unreachable",
        "--junit",
        blocked.join("r.xml").to_str().unwrap(),
    ])
    .expect_code(2);
    assert!(run.stderr.contains("blocked"), "{}", run.stderr);
}
