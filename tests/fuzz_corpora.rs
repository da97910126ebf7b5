//! Every fuzz corpus (`fuzz/corpus/TARGET/`, seeded from the repository's own files and
//! grown by the fuzzers, crash inputs included) replayed through the same entry points
//! the fuzz targets call, on stable Rust: no input may panic. (libFuzzer also checks for
//! hangs and memory; here a hang shows as a test that does not finish.)

use loadplan_testkit as tk;

#[test]
fn every_corpus_input_gives_a_value_or_an_error_never_a_panic() {
    let corpus = tk::workspace_root().join("fuzz/corpus");
    for (name, target) in loadplan::fuzz::TARGETS {
        let dir = corpus.join(name);
        let mut inputs: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        inputs.sort();
        assert!(!inputs.is_empty(), "{name}: an empty corpus");
        for input in inputs {
            let data = std::fs::read(&input).unwrap();
            let outcome = std::panic::catch_unwind(|| target(&data));
            assert!(outcome.is_ok(), "{name}: {} panics", input.display());
        }
    }
}

#[test]
fn every_fuzz_target_has_a_corpus_and_a_target_file() {
    let root = tk::workspace_root().join("fuzz");
    for (name, _) in loadplan::fuzz::TARGETS {
        assert!(root.join("corpus").join(name).is_dir(), "{name}: no corpus");
        assert!(
            root.join("fuzz_targets")
                .join(format!("{name}.rs"))
                .is_file(),
            "{name}: no fuzz target"
        );
    }
}
