//! The documentation's cross-references. Every difference from the paper and the reference
//! implementations is a `### <slug>` heading of `docs/differences.md`, and the code that makes
//! the choice cites it in upper case with the slug in parentheses. Checked both ways: every
//! citation in `src/` (and in `examples/` and `benches/`) names a heading, every heading is
//! cited in `src/`, no slug is defined twice, and the old numbered references (the word
//! "difference" followed by a number) are gone from `src/` and `tests/`. The relative links of
//! README.md, REPRODUCING.md and `docs/*.md` point at files and headings that exist, and
//! REPRODUCING.md links every document in `docs/`.
//!
//! Each check is a function of file contents that returns the problems it found, so the last
//! test can show, on hand-made inputs, that every check reports what it is meant to catch.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::common::repo_root;

/// The citation marker. Spelled in two halves so that this file holds no citation itself.
const MARKER: &str = concat!("DIFF", "ERENCE");
/// The page that defines the slugs.
const DIFFERENCES: &str = "docs/differences.md";

/// A file's path relative to the repository root, and its text.
type File = (String, String);
/// `(line, text)` pairs.
type Lines = Vec<(usize, String)>;

/// Every UTF-8 file under `dir` (relative to the repository root), recursively, sorted by path;
/// with `extension`, only the files with that extension.
fn files_under(dir: &str, extension: Option<&str>) -> Vec<File> {
    fn walk(root: &Path, dir: &Path, extension: Option<&str>, out: &mut Vec<File>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
            .map(|entry| entry.unwrap().path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(root, &path, extension, out);
            } else if extension.is_none_or(|ext| path.extension().is_some_and(|e| e == ext)) {
                let Ok(text) = std::fs::read_to_string(&path) else { continue };
                let relative = path.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.push((relative, text));
            }
        }
    }
    let root = repo_root();
    let mut out = Vec::new();
    walk(&root, &root.join(dir), extension, &mut out);
    out
}

