//! The leaf reference in `trees/README.md` is generated from the leaves' declarations; this
//! test keeps the two from drifting. `SPARTA_BLESS=1` rewrites the section.

use std::path::PathBuf;

const BEGIN: &str = "<!-- leaves:begin -->\n";
const END: &str = "<!-- leaves:end -->";

#[test]
fn trees_readme_leaf_reference_matches_the_declarations() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../trees/README.md");
    let text = std::fs::read_to_string(&path).expect("trees/README.md exists");
    let start = text.find(BEGIN).expect("README has the begin marker") + BEGIN.len();
    let end = text.find(END).expect("README has the end marker");
    let generated = sparta_engine::default_registry().reference_markdown();
    if std::env::var_os("SPARTA_BLESS").is_some() {
        let updated = format!("{}{generated}{}", &text[..start], &text[end..]);
        std::fs::write(&path, updated).expect("write trees/README.md");
        return;
    }
    assert!(
        text[start..end] == generated,
        "trees/README.md's leaf reference is out of date; run `SPARTA_BLESS=1 cargo test -p sparta-engine --test docs`"
    );
}
