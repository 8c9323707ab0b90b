//! Every folder's module map names every module: each `mod.rs` (and `lib.rs`) links, in its
//! `//!` documentation, each public module it declares (`` [`name`] `` or `` [`name::item`] ``)
//! and names each private one (`` `name` ``, which rustdoc cannot link), so a newcomer finds
//! every file of a folder from its map.

use crate::common::repo_root;

/// The modules `text` declares (`pub mod name;`, `mod name;`) that its `//!` documentation does
/// not link, as `path: name` lines.
fn unmapped_modules(path: &str, text: &str) -> Vec<String> {
    let doc: String = text
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("//!"))
        .collect::<Vec<_>>()
        .join("\n");
    text.lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let (public, l) = match l.strip_prefix("pub ") {
                Some(rest) => (true, rest),
                None => (false, l),
            };
            Some((public, l.strip_prefix("mod ")?.strip_suffix(';')?.to_string()))
        })
        .filter(|(public, name)| {
            let linked =
                doc.contains(&format!("[`{name}`]")) || doc.contains(&format!("[`{name}::"));
            !linked && (*public || !doc.contains(&format!("`{name}`")))
        })
        .map(|(_, name)| format!("{path}: module `{name}` is not in the map"))
        .collect()
}

/// Every `mod.rs` and `lib.rs` under `src/`, relative to the repository root, sorted.
fn module_files() -> Vec<String> {
    let root = repo_root();
    let mut files = Vec::new();
    let mut dirs = vec![root.join("src")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.file_name().is_some_and(|n| n == "mod.rs" || n == "lib.rs") {
                files.push(path.strip_prefix(&root).unwrap().display().to_string());
            }
        }
    }
    files.sort();
    files
}

#[test]
fn every_module_is_in_its_folders_map() {
    let mut problems = Vec::new();
    for path in module_files() {
        let text = std::fs::read_to_string(repo_root().join(&path)).unwrap();
        problems.extend(unmapped_modules(&path, &text));
    }
    assert!(problems.is_empty(), "modules missing from their maps:\n{}", problems.join("\n"));
}

#[test]
fn the_check_finds_an_unmapped_module() {
    let text = "//! | [`a`] | one |\n//! [`b::Item`] too, `d`, `e`\n\npub mod a;\npub mod b;\nmod c;\nmod d;\npub mod e;\n";
    assert_eq!(
        unmapped_modules("src/x/mod.rs", text),
        [
            "src/x/mod.rs: module `c` is not in the map",
            "src/x/mod.rs: module `e` is not in the map"
        ],
        "a private module unnamed, a public one named but not linked"
    );
    assert!(unmapped_modules("src/x/mod.rs", "//! [`a`]\npub mod a;\n").is_empty());
}