fn read(path: &str) -> String {
    std::fs::read_to_string(repo_root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn line_of(text: &str, byte: usize) -> usize {
    text[..byte].matches('\n').count() + 1
}

fn is_slug(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with('-')
        && !s.ends_with('-')
        && !s.contains("--")
        && s.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
}

/// The citations in `text` as `(line, slug)`, and every use of the marker that is not
/// followed by a well-formed `(slug)` as `(line, what follows it)`.
fn citations(text: &str) -> (Lines, Lines) {
    let (mut cited, mut malformed) = (Vec::new(), Vec::new());
    for (at, _) in text.match_indices(MARKER) {
        let rest = &text[at + MARKER.len()..];
        let slug = rest.strip_prefix('(').and_then(|r| r.split_once(')')).map(|(slug, _)| slug);
        match slug {
            Some(slug) if is_slug(slug) => cited.push((line_of(text, at), slug.to_string())),
            _ => malformed.push((line_of(text, at), rest.chars().take(30).collect())),
        }
    }
    (cited, malformed)
}

/// The `### ` headings of the differences page as `(line, slug)`, and the headings that are
/// not slugs.
fn defined_slugs(page: &str) -> (Lines, Vec<String>) {
    let (mut slugs, mut bad) = (Vec::new(), Vec::new());
    for (i, line) in page.lines().enumerate() {
        if let Some(heading) = line.strip_prefix("### ") {
            let heading = heading.trim();
            if is_slug(heading) {
                slugs.push((i + 1, heading.to_string()));
            } else {
                bad.push(format!("line {}: `### {heading}` is not a kebab-case slug", i + 1));
            }
        }
    }
    (slugs, bad)
}

/// Checks (a) and (b): citations in `citing` that name no heading of `page` (or are
/// malformed), and headings of `page` that no file of `must_cite` cites.
fn citation_problems(page: &str, citing: &[File], must_cite: &[File]) -> Vec<String> {
    let (slugs, mut problems) = defined_slugs(page);
    let defined: BTreeSet<&str> = slugs.iter().map(|(_, s)| s.as_str()).collect();
    for (path, text) in citing {
        let (cited, malformed) = citations(text);
        for (line, slug) in cited {
            if !defined.contains(slug.as_str()) {
                problems.push(format!(
                    "{path}:{line}: cites {MARKER}({slug}), which is no `### {slug}` heading of \
                     {DIFFERENCES}"
                ));
            }
        }
        for (line, found) in malformed {
            problems.push(format!(
                "{path}:{line}: expected {MARKER}(<kebab-case slug>), found {MARKER}{found:?}"
            ));
        }
    }
    let cited: BTreeSet<String> =
        must_cite.iter().flat_map(|(_, text)| citations(text).0).map(|(_, s)| s).collect();
    for (line, slug) in &slugs {
        if !cited.contains(slug) {
            problems.push(format!(
                "{DIFFERENCES}:{line}: `### {slug}` is cited nowhere in src/; add \
                 {MARKER}({slug}) to the doc comment of the code that makes the choice"
            ));
        }
    }
    problems
}

/// Check (c): slugs defined more than once.
fn duplicate_slugs(page: &str) -> Vec<String> {
    let mut lines: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for (line, slug) in defined_slugs(page).0 {
        lines.entry(slug).or_default().push(line);
    }
    lines
        .into_iter()
        .filter(|(_, at)| at.len() > 1)
        .map(|(slug, at)| format!("{DIFFERENCES}: `### {slug}` is defined on lines {at:?}"))
        .collect()
}

/// Check (d): the old numbered references, "difference" or "differences" (any case) followed
/// by a number, also across a comment's line break. "difference 2 of 3" counts items and is
/// not a reference.
fn numbered_references(files: &[File]) -> Vec<String> {
    let mut problems = Vec::new();
    for (path, text) in files {
        let words: Vec<(usize, &str)> = text
            .lines()
            .enumerate()
            .flat_map(|(i, line)| line.split_whitespace().map(move |w| (i + 1, w)))
            .filter(|(_, w)| !w.chars().all(|c| "/!*#".contains(c)))
            .collect();
        for (k, &(line, word)) in words.iter().enumerate() {
            let word = word.trim_matches(|c: char| !c.is_ascii_alphanumeric()).to_lowercase();
            let Some(&(_, next)) = words.get(k + 1) else { continue };
            let numbered = next.trim_start_matches('(').starts_with(|c: char| c.is_ascii_digit());
            let counting = words.get(k + 2).is_some_and(|(_, w)| *w == "of");
            if (word == "difference" || word == "differences") && numbered && !counting {
                problems.push(format!(
                    "{path}:{line}: `{} {next}` is a numbered reference; cite \
                     {MARKER}(<slug>) of {DIFFERENCES} instead",
                    words[k].1
                ));
            }
        }
    }
    problems
}

/// GitHub's anchors of the headings of a markdown text (outside code fences).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if fenced || !(1..=6).contains(&hashes) || !line[hashes..].starts_with(' ') {
            continue;
        }
        let anchor: String = line[hashes..]
            .trim()
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let n = seen.entry(anchor.clone()).or_default();
        out.insert(if *n == 0 { anchor.clone() } else { format!("{anchor}-{n}") });
        *n += 1;
    }
    out
}

/// The relative link targets `](target)` of a markdown text (outside code fences), with
/// their lines.
fn link_targets(text: &str) -> Lines {
    let mut out = Vec::new();
    let mut fenced = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        if fenced {
            continue;
        }
        for (at, _) in line.match_indices("](") {
            let Some((target, _)) = line[at + 2..].split_once(')') else { continue };
            if !target.contains("://") && !target.starts_with("mailto:") && !target.is_empty() {
                out.push((i + 1, target.to_string()));
            }
        }
    }
    out
}

/// The links of the markdown `documents` whose file or heading does not exist; `exists`
/// tells whether a path (relative to the repository root) is a file, `text_of` gives a
/// markdown file's text.
fn broken_links(
    documents: &[File],
    exists: &dyn Fn(&str) -> bool,
    text_of: &dyn Fn(&str) -> Option<String>,
) -> Vec<String> {
    let mut problems = Vec::new();
    for (path, text) in documents {
        let dir = Path::new(path).parent().unwrap_or(Path::new(""));
        for (line, target) in link_targets(text) {
            let (file, anchor) = match target.split_once('#') {
                Some((file, anchor)) => (file, Some(anchor)),
                None => (target.as_str(), None),
            };
            let resolved = if file.is_empty() {
                path.clone()
            } else {
                normalise(&dir.join(file).to_string_lossy())
            };
            if !exists(&resolved) {
                problems.push(format!("{path}:{line}: link to {target}: no file {resolved}"));
                continue;
            }
            if let (Some(anchor), Some(linked)) = (anchor, text_of(&resolved))
                && !anchors(&linked).contains(anchor)
            {
                problems.push(format!(
                    "{path}:{line}: link to {target}: {resolved} has no heading #{anchor}"
                ));
            }
        }
    }
    problems
}

/// `a/b/../c` -> `a/c`, `./a` -> `a`.
fn normalise(path: &str) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            part => parts.push(part),
        }
    }
    parts.join("/")
}

