//! `loadplan regress` on a library of 100 generated cases (the project's regression
//! cases, loader6 and the shared arms, copied round-robin with their paths made
//! absolute), serial (`--jobs 1`) against `--jobs 2`, each a fresh process (so each
//! builds its meshes once), the fastest of three runs. The outputs must agree but for
//! their times.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Copies the case folder `from` to `to`, making every relative path in its task file
/// that names an existing file absolute.
fn copy_case(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let text = std::fs::read_to_string(entry.path()).unwrap();
        let text = if entry.file_name() == "task.toml" {
            text.lines()
                .map(|line| {
                    let Some((key, value)) = line.split_once("= \"") else {
                        return line.to_string();
                    };
                    let Some(rel) = value.strip_suffix('"') else {
                        return line.to_string();
                    };
                    let resolved = from.join(rel);
                    if !rel.starts_with('/') && resolved.is_file() {
                        format!("{key}= \"{}\"", resolved.canonicalize().unwrap().display())
                    } else {
                        line.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
        } else {
            text
        };
        std::fs::write(to.join(entry.file_name()), text).unwrap();
    }
}

fn main() {
    let root = loadplan_testkit::workspace_root();
    let shared = root.join("../shared/robots").is_dir();
    let mut originals: Vec<_> = std::fs::read_dir(root.join("tests/regress"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            shared
                || p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with("loader6")
        })
        .collect();
    originals.sort();
    let dir = loadplan_testkit::TempDir::new("bench-regress");
    for i in 0..100 {
        let from = &originals[i % originals.len()];
        let name = format!(
            "case_{i:03}_{}",
            from.file_name().unwrap().to_string_lossy()
        );
        copy_case(from, &dir.path().join(name));
    }
    let run = |jobs: &str| {
        let mut best = f64::INFINITY;
        let mut out = String::new();
        for _ in 0..3 {
            let start = Instant::now();
            let o = Command::new(env!("CARGO_BIN_EXE_loadplan"))
                .args(["regress", dir.path().to_str().unwrap(), "--jobs", jobs])
                .output()
                .unwrap();
            best = best.min(start.elapsed().as_secs_f64());
            out = String::from_utf8_lossy(&o.stdout).into_owned();
            assert!(o.status.success(), "{out}");
        }
        (best, out)
    };
    let strip = |table: &str| -> Vec<String> {
        table
            .lines()
            .map(|l| {
                l.rsplit_once(' ')
                    .map_or(l, |(a, _)| a)
                    .trim_end()
                    .to_string()
            })
            .collect()
    };
    let (serial, serial_out) = run("1");
    let (parallel, parallel_out) = run("2");
    assert_eq!(
        strip(&serial_out),
        strip(&parallel_out),
        "parallel output differs"
    );
    println!(
        "\nregress on 100 generated cases ({} distinct): serial {serial:.2} s, --jobs 2 {parallel:.2} s ({:.2}x); outputs equal but for times\n",
        originals.len(),
        serial / parallel
    );
}
