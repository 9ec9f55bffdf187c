//! Helpers shared by the `reliability_*` test files: CLI driving, synthetic datasets,
//! directory snapshots.
#![allow(dead_code)]

pub mod hug;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use benchmarks::cli::{error_line, run_args};

/// `s` as an owned argument.
pub fn s(p: &Path) -> String {
    p.to_str().expect("utf-8 path").to_string()
}

/// Runs `hugbench <args>` in-process, expecting failure; returns the one-line error
/// the binary would print for it.
pub fn cli_err(args: &[&str]) -> String {
    let mut all = vec!["hugbench"];
    all.extend_from_slice(args);
    let err = match run_args(all) {
        Ok(()) => panic!("hugbench {args:?} succeeded on bad input"),
        Err(e) => e,
    };
    // The command name, as the binary prints it: the first word not a flag or a
    // global flag's value.
    let mut cmd = "?";
    let mut i = 0;
    while i < args.len() {
        match args[i] {
            "--config" | "--seed" | "--jobs" => i += 2,
            a if a.starts_with('-') => i += 1,
            a => {
                cmd = a;
                break;
            }
        }
    }
    let line = error_line(cmd, &err);
    println!("{args:?} -> {line}");
    line
}

/// Runs `hugbench <args>` in-process, expecting success.
pub fn cli_ok(args: &[&str]) {
    let mut all = vec!["hugbench"];
    all.extend_from_slice(args);
    if let Err(e) = run_args(all) {
        panic!("hugbench {args:?}: {}", error_line("?", &e));
    }
}

/// Writes a synthetic hug-like dataset (the quick preset's `--synthetic` fixture) of
/// `n` demos into `dir`.
pub fn synthetic_dataset(dir: &Path, seed: u64, n: usize) {
    let ds = benchmarks::offline::fixture::synthetic_dataset(seed, n, (40, 60)).expect("fixture");
    benchmarks::dataset::write_dataset(dir, &ds).expect("write dataset");
}

/// Every file under `dir` (relative path → bytes), sorted.
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        let mut entries: Vec<_> = std::fs::read_dir(d)
            .expect("read dir")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).expect("prefix").to_path_buf();
                out.insert(rel, std::fs::read(&p).expect("read file"));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Copies the tree `from` to `to`.
pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for (rel, bytes) in snapshot(from) {
        let p = to.join(rel);
        std::fs::create_dir_all(p.parent().expect("parent")).expect("mkdir");
        std::fs::write(p, bytes).expect("write");
    }
}

/// Asserts that `out` was not created, or holds no files (nothing half-written).
pub fn assert_nothing_written(out: &Path) {
    if out.exists() {
        let files = snapshot(out);
        assert!(
            files.is_empty(),
            "files left in {}: {:?}",
            out.display(),
            files.keys().collect::<Vec<_>>()
        );
    }
}