fn documents() -> Vec<File> {
    let mut docs = vec![
        ("README.md".to_string(), read("README.md")),
        ("REPRODUCING.md".to_string(), read("REPRODUCING.md")),
    ];
    docs.extend(files_under("docs", Some("md")));
    docs
}

fn assert_none(problems: Vec<String>, what: &str) {
    assert!(problems.is_empty(), "{what}:\n{}", problems.join("\n"));
}

#[test]
fn every_citation_names_a_difference_and_every_difference_is_cited_in_src() {
    let src = files_under("src", Some("rs"));
    let mut citing = src.clone();
    citing.extend(files_under("examples", Some("rs")));
    citing.extend(files_under("benches", Some("rs")));
    let page = read(DIFFERENCES);
    assert!(defined_slugs(&page).0.len() >= 43, "the differences page lost its entries");
    assert_none(citation_problems(&page, &citing, &src), "difference citations");
}

#[test]
fn no_slug_is_defined_twice() {
    assert_none(duplicate_slugs(&read(DIFFERENCES)), "slugs defined twice");
}

#[test]
fn no_numbered_difference_reference_is_left_in_src_or_tests() {
    let mut files = files_under("src", None);
    files.extend(files_under("tests", None));
    assert_none(numbered_references(&files), "old-style references");
}

#[test]
fn the_documents_links_resolve_and_reproducing_links_every_document() {
    let root = repo_root();
    let exists = |path: &str| root.join(path).is_file();
    let text_of = |path: &str| {
        path.ends_with(".md").then(|| std::fs::read_to_string(root.join(path)).ok()).flatten()
    };
    let docs = documents();
    assert_none(broken_links(&docs, &exists, &text_of), "broken links");
    let reproducing = read("REPRODUCING.md");
    let linked: BTreeSet<String> = link_targets(&reproducing).into_iter().map(|(_, t)| t).collect();
    let unlinked: Vec<String> = files_under("docs", Some("md"))
        .into_iter()
        .map(|(path, _)| path)
        .filter(|path| !linked.contains(path))
        .map(|path| format!("REPRODUCING.md does not link {path} in its contents"))
        .collect();
    assert_none(unlinked, "documents missing from REPRODUCING.md");
}

/// Every check above, on hand-made inputs that break what it checks.
#[test]
fn the_checks_report_what_they_check() {
    let cite = |slug: &str| format!("/// Chosen here ({MARKER}({slug})).\n");
    let page = "# Differences\n\n### first-choice\ntext\n\n### second-choice\ntext\n";
    let file = |path: &str, text: String| (path.to_string(), text);
    let good = [file("src/a.rs", cite("first-choice") + &cite("second-choice"))];
    assert!(citation_problems(page, &good, &good).is_empty());

    // (a) an unknown slug, and a marker without a slug.
    let unknown = [file("src/a.rs", cite("first-choice") + &cite("second-choice") + &cite("gone"))];
    let problems = citation_problems(page, &unknown, &unknown);
    assert!(problems.len() == 1 && problems[0].contains("src/a.rs:3: cites"), "{problems:?}");
    let bare = [file("src/b.rs", format!("{}// {MARKER}: no slug\n", good[0].1))];
    let problems = citation_problems(page, &bare, &bare);
    assert!(problems.len() == 1 && problems[0].contains("src/b.rs:3: expected"), "{problems:?}");
    // (b) a heading cited nowhere in src/ (a citation elsewhere does not count).
    let only_first = [file("src/a.rs", cite("first-choice"))];
    let elsewhere = [file("examples/e.rs", cite("second-choice"))];
    let problems = citation_problems(page, &elsewhere, &only_first);
    assert!(
        problems.len() == 1 && problems[0].contains("`### second-choice` is cited nowhere"),
        "{problems:?}"
    );
    assert!(!citation_problems("### Not A Slug\n", &[], &[]).is_empty());

    // (c) a slug defined twice.
    let twice = format!("{page}\n### first-choice\nagain\n");
    let problems = duplicate_slugs(&twice);
    assert!(problems.len() == 1 && problems[0].contains("[3, 9]"), "{problems:?}");
    assert!(duplicate_slugs(page).is_empty());

    // (d) numbered references, on one line or across a comment's line break; counting is not
    // a reference.
    let word = "Difference";
    let old = [
        file("src/x.rs", format!("/// see REPRODUCING.md, {word} 29.\n")),
        file("src/y.rs", format!("/// as in\n/// {}s\n/// 33 and 34\n", word.to_lowercase())),
        file("tests/z.rs", format!("// ({} 41)\n", word.to_uppercase())),
        file("src/ok.rs", format!("// NaN at {} 2 of 3; central {word} {{x}}\n", word)),
    ];
    let problems = numbered_references(&old);
    assert_eq!(problems.len(), 3, "{problems:?}");
    for (problem, at) in problems.iter().zip(["src/x.rs:1", "src/y.rs:2", "tests/z.rs:1"]) {
        assert!(problem.starts_with(at), "{problem} at {at}");
    }

    // (e) links to a missing file and to a missing heading; anchors as GitHub makes them.
    let docs = [file(
        "docs/a.md",
        "# A\n## Where a step's time goes (mini, M3)\n[ok](#where-a-steps-time-goes-mini-m3) \
         [up](../README.md) [no](missing.md) [bad](#nowhere) [b](b.md#two-1)\n"
            .to_string(),
    )];
    let exists = |path: &str| ["docs/a.md", "docs/b.md", "README.md"].contains(&path);
    let text_of = |path: &str| match path {
        "docs/a.md" => Some(docs[0].1.clone()),
        "docs/b.md" => Some("## Two\n## Two\n".to_string()),
        _ => None,
    };
    let problems = broken_links(&docs, &exists, &text_of);
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(problems[0].contains("no file docs/missing.md"), "{problems:?}");
    assert!(problems[1].contains("no heading #nowhere"), "{problems:?}");
}

