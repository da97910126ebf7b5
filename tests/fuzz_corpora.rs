//! Every fuzz corpus (`fuzz/corpus/TARGET/`: crash inputs and synthetic files, grown by
//! the fuzzers) and the repository's own files that seed it, replayed through the same
//! entry points the fuzz targets call, on stable Rust: no input may panic. (libFuzzer
//! also checks for hangs and memory; here a hang shows as a test that does not finish.)

use loadplan_testkit as tk;
use std::path::{Path, PathBuf};

/// The files under `dir`, recursively, sorted; none when it does not exist.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).into_iter().flatten() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(files(&path));
        } else {
            out.push(path);
        }
    }
    out.sort();
    out
}

#[test]
fn every_corpus_input_and_seed_gives_a_value_or_an_error_never_a_panic() {
    let root = tk::workspace_root();
    for (name, target, seeds) in loadplan::fuzz::TARGETS {
        let mut inputs = files(&root.join("fuzz/corpus").join(name));
        for seed in *seeds {
            let dir = root.join(seed);
            assert!(dir.is_dir(), "{name}: no seed folder {}", dir.display());
            inputs.extend(files(&dir));
        }
        assert!(!inputs.is_empty(), "{name}: no corpus and no seeds");
        for input in inputs {
            let data = std::fs::read(&input).unwrap();
            let outcome = std::panic::catch_unwind(|| target(&data));
            assert!(outcome.is_ok(), "{name}: {} panics", input.display());
        }
    }
}

#[test]
fn every_fuzz_target_has_a_target_file() {
    let root = tk::workspace_root().join("fuzz");
    for (name, _, _) in loadplan::fuzz::TARGETS {
        assert!(
            root.join("fuzz_targets")
                .join(format!("{name}.rs"))
                .is_file(),
            "{name}: no fuzz target"
        );
    }
}
