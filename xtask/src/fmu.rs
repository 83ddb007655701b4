//! `cargo xtask fmu`: build the release cdylib and zip it with its model description.

use crate::{cargo, exec, target_dir, Result};
use dual_rotor_oct::fmi::variables::{DOCUMENTATION_HTML, MODEL_DESCRIPTION_XML, MODEL_IDENTIFIER};
use std::io::Write;
use std::path::PathBuf;
use zip::write::SimpleFileOptions;

/// The hand-written coupling guide, linked from the generated index.html.
const COUPLING_HTML: &[u8] = include_bytes!("../../documentation/coupling.html");

/// Builds the FMU and returns its path.
pub fn run() -> Result<PathBuf> {
    exec(cargo().args(["build", "--release", "-p", "dual_rotor_oct", "--lib"]))?;
    let library = target_dir().join("release/libdual_rotor_oct.so");
    let binary =
        std::fs::read(&library).map_err(|e| format!("cannot read {}: {e}", library.display()))?;

    let dir = target_dir().join("fmu");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let entries: [(String, &[u8]); 4] = [
        (
            "modelDescription.xml".into(),
            MODEL_DESCRIPTION_XML.as_bytes(),
        ),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), &binary),
        (
            "documentation/index.html".into(),
            DOCUMENTATION_HTML.as_bytes(),
        ),
        ("documentation/coupling.html".into(), COUPLING_HTML),
    ];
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

fn write_zip(path: &PathBuf, entries: &[(String, &[u8])]) -> zip::result::ZipResult<()> {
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
