//! The layout's rules, checked on the manifests and the source text: the crates depend on
//! each other one way and the FMU binaries link none of the logger's world; the modules of
//! every crate's `src/` depend on each other one way (no import cycle between the top-level
//! modules, nor between the files of one folder); no function there runs past 150 lines;
//! and no test, bench, example or fuzz target includes a `src/` file by path.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const LONGEST_FUNCTION: usize = 150;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if p.file_name()
                .is_some_and(|n| n != "target" && n != "node_modules")
            {
                rust_files(&p, out);
            }
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The text with comments, string and char literals blanked (newlines kept), so that
/// braces and paths are only those of the code.
fn code_only(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied().unwrap_or('\0');
        if c == '/' && next == '/' {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == '*' {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if c == 'r' && (next == '#' || next == '"') && !ident_char(b.get(i.wrapping_sub(1)))
        {
            // A raw string r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for ch in &b[i..j.min(b.len())] {
                out.push(blank(*ch));
            }
            i = j;
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' {
            // A char literal ('x', '\n', '\u{..}') or a lifetime ('a).
            let end = if next == '\\' {
                (i + 2..b.len().min(i + 12)).find(|&j| b[j] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    for _ in i..=e {
                        out.push(' ');
                    }
                    i = e + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_char(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// The workspace's library crates by their short names (`dynfts-core` is `core`), with
/// the root package, `dynfts` (the facade and the command line), as `dynfts`.
const CRATES: [&str; 7] = ["dynfts", "core", "fmi", "fmu", "io", "logger", "live"];

/// The `src/` folder of a crate named as in [`CRATES`].
fn src_of(krate: &str) -> PathBuf {
    match krate {
        "dynfts" => root().join("src"),
        k => root()
            .join("crates")
            .join(format!("dynfts-{k}"))
            .join("src"),
    }
}

/// Every `.rs` file of every crate's `src/` (and the FMU binaries'), for the scans.
fn all_src_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for k in CRATES {
        rust_files(&src_of(k), &mut files);
    }
    for b in ["dynamic_force_sensor", "cantilever_beam"] {
        rust_files(&root().join("fmu_build").join(b).join("src"), &mut files);
    }
    files
}

/// The module path of a file under a crate's `src/`, with the crate first (`main.rs`
/// and `cli/` are the binary's, `dynfts::cli`).
fn module_of(krate: &str, rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = std::iter::once(krate.to_string())
        .chain(rel.iter().map(|p| p.to_string_lossy().into_owned()))
        .collect();
    let last = parts.pop().unwrap();
    match last.as_str() {
        "mod.rs" | "lib.rs" => {}
        "main.rs" => parts.push("cli".into()),
        other => parts.push(other.trim_end_matches(".rs").into()),
    }
    parts
}

/// Where a path of the facade (`dynfts::x`) leads: its re-exports, in `src/lib.rs`.
fn through_facade(first: &str) -> Vec<String> {
    let to = |p: &[&str]| p.iter().map(|s| s.to_string()).collect();
    match first {
        "fmi" => to(&["fmi"]),
        "fmu" => to(&["fmu", "force_sensor"]),
        "beam_fmu" => to(&["fmu", "cantilever_beam"]),
        "io" => to(&["io"]),
        "logger" => to(&["logger"]),
        "cli" => to(&["dynfts", "cli"]),
        "Error" | "Result" => to(&["core", "error"]),
        core => to(&["core", core]),
    }
}

/// The module paths a file's code names: `crate::a::b`, `dynfts_core::a::b` (any crate
/// of [`CRATES`]), `dynfts::a::b` (through the facade) and `super::x`.
fn references(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let words: Vec<&str> = code
        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
        .filter(|w| w.contains("::"))
        .collect();
    for w in words {
        let segs: Vec<&str> = w.split("::").filter(|s| !s.is_empty()).collect();
        let Some(first) = segs.first() else { continue };
        let rest = |k: usize| segs[k..].iter().map(|s| s.to_string());
        let path: Vec<String> = match *first {
            // The facade's own `crate::x` leads where its re-exports do.
            "crate" if module[0] == "dynfts" && segs.len() > 1 => {
                through_facade(segs[1]).into_iter().chain(rest(2)).collect()
            }
            "crate" => std::iter::once(module[0].clone()).chain(rest(1)).collect(),
            "dynfts" if segs.len() > 1 => {
                through_facade(segs[1]).into_iter().chain(rest(2)).collect()
            }
            "super" => {
                let mut base = module.to_vec();
                let mut tail = &segs[..];
                while tail.first() == Some(&"super") {
                    base.pop();
                    tail = &tail[1..];
                }
                base.extend(tail.iter().map(|s| s.to_string()));
                base
            }
            f => match f.strip_prefix("dynfts_") {
                Some(k) if CRATES.contains(&k) => {
                    std::iter::once(k.to_string()).chain(rest(1)).collect()
                }
                _ => continue,
            },
        };
        out.push(path);
    }
    out
}

/// A module path, crate first, e.g. `["core", "estimate", "theta", "modal"]`.
type Module = Vec<String>;

/// Every (file module, referenced module) of the crates, resolved to existing modules.
fn edges() -> (BTreeSet<Module>, Vec<(Module, Module)>) {
    let mut files = Vec::new();
    for k in CRATES {
        let src = src_of(k);
        let mut here = Vec::new();
        rust_files(&src, &mut here);
        files.extend(here.into_iter().map(|f| {
            let m = module_of(k, f.strip_prefix(&src).unwrap());
            (f, m)
        }));
    }
    let modules: BTreeSet<Module> = files.iter().map(|(_, m)| m.clone()).collect();
    let mut out = Vec::new();
    for (f, m) in &files {
        let code = code_only(&std::fs::read_to_string(f).unwrap());
        for r in references(&code, m) {
            // The longest existing module that prefixes the path.
            let target = (1..=r.len())
                .rev()
                .map(|k| r[..k].to_vec())
                .find(|p| modules.contains(p));
            if let Some(t) = target
                && t != *m
            {
                out.push((m.clone(), t));
            }
        }
    }
    (modules, out)
}

/// A cycle in the graph, if any (depth-first search).
fn cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == m).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// The workspace crates each crate's Cargo.toml depends on (normal dependencies).
fn crate_dependencies(manifest: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let mut out = BTreeSet::new();
    let mut in_deps = false;
    for line in text.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            in_deps = l == "[dependencies]";
        } else if in_deps
            && let Some((name, spec)) = l.split_once('=')
            && spec.contains("path")
        {
            out.insert(name.trim().to_string());
        }
    }
    out
}

#[test]
fn the_crates_depend_one_way() {
    let manifest = |dir: &str| root().join(dir).join("Cargo.toml");
    let deps = |dir: &str| crate_dependencies(&manifest(dir));
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    // The physics core and the FMI glue stand alone; the FMU models are the two of them;
    // the files know the core; the logger reaches FMUs through the C ABI, never the models.
    assert_eq!(deps("crates/dynfts-core"), set(&[]));
    assert_eq!(deps("crates/dynfts-fmi"), set(&[]));
    assert_eq!(
        deps("crates/dynfts-fmu"),
        set(&["dynfts-core", "dynfts-fmi"])
    );
    assert_eq!(deps("crates/dynfts-io"), set(&["dynfts-core"]));
    assert_eq!(
        deps("crates/dynfts-logger"),
        set(&["dynfts-core", "dynfts-fmi", "dynfts-io"])
    );
    // The live view is a sink the logger is handed: the logger knows no protocol.
    assert_eq!(deps("crates/dynfts-live"), set(&["dynfts-logger"]));
    // Each FMU binary is its model and the glue, nothing else.
    for b in [
        "fmu_build/dynamic_force_sensor",
        "fmu_build/cantilever_beam",
    ] {
        assert_eq!(deps(b), set(&["dynfts-fmi", "dynfts-fmu"]), "{b}");
    }
}

#[test]
fn the_fmu_binaries_link_none_of_the_loggers_world() {
    for package in ["dynamic_force_sensor", "cantilever_beam"] {
        let names = dependency_names(package, "normal,build");
        assert!(
            names.contains("dynfts-core") && names.contains("nalgebra"),
            "{names:?}"
        );
        for banned in [
            "mcap",
            "zstd",
            "zip",
            "quick-xml",
            "clap",
            "indicatif",
            "cc",
            "dynfts-logger",
            "dynfts-io",
            "dynfts-live",
            "foxglove",
            "tokio",
        ] {
            assert!(
                !names.contains(banned),
                "{package} depends on {banned}: {names:?}"
            );
        }
    }
}

/// The dependencies of a workspace package over `edges` (`normal`, `normal,build`), by
/// name, as `cargo tree` resolves them for that package alone (its own features, as
/// `maturin` builds it).
fn dependency_names(package: &str, edges: &str) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(&cargo)
        .current_dir(root())
        .args([
            "tree",
            "--offline",
            "-e",
            edges,
            "--prefix",
            "none",
            "-p",
            package,
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tree = String::from_utf8(out.stdout).unwrap();
    tree.lines()
        .filter_map(|l| l.split(' ').next())
        .map(String::from)
        .collect()
}

#[test]
fn the_live_server_is_the_command_lines_and_not_the_python_packages() {
    let cli = dependency_names("dynfts", "normal");
    assert!(
        cli.contains("dynfts-live") && cli.contains("foxglove"),
        "{cli:?}"
    );
    let python = dependency_names("dynfts-py", "normal");
    assert!(
        python.contains("dynfts") && python.contains("pyo3"),
        "{python:?}"
    );
    for banned in ["dynfts-live", "foxglove", "tokio"] {
        assert!(!python.contains(banned), "dynfts-py depends on {banned}");
    }
}

#[test]
fn the_top_level_modules_depend_one_way() {
    let (_, edges) = edges();
    // Nodes are a crate's top-level modules, `core::model`, `logger::import`.
    let top = |m: &Module| m[..m.len().min(2)].join("::");
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (from, to) in &edges {
        let (a, b) = (top(from), top(to));
        if a != b {
            graph.entry(a).or_default().insert(b);
        }
    }
    assert_eq!(cycle(&graph), None, "{graph:#?}");
    // The direction the layout promises, beyond what the crates' manifests enforce.
    let uses = |a: &str, b: &str| {
        graph
            .iter()
            .any(|(k, v)| k.starts_with(a) && v.iter().any(|t| t.starts_with(b)))
    };
    assert!(
        !uses("logger", "core::estimate"),
        "the logger knows no estimator"
    );
    assert!(
        !uses("logger", "fmu"),
        "the logger reaches FMUs only through the C ABI"
    );
    assert!(
        !uses("fmi", "fmu"),
        "the FMI glue names no model but the hosted one"
    );
    assert!(
        uses("dynfts::cli", "logger") && uses("fmu::force_sensor", "core::estimate"),
        "{graph:#?}"
    );
}

#[test]
fn the_files_of_each_folder_depend_one_way() {
    let (modules, edges) = edges();
    // Siblings: files of one folder (its mod.rs, the folder's own module, aside).
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (from, to) in &edges {
        let c = from.iter().zip(to).take_while(|(a, b)| a == b).count();
        if c > 0 && c < from.len() && c < to.len() {
            graph
                .entry(from[..=c].join("::"))
                .or_default()
                .insert(to[..=c].join("::"));
        }
    }
    assert!(modules.len() > 30, "{modules:?}");
    assert_eq!(cycle(&graph), None, "{graph:#?}");
}

/// Every function of `code` as (name, first line, lines).
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let chars: Vec<char> = code.chars().collect();
    let line_of = |i: usize| chars[..i].iter().filter(|c| **c == '\n').count() + 1;
    let mut out = Vec::new();
    let mut i = 0;
    while i + 2 < chars.len() {
        let is_fn = chars[i] == 'f'
            && chars[i + 1] == 'n'
            && chars[i + 2] == ' '
            && !ident_char(chars.get(i.wrapping_sub(1)));
        if !is_fn {
            i += 1;
            continue;
        }
        let name: String = chars[i + 3..]
            .iter()
            .take_while(|c| c.is_alphanumeric() || **c == '_')
            .collect();
        if name.is_empty() {
            i += 3;
            continue;
        }
        // The body: the first `{` outside parentheses, unless a `;` ends a declaration.
        let mut j = i + 3;
        let mut parens = 0i32;
        let mut body = None;
        while j < chars.len() {
            match chars[j] {
                '(' | '[' => parens += 1,
                ')' | ']' => parens -= 1,
                ';' if parens == 0 => break,
                '{' if parens == 0 => {
                    body = Some(j);
                    break;
                }
                _ => {}
            }
            j += 1;
        }
        let Some(open) = body else {
            i = j;
            continue;
        };
        let mut depth = 0;
        let mut k = open;
        while k < chars.len() {
            match chars[k] {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            k += 1;
        }
        let (first, last) = (line_of(i), line_of(k.min(chars.len() - 1)));
        out.push((name, first, last - first + 1));
        i += 3;
    }
    out
}

#[test]
fn no_function_in_src_is_longer_than_150_lines() {
    let files = all_src_files();
    let mut long = Vec::new();
    let mut count = 0;
    for f in &files {
        let code = code_only(&std::fs::read_to_string(f).unwrap());
        for (name, line, len) in functions(&code) {
            count += 1;
            if len > LONGEST_FUNCTION {
                long.push(format!("{}:{line} fn {name}: {len} lines", f.display()));
            }
        }
    }
    assert!(
        count > 500,
        "found only {count} functions: the scan is broken"
    );
    assert!(long.is_empty(), "{long:#?}");
}

#[test]
fn the_scanners_see_what_they_must() {
    let code = code_only(
        "fn a() {\n let s = \"}\"; let c = '{'; let r = r#\"}}\"#;\n // }\n}\nfn b();\nfn c<'x>(v: &'x u8) -> u8 {\n *v\n}\n",
    );
    assert_eq!(
        functions(&code),
        vec![("a".to_string(), 1, 4), ("c".to_string(), 6, 3)]
    );
    let refs = references(
        "use crate::a::b; x = super::c::d; use dynfts::fmu::e; use dynfts_io::f;",
        &["core".into(), "m".into(), "n".into()],
    );
    let path = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        refs,
        vec![
            path(&["core", "a", "b"]),
            path(&["core", "m", "c", "d"]),
            path(&["fmu", "force_sensor", "e"]),
            path(&["io", "f"]),
        ]
    );
    let mut g = BTreeMap::new();
    g.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    g.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert!(cycle(&g).is_some());
}

#[test]
fn nothing_includes_a_src_file_by_path() {
    let has_path = |f: &PathBuf, inside: &dyn Fn(&str) -> bool| {
        std::fs::read_to_string(f)
            .unwrap()
            .lines()
            .any(|l| l.trim_start().starts_with("#[path") && inside(l))
    };
    // Tests may share their own helpers by path, never a crate's source.
    let mut tests = Vec::new();
    for dir in ["tests", "benches", "examples"] {
        rust_files(&root().join(dir), &mut tests);
    }
    let mut offenders: Vec<String> = tests
        .iter()
        .filter(|f| has_path(f, &|l| l.contains("src/")))
        .map(|f| f.display().to_string())
        .collect();
    // Outside the tests, no `#[path]` at all: each crate compiles its own files once.
    let mut sources = all_src_files();
    rust_files(&root().join("dynfts-py").join("src"), &mut sources);
    offenders.extend(
        sources
            .iter()
            .filter(|f| has_path(f, &|_| true))
            .map(|f| f.display().to_string()),
    );
    assert!(tests.len() > 20 && sources.len() > 80);
    assert!(offenders.is_empty(), "{offenders:?}");
}

/// The application layer (`src/app/`) prints nothing and parses no flags: the front ends
/// (the command line, the Python package) turn their input into its requests and its
/// reports into their output.
#[test]
fn the_application_layer_neither_prints_nor_parses_flags() {
    let mut files = Vec::new();
    rust_files(&root().join("src/app"), &mut files);
    assert!(files.len() >= 7, "{files:?}");
    // Macros and paths, matched as whole words in the code (comments and strings blanked).
    let banned = [
        "outln!",
        "errln!",
        "out!",
        "println!",
        "print!",
        "eprintln!",
        "eprint!",
        "clap",
        "cli",
        "stdout",
        "stderr",
        "args_os",
    ];
    for f in &files {
        let code = code_only(&std::fs::read_to_string(f).unwrap());
        let chars: Vec<char> = code.chars().collect();
        for word in banned {
            let w: Vec<char> = word.chars().collect();
            let found = (0..chars.len().saturating_sub(w.len() - 1)).find(|&i| {
                chars[i..i + w.len()] == w[..]
                    && !ident_char(chars.get(i.wrapping_sub(1)))
                    && (word.ends_with('!') || !ident_char(chars.get(i + w.len())))
            });
            if let Some(i) = found {
                let line = chars[..i].iter().filter(|c| **c == '\n').count() + 1;
                panic!(
                    "{}:{line}: the application layer uses `{word}`",
                    f.display()
                );
            }
        }
    }
}
