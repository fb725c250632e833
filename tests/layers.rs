//! The crate's layers, and a check that the lower ones import only from the layers below them,
//! so that there is no import circle among them (docs/architecture.md draws the picture).
//!
//! To extend it: give a new top-level module (a folder or file under `src/`) a layer in
//! `LAYERS`, and once a layer's files obey a rule, replace its `None` by the layers it may
//! import. A file may always import its own layer and the crate root's items (`Real`,
//! `GRAVITY`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// One layer: its top-level modules (folders or files under `src/`) and the layers its files
/// may import; `None` while the layer is not checked yet.
struct Layer {
    name: &'static str,
    modules: &'static [&'static str],
    may_import: Option<&'static [&'static str]>,
}

/// The layers, lowest first.
const LAYERS: &[Layer] = &[
    Layer {
        name: "sph",
        modules: &["sph"],
        may_import: Some(&[]),
    },
    // Reading numeric CSV text (motion tables, signals, digitised data).
    Layer {
        name: "inputs",
        modules: &["csv"],
        may_import: Some(&[]),
    },
    // Complex numbers for the linear theories.
    Layer {
        name: "numbers",
        modules: &["complex"],
        may_import: Some(&[]),
    },
    // The tank's shape and motion, and its linear theory.
    Layer {
        name: "tank",
        modules: &["geometry", "linear_theory", "motion"],
        may_import: Some(&["inputs", "numbers"]),
    },
    // The case file: the tank, the liquid, the model's choices (the kernel shape from the SPH
    // core among them), the motion.
    Layer {
        name: "case",
        modules: &["case"],
        may_import: Some(&["sph", "tank", "inputs"]),
    },
    // The walls take the tank's shape and pose from the tank layer, nothing else from it.
    Layer {
        name: "walls",
        modules: &["walls"],
        may_import: Some(&["sph", "tank"]),
    },
    Layer {
        name: "integrators",
        modules: &["integrators"],
        may_import: Some(&["sph"]),
    },
    // The pair cache's passes add the walls' part of the rates.
    Layer {
        name: "pairs",
        modules: &["pairs"],
        may_import: Some(&["sph", "walls"]),
    },
    // The solver and its set-up from a case.
    Layer {
        name: "solver",
        modules: &["solver"],
        may_import: Some(&["sph", "tank", "case", "walls", "integrators", "pairs"]),
    },
    // The first-harmonic analysis of any signal.
    Layer {
        name: "analysis",
        modules: &["analysis"],
        may_import: Some(&[]),
    },
    // The programs built on the solver; among themselves their imports form no circle either
    // (`top_level_modules_import_each_other_in_no_circle`).
    Layer {
        name: "applications",
        modules: &[
            "probes",
            "run",
            "decay",
            "io",
            "resources",
            "folders",
            "sweep",
            "report",
            "study",
            "distributed",
            "ship",
            "validate",
            "bench",
            "main",
        ],
        may_import: Some(&[
            "sph",
            "inputs",
            "numbers",
            "tank",
            "case",
            "walls",
            "integrators",
            "pairs",
            "solver",
            "analysis",
            "old paths",
        ]),
    },
    // Old paths re-exported by lib.rs (`crate::kernel` is `sph::kernel` plus the walls' boundary
    // profile, …): the layers below the applications must use the real paths.
    Layer {
        name: "old paths",
        modules: &[
            "kernel",
            "boundary",
            "eos",
            "loads",
            "neighbors",
            "particles",
            "viscosity",
        ],
        may_import: None,
    },
];

fn layer_of_module(module: &str) -> Option<&'static Layer> {
    LAYERS.iter().find(|layer| layer.modules.contains(&module))
}

fn layer_named(name: &str) -> Option<&'static Layer> {
    LAYERS.iter().find(|layer| layer.name == name)
}

fn source_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|entry| entry.expect("a directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// The module path of a file under `src/`: `src/sph/kernel.rs` is [sph, kernel],
/// `src/walls/mod.rs` is [walls], `src/lib.rs` is [].
fn module_path(file: &Path) -> Vec<String> {
    let relative = file.strip_prefix(source_root()).expect("a file under src/");
    let mut path: Vec<String> = relative
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(path.last().map(String::as_str), Some("mod" | "lib")) {
        path.pop();
    }
    path
}

/// The source without its line comments (doc comments mention paths that are not imports).
fn without_comments(source: &str) -> String {
    source
        .lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first identifier of `text` (after leading blanks).
fn first_identifier(text: &str) -> String {
    text.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The first path segments after `crate::` at the start of `text`: one, or several for a
/// brace group (`crate::{a, b::c}` gives a and b).
fn segments_after(text: &str) -> Vec<String> {
    let text = text.trim_start();
    let Some(group) = text.strip_prefix('{') else {
        return vec![first_identifier(text)];
    };
    let mut names = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (k, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                names.push(first_identifier(&group[start..k]));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                names.push(first_identifier(&group[start..k]));
                start = k + 1;
            }
            _ => {}
        }
    }
    names.retain(|name| !name.is_empty());
    names
}

/// The top-level modules (or root items) a file refers to through `crate::` or through a
/// `super::` that climbs to the crate root. (The climb is counted from the file's module:
/// inside an inline module, such as a file's `mod tests`, one `super::` less reaches the root,
/// which the scan does not know; `use super::*` there names nothing and is passed over.)
fn imported_top_names(file: &Path) -> BTreeSet<String> {
    let source = without_comments(&std::fs::read_to_string(file).expect("a readable source"));
    let mut names = BTreeSet::new();
    for (at, _) in source.match_indices("crate::") {
        let before = source[..at].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
            continue;
        }
        names.extend(segments_after(&source[at + "crate::".len()..]));
    }
    // `super::` from a file at depth d (its module path's length) reaches the root after d
    // steps.
    let depth = module_path(file).len();
    for (at, _) in source.match_indices("super::") {
        let before = source[..at].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let mut rest = &source[at..];
        let mut climbs = 0;
        while let Some(next) = rest.strip_prefix("super::") {
            climbs += 1;
            rest = next;
        }
        if climbs >= depth {
            names.extend(segments_after(rest));
        }
    }
    names
}

