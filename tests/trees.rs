//! The repository's own mission trees: every tree file passes `sparta check`, and every tree
//! test in `trees/tests/` passes.

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn yaml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> =
        std::fs::read_dir(dir).expect("readable folder").flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            yaml_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "yaml") {
            out.push(p);
        }
    }
}

fn files(under: &str) -> Vec<PathBuf> {
    let mut v = vec![];
    yaml_files(&repo().join(under), &mut v);
    v
}

#[test]
fn every_shipped_tree_passes_check() {
    let registry = sparta_engine::default_registry();
    let trees: Vec<PathBuf> =
        files("trees").into_iter().filter(|p| !p.starts_with(repo().join("trees/tests"))).collect();
    assert!(trees.len() >= 2, "found {trees:?}");
    for path in trees {
        if let Err(ds) = sparta_engine::tree::check_file(&path, &registry) {
            let msgs: Vec<String> = ds.iter().map(|d| d.headline()).collect();
            panic!("{} does not pass check:\n{}", path.display(), msgs.join("\n"));
        }
    }
}

#[test]
fn every_tree_test_passes() {
    let registry = sparta_engine::default_registry();
    let tests = files("trees/tests");
    assert!(!tests.is_empty());
    let mut ran = 0;
    for path in tests {
        let file = match sparta_engine::testing::load(&path, &registry) {
            Ok(f) => f,
            Err(ds) => panic!(
                "{}: {}",
                path.display(),
                ds.iter().map(|d| d.headline()).collect::<Vec<_>>().join("\n")
            ),
        };
        for r in file.run() {
            ran += 1;
            assert!(r.passed(), "{}::{} failed:\n{}", path.display(), r.name, r.failures.join("\n"));
        }
    }
    assert!(ran >= 5, "only {ran} tree tests ran");
}
