//! The book under `docs/` and the README: the reference pages are what the code produces
//! (the command line from clap, the FMU variables from `modelDescription/`), every relative
//! link resolves, and the README stays a page a newcomer reads in one sitting.
//!
//! `DYNFTS_BLESS=1 cargo test --release --test book` rewrites the generated pages.

use clap::CommandFactory;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every subcommand's long help, as clap prints it, under its name.
fn cli_reference() -> String {
    let mut cmd = dynfts::cli::Cli::command().term_width(100);
    cmd.build();
    let mut out = String::from(
        "# Command line\n\n\
         Generated from the command line's own definition (`tests/book.rs` checks that it is\n\
         current): each subcommand's `--help`.\n",
    );
    for sub in cmd.get_subcommands_mut() {
        if sub.is_hide_set() {
            continue;
        }
        let name = sub.get_name().to_string();
        let help = sub.render_long_help().to_string();
        out.push_str(&format!("\n## `dynfts {name}`\n\n```text\n"));
        for line in help.lines() {
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out.push_str("```\n");
    }
    out
}

/// A Markdown table cell: no pipes or newlines.
fn cell(text: &str) -> String {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace('|', "\\|")
}

/// Each FMU's variables, as its `modelDescription.xml` declares them.
fn fmu_reference() -> String {
    let mut out = String::from(
        "# FMU variables\n\n\
         Generated from `modelDescription/*/modelDescription.xml`, the source of truth for the\n\
         FMUs' variables (`tests/book.rs` checks that this page is current, and\n\
         `tests/fmu_model_description.rs` that the code agrees with the XML).\n",
    );
    for model in ["DynamicForceSensor", "CantileverBeam"] {
        let path = root().join(format!("modelDescription/{model}/modelDescription.xml"));
        let xml = std::fs::read_to_string(&path).unwrap();
        let md = dynfts::logger::import::description::ModelDescription::parse(&xml).unwrap();
        out.push_str(&format!(
            "\n## {model}\n\n{} variables; default experiment: start {} s, stop {} s, step {} s.\n\n",
            md.variables.len(),
            md.default_start.map_or("-".into(), |v| v.to_string()),
            md.default_stop.map_or("-".into(), |v| v.to_string()),
            md.default_step.map_or("-".into(), |v| v.to_string()),
        ));
        out.push_str(
            "| name | vr | type | causality | variability | start | unit | description |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for v in &md.variables {
            out.push_str(&format!(
                "| `{}` | {} | {:?} | {} | {} | {} | {} | {} |\n",
                v.name,
                v.vr,
                v.kind,
                v.causality,
                v.variability,
                cell(v.start.as_deref().unwrap_or("")),
                cell(v.unit.as_deref().unwrap_or("")),
                cell(v.description.as_deref().unwrap_or(""))
            ));
        }
    }
    out
}

fn check_generated(path: &Path, text: &str) {
    if std::env::var_os("DYNFTS_BLESS").is_some() {
        std::fs::write(path, text).unwrap();
        return;
    }
    let on_disk = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        on_disk == text,
        "{} is not what the code produces; regenerate it with \
         DYNFTS_BLESS=1 cargo test --release --test book",
        path.display()
    );
}

#[test]
fn the_reference_pages_are_what_the_code_produces() {
    let dir = root().join("docs/src/reference");
    check_generated(&dir.join("cli.md"), &cli_reference());
    check_generated(&dir.join("fmu-variables.md"), &fmu_reference());
    let cli = std::fs::read_to_string(dir.join("cli.md")).unwrap();
    for sub in ["design", "simulate", "invert", "identify", "compare", "run"] {
        assert!(cli.contains(&format!("## `dynfts {sub}`")), "{sub}");
    }
    let vars = std::fs::read_to_string(dir.join("fmu-variables.md")).unwrap();
    assert!(vars.contains("| `strain` |") && vars.contains("| `force` |"));
}

/// The targets of the Markdown links and images in `text`: `[..](target)`, without
/// the `#anchor`, skipping absolute URLs.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let Some(j) = rest.find(')') else { break };
        let target = rest[..j].split_whitespace().next().unwrap_or("");
        let target = target.split('#').next().unwrap_or("");
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            out.push(target.to_string());
        }
        rest = &rest[j..];
    }
    out
}

#[test]
fn every_relative_link_of_the_readme_and_the_book_resolves() {
    let mut files = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs/src")).unwrap() {
        files.push(e.unwrap().path());
    }
    for e in std::fs::read_dir(root().join("docs/src/reference")).unwrap() {
        files.push(e.unwrap().path());
    }
    let mut checked = 0;
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(f).unwrap();
        for target in links(&text) {
            let resolved = f.parent().unwrap().join(&target);
            assert!(
                resolved.exists(),
                "{}: the link '{target}' resolves to nothing",
                f.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} links seen");
}

#[test]
fn the_summary_lists_every_chapter_and_every_chapter_exists() {
    let src = root().join("docs/src");
    let summary = std::fs::read_to_string(src.join("SUMMARY.md")).unwrap();
    let chapters = links(&summary);
    assert!(chapters.len() >= 8, "{} chapters", chapters.len());
    for e in std::fs::read_dir(&src).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".md") && name != "SUMMARY.md" {
            assert!(chapters.contains(&name), "{name} is not in SUMMARY.md");
        }
    }
}

#[test]
fn the_readme_is_short_and_says_how_to_install() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines");
    for needle in [
        "cargo install --locked --path .",
        "pip install \"./dynfts-py[dask]\"",
        "cargo run --release ",
        "bash scripts/test",
    ] {
        assert!(readme.contains(needle), "README.md lacks {needle}");
    }
}