#[test]
fn every_top_level_module_has_a_layer() {
    let mut missing = Vec::new();
    for file in rust_files(&source_root()) {
        if let Some(top) = module_path(&file).first() {
            if layer_of_module(top).is_none() {
                missing.push(top.clone());
            }
        }
    }
    missing.dedup();
    assert!(
        missing.is_empty(),
        "modules without a layer in tests/layers.rs: {missing:?}"
    );
}

#[test]
fn the_layer_table_has_no_circle() {
    /// Depth-first search for a way back to a layer on the current path.
    fn visit(name: &str, path: &mut Vec<&'static str>) {
        let layer = layer_named(name).unwrap_or_else(|| panic!("unknown layer {name}"));
        assert!(
            !path.contains(&layer.name),
            "layers import each other in a circle: {path:?} then {name}"
        );
        path.push(layer.name);
        for lower in layer.may_import.unwrap_or(&[]) {
            visit(lower, path);
        }
        path.pop();
    }
    for layer in LAYERS {
        visit(layer.name, &mut Vec::new());
    }
}

#[test]
fn lower_layers_import_only_the_layers_below_them() {
    let mut violations = Vec::new();
    for file in rust_files(&source_root()) {
        let path = module_path(&file);
        let Some(top) = path.first() else {
            continue; // lib.rs, the crate root, wires every module together
        };
        let layer = layer_of_module(top).expect("every module has a layer");
        let Some(allowed) = layer.may_import else {
            continue;
        };
        for name in imported_top_names(&file) {
            // Root items (`Real`, `GRAVITY`) are not modules of any layer.
            let Some(target) = layer_of_module(&name) else {
                continue;
            };
            if target.name != layer.name && !allowed.contains(&target.name) {
                violations.push(format!(
                    "{} ({} layer) imports crate::{name} ({} layer)",
                    file.strip_prefix(source_root()).unwrap().display(),
                    layer.name,
                    target.name
                ));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "imports against the layers:\n{}",
        violations.join("\n")
    );
}

#[test]
fn top_level_modules_import_each_other_in_no_circle() {
    use std::collections::BTreeMap;
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in rust_files(&source_root()) {
        let path = module_path(&file);
        let Some(top) = path.first() else {
            continue;
        };
        let edges = graph.entry(top.clone()).or_default();
        for name in imported_top_names(&file) {
            if name != *top && layer_of_module(&name).is_some() {
                edges.insert(name);
            }
        }
    }
    /// Depth-first search that fails on a module already on the current path.
    fn visit(
        module: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(module) {
            return;
        }
        assert!(
            !path.iter().any(|m| m == module),
            "modules import each other in a circle: {} -> {module}",
            path.join(" -> ")
        );
        path.push(module.to_string());
        for next in graph.get(module).into_iter().flatten() {
            visit(next, graph, path, done);
        }
        path.pop();
        done.insert(module.to_string());
    }
    let mut done = BTreeSet::new();
    for module in graph.keys() {
        visit(module, &graph, &mut Vec::new(), &mut done);
    }
}

#[test]
fn the_import_scan_sees_grouped_and_super_imports() {
    assert_eq!(
        segments_after("{Real, GRAVITY};"),
        vec!["Real".to_string(), "GRAVITY".to_string()]
    );
    assert_eq!(
        segments_after(" {sph::{kernel, eos}, walls::Walls};"),
        vec!["sph".to_string(), "walls".to_string()]
    );
    assert_eq!(segments_after("solver::Simulation;"), vec!["solver"]);
    // The kernel imports the crate root's `Real` only (its `super::*` stays inside the file).
    let kernel = source_root().join("sph").join("kernel.rs");
    assert_eq!(module_path(&kernel), vec!["sph", "kernel"]);
    assert_eq!(
        imported_top_names(&kernel).into_iter().collect::<Vec<_>>(),
        vec!["Real"]
    );
    // `super::` from a folder's mod.rs reaches the crate root.
    let walls = source_root().join("walls").join("mod.rs");
    assert_eq!(module_path(&walls), vec!["walls"]);
}