/// Every figure under docs/ is shown by a page: a PNG that nothing links is a leftover of an
/// older record (report writes only the figures its sections link).
#[test]
fn every_png_under_docs_is_linked_from_a_page() {
    let pages: Vec<String> = documents().into_iter().map(|(_, text)| text).collect();
    let unlinked: Vec<String> = std::fs::read_dir(repo_root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".png"))
        .filter(|name| !pages.iter().any(|page| page.contains(&format!("{name})"))))
        .map(|name| format!("docs/{name} is linked from no page"))
        .collect();
    assert_none(unlinked, "figures nothing shows");
}

/// The Findings of REPRODUCING.md as its bullets: each entry from a line starting `- ` to the
/// next bullet, blank line or heading.
fn findings_bullets(text: &str) -> Vec<String> {
    let start = text.find("## Findings (mini profile)").expect("a Findings section");
    let section = &text[start..];
    let end = section[3..].find("\n## ").map_or(section.len(), |i| i + 3);
    let mut bullets: Vec<String> = Vec::new();
    let mut open = false;
    for line in section[..end].lines() {
        if let Some(rest) = line.strip_prefix("- ") {
            bullets.push(rest.to_string());
            open = true;
        } else if line.trim().is_empty() || line.starts_with('#') {
            open = false;
        } else if open && let Some(last) = bullets.last_mut() {
            last.push(' ');
            last.push_str(line.trim());
        }
    }
    bullets
}

/// REPRODUCING.md's Findings stay readable: every entry at most 150 words, no Rust names,
/// and every run group it names in backticks is a folder of committed records (so it speaks
/// of records that exist, not of configurations that are gone).
#[test]
fn the_findings_are_short_entries_about_recorded_groups() {
    let text = read("REPRODUCING.md");
    let bullets = findings_bullets(&text);
    assert!(bullets.len() >= 5, "{} bullets", bullets.len());
    let mut problems = Vec::new();
    for (i, bullet) in bullets.iter().enumerate() {
        let words = bullet.split_whitespace().count();
        if words > 150 {
            problems.push(format!("finding {} has {words} words (at most 150)", i + 1));
        }
        for name in ["Inconclusive", "EffectBeyondMargin", "SameDirection", "Unresolved"] {
            if bullet.contains(name) {
                problems.push(format!("finding {} prints the Rust name {name}", i + 1));
            }
        }
        for group in bullet.split('`').skip(1).step_by(2) {
            let looks_like_group = group.starts_with("mini") || group.starts_with("smoke");
            if looks_like_group
                && !group.contains('/')
                && !repo_root().join("results").join(group).is_dir()
            {
                problems.push(format!(
                    "finding {} names the group `{group}`, which has no records",
                    i + 1
                ));
            }
        }
    }
    assert_none(problems, "findings");
}

#[test]
fn the_findings_reader_splits_bullets() {
    let text = "## Findings (mini profile)\nintro\n\n- **a** one\n  two\n- b\n\nafter\n## Results\n- not\n";
    assert_eq!(findings_bullets(text), vec!["**a** one two".to_string(), "b".to_string()]);
}
