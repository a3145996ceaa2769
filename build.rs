//! Records the commit the binaries are built from, so that a model file can name what trained
//! it (`ModelHeader::provenance`, docs/training.md). Outside a git checkout: "unknown".

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok().filter(|o| o.status.success())?;
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = git(&["describe", "--always", "--dirty", "--abbrev=12", "--exclude=*"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=IRL_COSTMAP_COMMIT={commit}");
    // Again when HEAD moves, a commit is made, or the sources change (the `-dirty` mark).
    for path in ["HEAD", "index"] {
        if let Some(p) = git(&["rev-parse", "--git-path", path]) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    println!("cargo:rerun-if-changed=src");
}
