//! `cargo xtask fmu`: build the release cdylib and zip it with its model description, its
//! documentation and, under resources/, the designs and their tables for users to start a
//! variant from (the FMU reads its built-in design from the binary, not from there).

use crate::{cargo, exec, root, target_dir, Result};
use dual_rotor_oct::fmi::variables::{DOCUMENTATION_HTML, MODEL_DESCRIPTION_XML, MODEL_IDENTIFIER};
use std::io::Write;
use std::path::PathBuf;
use zip::write::SimpleFileOptions;

/// The hand-written files of the FMU's documentation/ beside the generated index.html (the
/// coupling guide, the frames figure): every file of this directory goes in, as the build
/// script, which checks index.html's links against the same directory, expects.
const DOCUMENTATION_DIR: &str = "documentation";
/// The design files and the tables they name (`../data/…`), as resources/designs and
/// resources/data, so that the relative names hold inside the FMU too.
const RESOURCE_DIRS: [&str; 2] = ["designs", "data"];

/// Builds the FMU and returns its path.
pub fn run() -> Result<PathBuf> {
    exec(cargo().args(["build", "--release", "-p", "dual_rotor_oct", "--lib"]))?;
    let library = target_dir().join("release/libdual_rotor_oct.so");
    let binary =
        std::fs::read(&library).map_err(|e| format!("cannot read {}: {e}", library.display()))?;

    let dir = target_dir().join("fmu");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        (
            "modelDescription.xml".into(),
            MODEL_DESCRIPTION_XML.as_bytes().to_vec(),
        ),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), binary),
        (
            "documentation/index.html".into(),
            DOCUMENTATION_HTML.as_bytes().to_vec(),
        ),
    ];
    entries.extend(files_of(DOCUMENTATION_DIR, DOCUMENTATION_DIR)?);
    for dir in RESOURCE_DIRS {
        entries.extend(files_of(dir, &format!("resources/{dir}"))?);
    }
    // Written to a temporary name and renamed, so a reader never sees a half-written FMU; the
    // name is per process because two builds may package at the same time.
    let partial = dir.join(format!(
        "{MODEL_IDENTIFIER}.fmu.{}.partial",
        std::process::id()
    ));
    write_zip(&partial, &entries)
        .map_err(|e| format!("cannot write {}: {e}", partial.display()))?;
    std::fs::rename(&partial, &path)
        .map_err(|e| format!("cannot rename to {}: {e}", path.display()))?;
    Ok(path)
}

/// The files of the project's directory `from`, sorted by name, as the FMU's directory `to`
/// holds them.
fn files_of(from: &str, to: &str) -> Result<Vec<(String, Vec<u8>)>> {
    let dir = root().join(from);
    let listing =
        std::fs::read_dir(&dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut files = Vec::new();
    for entry in listing {
        let entry = entry.map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
        let path = entry.path();
        if !path.is_file() {
            return Err(format!("{}: {from}/ holds files only", path.display()));
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        if from == DOCUMENTATION_DIR && name == "index.html" {
            return Err(format!("{}: index.html is generated", path.display()));
        }
        let data =
            std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        files.push((format!("{to}/{name}"), data));
    }
    files.sort();
    Ok(files)
}

fn write_zip(path: &PathBuf, entries: &[(String, Vec<u8>)]) -> zip::result::ZipResult<()> {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path)?);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, data) in entries {
        zip.start_file(name.as_str(), options)?;
        zip.write_all(data)?;
    }
    zip.finish()?;
    Ok(())
}
