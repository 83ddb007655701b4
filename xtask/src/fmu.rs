//! `cargo xtask fmu`: build the release cdylib for every platform and zip the binaries with the
//! model description, the documentation and, under resources/, the designs and their tables for
//! users to start a variant from (the FMU reads its built-in design from the binary, not from
//! there).
//!
//! - binaries/linux64: linked by zig through cargo-zigbuild against glibc 2.28's symbols (the
//!   machine's own glibc would bind `hypot` to 2.35, `exp`, `log`, `pow` to 2.29 and `stat64` to
//!   2.33), in its own target directory `target/linux64`;
//! - binaries/win64: Debian's rustc-web with `-Zbuild-std` (the cargo that runs us, told by
//!   RUSTC_BOOTSTRAP=1 to take the flag; the standard library from rust-web-src) and mingw-w64's
//!   gcc as linker, in `target/win64`. Its DLL imports only Windows' own DLLs (KERNEL32, ntdll,
//!   msvcrt, bcryptprimitives, WS2_32, USERENV, an api-ms-win set): the mingw runtime is linked
//!   in statically.

use crate::{cargo, exec, root, setup, target_dir, Result};
use dual_rotor_oct::fmi::variables::{
    DOCUMENTATION3_HTML, DOCUMENTATION_HTML, MODEL_DESCRIPTION3_XML, MODEL_DESCRIPTION_XML,
    MODEL_IDENTIFIER,
};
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

/// The glibc whose symbol versions binaries/linux64 may need at most (RHEL 8: 2.28).
pub const GLIBC_FLOOR: &str = "2.28";
const LINUX64_TARGET: &str = "x86_64-unknown-linux-gnu";
const WIN64_TARGET: &str = "x86_64-pc-windows-gnu";

/// Which binaries [`run`] packs.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Binaries {
    /// linux64 and win64, installing the win64 toolchain when it is missing (`cargo xtask fmu`,
    /// `cargo xtask test`): without it, an error says what to install.
    Every,
    /// linux64, and win64 where its toolchain is installed already: for the tasks that only run
    /// the FMU on this machine (the demo, the paper's cases, …), which so never need root.
    Available,
    /// linux64 alone (`cargo xtask fmu --linux64-only`).
    Linux64,
}

/// The FMI 2.0 platforms' names of the binaries and FMI 3.0's (§2.5.1.4: platform tuples).
const LINUX64_DIRS: (&str, &str) = ("linux64", "x86_64-linux");
const WIN64_DIRS: (&str, &str) = ("win64", "x86_64-windows");

/// Builds the FMI 2.0 FMU, and beside it under `fmi3/` the FMI 3.0 FMU with the same binaries,
/// which export both APIs; returns the FMI 2.0 FMU's path.
pub fn run(binaries: Binaries) -> Result<PathBuf> {
    let mut platforms = vec![(LINUX64_DIRS, "so", build_linux64()?)];
    let win64 = match binaries {
        Binaries::Every => {
            setup::ensure_win64_toolchain()?;
            true
        }
        Binaries::Available => setup::win64_toolchain_found(),
        Binaries::Linux64 => false,
    };
    if win64 {
        platforms.push((WIN64_DIRS, "dll", build_win64()?));
    } else if binaries == Binaries::Available {
        eprintln!(
            "xtask: the FMU gets binaries/linux64 alone: the win64 toolchain is not installed \
             (`cargo xtask fmu` installs it as root, or says what to install)"
        );
    }

    let binaries = |fmi3: bool| -> Vec<(String, Vec<u8>)> {
        platforms
            .iter()
            .map(|((dir2, dir3), ext, data)| {
                let dir = if fmi3 { dir3 } else { dir2 };
                (
                    format!("binaries/{dir}/{MODEL_IDENTIFIER}.{ext}"),
                    data.clone(),
                )
            })
            .collect()
    };
    let dir = target_dir().join("fmu");
    let path = pack(
        &dir,
        (MODEL_DESCRIPTION_XML, DOCUMENTATION_HTML),
        binaries(false),
    )?;
    pack(
        &dir.join("fmi3"),
        (MODEL_DESCRIPTION3_XML, DOCUMENTATION3_HTML),
        binaries(true),
    )?;
    Ok(path)
}

/// Writes `dir/DualRotorOCT.fmu` with the model description and manual `(xml, html)`, the
/// binaries, the other documentation files and the resources; returns its path.
fn pack(
    dir: &std::path::Path,
    (xml, html): (&str, &str),
    binaries: Vec<(String, Vec<u8>)>,
) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.as_bytes().to_vec()),
        ("documentation/index.html".into(), html.as_bytes().to_vec()),
    ];
    entries.extend(binaries);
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

/// binaries/linux64: `cargo zigbuild` for glibc [`GLIBC_FLOOR`], with the venv's bin directory
/// first on PATH so that cargo finds cargo-zigbuild and cargo-zigbuild finds zig. Its own target
/// directory: the host's `target/release` stays with the system linker, and neither build
/// invalidates the other's build scripts.
fn build_linux64() -> Result<Vec<u8>> {
    setup::ensure_zig()?;
    let dir = target_dir().join("linux64");
    let mut path = std::ffi::OsString::from(setup::venv_bin());
    if let Some(rest) = std::env::var_os("PATH") {
        path.push(":");
        path.push(rest);
    }
    exec(
        cargo()
            .env("PATH", path)
            .env("CARGO_TARGET_DIR", &dir)
            // zig's cache beside the build rather than in the home directory.
            .env("ZIG_GLOBAL_CACHE_DIR", dir.join("zig-cache"))
            .args(["zigbuild", "--release", "-p", "dual_rotor_oct", "--lib"])
            .arg("--target")
            .arg(format!("{LINUX64_TARGET}.{GLIBC_FLOOR}")),
    )?;
    read(&dir.join(format!("{LINUX64_TARGET}/release/libdual_rotor_oct.so")))
}

/// binaries/win64: the standard library built from source for x86_64-pc-windows-gnu by Debian's
/// rustc, linked by mingw-w64's gcc, symbols stripped (the exports stay).
fn build_win64() -> Result<Vec<u8>> {
    let dir = target_dir().join("win64");
    exec(
        cargo()
            .env("RUSTC", setup::WIN64_RUSTC)
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO_TARGET_DIR", &dir)
            .env(
                "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER",
                setup::WIN64_LINKER,
            )
            .env("CARGO_PROFILE_RELEASE_STRIP", "symbols")
            .args(["build", "--release", "-p", "dual_rotor_oct", "--lib"])
            .args(["--target", WIN64_TARGET, "-Zbuild-std=std,panic_abort"]),
    )?;
    read(&dir.join(format!("{WIN64_TARGET}/release/dual_rotor_oct.dll")))
}

fn read(path: &std::path::Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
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

fn write_zip(path: &std::path::Path, entries: &[(String, Vec<u8>)]) -> zip::result::ZipResult<()> {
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
