//! docs/contract.md is complete enough to implement from: every function id of the registry
//! has its section (`### `id``) with its formula and its reference, and no section names an
//! id the registry does not have.

use monodepth_repro::conformance::registry::all_functions;

/// The sections of `text` headed `### `id``: (id, body up to the next heading).
fn sections(text: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("### `") {
            let id = rest.trim_end().trim_end_matches('`').to_string();
            out.push((id, String::new()));
        } else if line.starts_with("## ") || line.starts_with("### ") {
            out.push((String::new(), String::new()));
        } else if let Some((_, body)) = out.last_mut() {
            body.push_str(line);
            body.push('\n');
        }
    }
    out.into_iter().filter(|(id, _)| !id.is_empty()).collect()
}

#[test]
fn every_function_id_has_its_formula_and_reference_in_the_contract() {
    let text =
        std::fs::read_to_string(crate::common::repo_root().join("docs/contract.md")).unwrap();
    let sections = sections(&text);
    let mut problems = Vec::new();
    for spec in all_functions() {
        match sections.iter().find(|(id, _)| id == spec.id) {
            None => problems.push(format!("{}: no `### `{}`` section", spec.id, spec.id)),
            Some((_, body)) => {
                for part in ["**Formula**", "**Reference**", "**Params**"] {
                    if !body.contains(part) {
                        problems.push(format!("{}: its section has no {part}", spec.id));
                    }
                }
            }
        }
    }
    for (id, _) in &sections {
        if !all_functions().iter().any(|f| f.id == id) {
            problems.push(format!("a section names `{id}`, which is not a function id"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_section_reader_finds_what_it_checks() {
    let text = "## A\n### `f`\n- **Formula**: x\n### `g`\ntext\n## B\nafter\n";
    let found = sections(text);
    assert_eq!(found.len(), 2);
    assert_eq!(found[0], ("f".to_string(), "- **Formula**: x\n".to_string()));
    assert_eq!(found[1], ("g".to_string(), "text\n".to_string()));
}
