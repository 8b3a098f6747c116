//! The layering of `kinsym/src`, as ARCHITECTURE.md states it: its codemap lists the modules
//! lowest layer first, and a module's non-test code may name (`crate::…`) only modules listed
//! above it. The test reads the codemap and the sources, so the map cannot drift from the code.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The module names of the codemap, in order: the first `name.rs` or `name/` of each bullet.
fn codemap(architecture: &str) -> Vec<String> {
    let start = architecture.find("## Codemap").expect("ARCHITECTURE.md has a codemap");
    let rest = &architecture[start..];
    let end = rest[2..].find("\n## ").map_or(rest.len(), |i| i + 2);
    let mut names = Vec::new();
    for line in rest[..end].lines() {
        let Some(item) = line.strip_prefix("- `") else { continue };
        let name: String =
            item.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let after = &item[name.len()..];
        let is_module = after.starts_with(".rs`") || after.starts_with("/`");
        if !name.is_empty() && is_module && !names.contains(&name) {
            names.push(name);
        }
    }
    names
}

/// The modules named by `crate::…` paths in `source`, outside comments and `#[cfg(test)]`
/// items (everything from the first `#[cfg(test)]` line on is test code by this crate's
/// convention), including grouped imports `crate::{a, b::c}`.
fn crate_refs(source: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in source.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("#[cfg(test)]") {
            break;
        }
        if trimmed.starts_with("//") {
            continue;
        }
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                // Top-level names of the group, up to its closing brace.
                let mut depth = 0;
                let mut item_start = true;
                for (k, c) in group.char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' if depth == 0 => break,
                        '}' => depth -= 1,
                        ',' if depth == 0 => item_start = true,
                        c if item_start && (c.is_ascii_alphabetic() || c == '_') => {
                            let name: String = group[k..]
                                .chars()
                                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                                .collect();
                            out.insert(name);
                            item_start = false;
                        }
                        _ => {}
                    }
                }
            } else {
                let name: String =
                    rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    out
}

/// The `.rs` files of a module (a file, or a folder searched recursively), without the
/// test-only files (`tests.rs`, `fixtures.rs`, `testkit.rs`).
fn module_files(path: &Path) -> Vec<PathBuf> {
    if path.is_file() {
        return vec![path.to_owned()];
    }
    let mut out = Vec::new();
    let mut stack = vec![path.to_owned()];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).expect("a source folder") {
            let p = entry.expect("an entry").path();
            let file = p.file_name().and_then(|f| f.to_str()).unwrap_or("");
            if p.is_dir() {
                stack.push(p);
            } else if file.ends_with(".rs")
                && !matches!(file, "tests.rs" | "fixtures.rs" | "testkit.rs")
            {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Every violation: modules missing from the map, and references to a module listed below.
fn violations(order: &[String], modules: &[(String, BTreeSet<String>)]) -> Vec<String> {
    let mut out = Vec::new();
    let rank = |name: &str| order.iter().position(|n| n == name);
    for (module, refs) in modules {
        let Some(own) = rank(module) else {
            out.push(format!("{module} is not in ARCHITECTURE.md's codemap"));
            continue;
        };
        for r in refs {
            match rank(r) {
                Some(k) if k > own => out.push(format!(
                    "{module} uses crate::{r}, which the codemap lists below it (layer {k} > {own})"
                )),
                _ => {}
            }
        }
    }
    out
}

#[test]
fn modules_use_only_the_layers_above_them() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let architecture =
        fs::read_to_string(root.join("../ARCHITECTURE.md")).expect("ARCHITECTURE.md at the root");
    let order = codemap(&architecture);
    let src = root.join("src");
    let mut modules = Vec::new();
    for entry in fs::read_dir(&src).expect("kinsym/src") {
        let path = entry.expect("an entry").path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()).map(str::to_owned) else {
            continue;
        };
        if stem == "lib"
            || stem == "bin"
            || !(path.is_dir() || path.extension().is_some_and(|e| e == "rs"))
        {
            continue;
        }
        let mut refs = BTreeSet::new();
        for file in module_files(&path) {
            refs.extend(crate_refs(&fs::read_to_string(&file).expect("a source file")));
        }
        refs.remove(&stem);
        modules.push((stem, refs));
    }
    modules.sort();
    assert!(modules.len() > 20, "found the modules of kinsym/src: {modules:?}");
    let found = violations(&order, &modules);
    assert!(found.is_empty(), "layering violations:\n{}", found.join("\n"));
}

#[test]
fn the_checker_sees_grouped_imports_and_upward_references() {
    let map =
        "## Codemap\n- `low.rs` — a\n- `mid/` — b\n  more\n- `high.rs` — c\n## Next\n- `x.rs`";
    assert_eq!(codemap(map), ["low", "mid", "high"]);
    let refs = crate_refs(
        "use crate::{low, mid::{A, B}};\n// crate::high in a comment\nfn f() { crate::high::g() }\n#[cfg(test)]\nuse crate::other;",
    );
    assert_eq!(refs.into_iter().collect::<Vec<_>>(), ["high", "low", "mid"]);
    let order: Vec<String> = ["low", "mid", "high"].map(String::from).to_vec();
    let set = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    let bad = violations(
        &order,
        &[
            ("mid".into(), set(&["low", "high"])),
            ("new".into(), set(&[])),
            ("high".into(), set(&["mid"])),
        ],
    );
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].contains("mid uses crate::high"), "{bad:?}");
    assert!(bad[1].contains("new is not in"), "{bad:?}");
}
