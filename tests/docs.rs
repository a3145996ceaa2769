//! The documentation holds together inside the repository: every link of the README and of
//! `docs/` resolves to a file here (and a `#section` to one of its headings), the README stays
//! a front page, and no source comment points outside the repository.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Markdown files of the README and `docs/`, relative to the repository.
fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![PathBuf::from("README.md")];
    let mut dirs = vec![PathBuf::from("docs")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(root().join(&dir)).unwrap() {
            let path = dir.join(entry.unwrap().file_name());
            if root().join(&path).is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The text outside fenced code blocks and inline code, where a `](...)` is a link. An inline
/// code span may run over lines, never past a paragraph.
fn prose(text: &str) -> String {
    let mut out = String::new();
    let (mut fenced, mut inside) = (false, false);
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if line.trim().is_empty() {
            inside = false;
        }
        if !fenced {
            out.extend(line.chars().filter(|&c| {
                if c == '`' {
                    inside = !inside;
                }
                !inside && c != '`'
            }));
            out.push('\n');
        }
    }
    out
}

/// The targets of `[text](target)` and `![alt](target)` links in `text`.
fn link_targets(text: &str) -> Vec<String> {
    let prose = prose(text);
    let mut targets = Vec::new();
    let mut rest = prose.as_str();
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let end = after.find(')').unwrap_or(after.len());
        targets.push(after[..end].trim().to_string());
        rest = &after[end..];
    }
    targets
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(markdown: &str) -> BTreeSet<String> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.insert(anchor(line.trim_start_matches('#')));
        }
    }
    out
}

#[test]
fn every_link_of_the_readme_and_the_docs_resolves_inside_the_repository() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in markdown_files() {
        let text = std::fs::read_to_string(root().join(&file)).unwrap();
        let dir = file.parent().unwrap_or(Path::new(""));
        for target in link_targets(&text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            checked += 1;
            let (path, section) = target.split_once('#').unwrap_or((&target, ""));
            let resolved = if path.is_empty() { file.clone() } else { dir.join(path) };
            let inside = root().join(&resolved).canonicalize().ok().filter(|p| p.starts_with(root().canonicalize().unwrap()));
            match inside {
                None => broken.push(format!("{}: {target} (no such file in the repository)", file.display())),
                Some(found) if !section.is_empty() => {
                    let text = std::fs::read_to_string(&found).unwrap_or_default();
                    if !anchors(&text).contains(section) {
                        broken.push(format!("{}: {target} (no heading #{section} in {})", file.display(), resolved.display()));
                    }
                }
                Some(_) => {}
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(checked > 100, "only {checked} links found: is the link parser broken?");
}

#[test]
fn the_readme_is_a_front_page_with_the_two_commands_on_its_first_screen() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines: Vec<&str> = readme.lines().collect();
    assert!(lines.len() < 250, "README.md has {} lines: move the rest under docs/", lines.len());
    let first_screen = lines[..lines.len().min(50)].join("\n");
    assert!(first_screen.contains("## The two commands"), "the two commands start after line 50");
    assert!(first_screen.contains("cargo test --release --locked"), "the test command is not on the first screen");
    assert!(first_screen.contains("costmap_train -- train"), "the main job is not on the first screen");
}

/// The table of docs/benchmarks.md is the newest run of `scripts/benchmarks.sh` committed
/// under docs/benchmarks/ (named by its date), its machine line included: no row is typed by hand.
#[test]
fn the_benchmark_table_is_the_committed_output_of_the_script() {
    let table = |text: &str| -> Vec<String> {
        let machine = text.lines().find(|l| l.starts_with("Measured on ")).map(String::from);
        let rows = text.lines().skip_while(|l| !l.starts_with("| benchmark |")).take_while(|l| l.starts_with('|')).map(String::from);
        machine.into_iter().chain(rows).collect()
    };
    let mut runs: Vec<PathBuf> = std::fs::read_dir(root().join("docs/benchmarks"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    runs.sort();
    let newest = runs.last().expect("a committed run under docs/benchmarks/");
    let committed = table(&std::fs::read_to_string(newest).unwrap());
    assert!(committed.len() > 10, "{}: no table", newest.display());
    let shown = table(&std::fs::read_to_string(root().join("docs/benchmarks.md")).unwrap());
    assert_eq!(shown, committed, "docs/benchmarks.md's table differs from {}", newest.display());
}

#[test]
fn no_source_comment_points_outside_the_repository() {
    let mut outside = Vec::new();
    let mut dirs: Vec<PathBuf> = ["src", "tests", "benches", "params", "scripts", "launch", "docs"].iter().map(PathBuf::from).collect();
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(root().join(&dir)).unwrap() {
            let path = dir.join(entry.unwrap().file_name());
            if root().join(&path).is_dir() {
                dirs.push(path);
                continue;
            }
            let Ok(text) = std::fs::read_to_string(root().join(&path)) else { continue };
            for (n, line) in text.lines().enumerate() {
                // This file names what it looks for.
                let own = path.ends_with("tests/docs.rs");
                if !own && (line.contains("../shared") || line.contains("DESIGN.md")) {
                    outside.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
                }
                // A docs/ page a comment cites must exist.
                for cited in line.split(|c: char| c.is_whitespace() || "()`,;'\"".contains(c)) {
                    let cited = cited.trim_end_matches(['.', ':']);
                    if cited.starts_with("docs/") && cited.ends_with(".md") && !root().join(cited).is_file() && !own {
                        outside.push(format!("{}:{}: cites {cited}, which does not exist", path.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(outside.is_empty(), "{}", outside.join("\n"));
}

#[test]
fn the_link_parser_finds_links_and_anchors_as_github_does() {
    let text = "See [a](b.md#the-section) and ![p](x.png), not `[c](d.md)`.\n```\n[e](f.md)\n```\n";
    assert_eq!(link_targets(text), ["b.md#the-section", "x.png"]);
    assert_eq!(anchor(" The paper's table on 2,000 samples a seed (E74)"), "the-papers-table-on-2000-samples-a-seed-e74");
}
