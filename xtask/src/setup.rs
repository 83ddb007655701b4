//! `cargo xtask setup`: make a fresh machine ready, idempotently, for what is asked of it.
//!
//! - [`Needs::Running`] (the demo, the reference results): `.venv` with the runtime set of
//!   `python/requirements-run.txt` (FMPy, NumPy, Matplotlib), nothing else.
//! - [`Needs::Developing`] (the tests, the paper's cases, the sweeps, the benchmarks): `.venv`
//!   with all of `python/requirements.txt`, and libclang: the `fmi` crate (a dev-dependency used
//!   by tests/fmi_import.rs) depends on `fmi-sys`, whose build script runs bindgen, which loads
//!   libclang at build time.
//!
//! Beside those, for the FMU's binaries (`cargo xtask fmu`, which every task that builds the FMU
//! runs):
//!
//! - [`ensure_zig`]: the linux64 build's linker, zig (PyPI's `ziglang`) driven by cargo-zigbuild
//!   (PyPI's wheel of its binary), pinned in `python/requirements-build.txt`, into `.venv`; they
//!   link against glibc 2.28's symbols, so the binary loads on RHEL 8, Ubuntu 20.04 and later;
//! - [`ensure_win64_toolchain`]: the win64 build's compiler and linker from Debian, with apt-get
//!   as root (or password-less sudo): `rustc-web` (a rustc 1.96 at /usr/bin/rustc) with its
//!   standard library's source `rust-web-src` for `-Zbuild-std`, and `gcc-mingw-w64-x86-64`;
//! - `wine64`, which the tests run the win64 DLL in ([`everything`]: `cargo xtask setup`, `test`).
//!
//! A stamp file per Python set skips the install while its requirements are unchanged.

use crate::{exec, root, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a task asks of the machine.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Needs {
    Running,
    Developing,
}

impl Needs {
    /// The requirements file, the modules that show it installed, and its stamp.
    fn requirements(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Needs::Running => (
                "python/requirements-run.txt",
                "import fmpy, numpy, matplotlib",
                "requirements-run.stamp",
            ),
            Needs::Developing => (
                "python/requirements.txt",
                "import fmpy, numpy, matplotlib, pytest, moorpy, neuralfoil, libcosimpy, moordyn, \
                 pythonfmu, dask.distributed, pyarrow, tqdm, control",
                "requirements.stamp",
            ),
        }
    }
}

pub fn run(needs: Needs) -> Result {
    if needs == Needs::Developing {
        ensure_libclang()?;
    }
    ensure_venv(needs)
}

/// What `cargo xtask setup` and `cargo xtask test` prepare: [`Needs::Developing`], the tools of
/// every binary of the FMU and Wine for the win64 tests.
pub fn everything() -> Result {
    run(Needs::Developing)?;
    ensure_zig()?;
    // One apt-get run for whatever of both is missing.
    let mut packages = Vec::new();
    if !win64_toolchain_found() {
        packages.extend(WIN64_PACKAGES);
    }
    if wine().is_none() {
        packages.push("wine64");
    }
    ensure_debian_packages(
        "binaries/win64 and its tests (python/tests/test_platforms.py)",
        &packages,
        || win64_toolchain_found() && wine().is_some(),
        "",
    )
}

/// The venv's interpreter.
pub fn venv_python() -> PathBuf {
    root().join(".venv/bin/python")
}

pub fn ensure_libclang() -> Result {
    if !bindgen_in_lockfile() {
        return Ok(());
    }
    if let Some(found) = find_libclang() {
        eprintln!("xtask: libclang found at {}", found.display());
        return Ok(());
    }
    if !is_root() {
        return Err(
            "libclang is needed to build the `fmi` dev-dependency (fmi-sys runs bindgen) \
                    and none was found; install it with `sudo apt-get install -y libclang-dev` \
                    (Debian/Ubuntu) or point LIBCLANG_PATH at the directory holding libclang.so"
                .into(),
        );
    }
    eprintln!("xtask: libclang not found; installing libclang-dev with apt-get");
    exec(apt().arg("update"))?;
    exec(apt().args(["install", "-y", "--no-install-recommends", "libclang-dev"]))?;
    find_libclang()
        .map(|_| ())
        .ok_or_else(|| "libclang-dev was installed but no libclang*.so was found".to_string())
}

pub fn apt() -> Command {
    let mut cmd = Command::new("apt-get");
    // CI has no stdin: never let debconf ask anything.
    cmd.env("DEBIAN_FRONTEND", "noninteractive");
    cmd
}

/// Whether anything in the dependency graph builds with bindgen (and so needs libclang).
fn bindgen_in_lockfile() -> bool {
    std::fs::read_to_string(root().join("Cargo.lock"))
        // Without a lock file we cannot tell; assume it is needed, as it is today.
        .map_or(true, |lock| lock.contains("name = \"bindgen\""))
}

pub fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|out| String::from_utf8_lossy(&out.stdout).trim() == "0")
        .unwrap_or(false)
}

/// Looks where clang-sys looks: LIBCLANG_PATH, `llvm-config --libdir` and the usual library
/// directories. libclang-cpp is a different library and does not count.
fn find_libclang() -> Option<PathBuf> {
    let mut dirs: Vec<PathBuf> = Vec::new();
    if let Some(path) = std::env::var_os("LIBCLANG_PATH") {
        let path = PathBuf::from(path);
        if path.is_file() {
            return Some(path);
        }
        dirs.push(path);
    }
    if let Ok(out) = Command::new("llvm-config").arg("--libdir").output() {
        let dir = String::from_utf8_lossy(&out.stdout).trim().to_string();
        if !dir.is_empty() {
            dirs.push(dir.into());
        }
    }
    for parent in [
        "/usr/lib",
        "/usr/lib64",
        "/usr/local/lib",
        "/usr/local/lib64",
    ] {
        dirs.push(parent.into());
        for sub in subdirs(Path::new(parent)) {
            let name = sub
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            if name.starts_with("llvm") {
                dirs.push(sub.join("lib"));
            } else if name.ends_with("-linux-gnu") {
                dirs.push(sub);
            }
        }
    }
    dirs.iter().find_map(|dir| libclang_in(dir))
}

fn subdirs(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.is_dir())
                .collect()
        })
        .unwrap_or_default()
}

fn libclang_in(dir: &Path) -> Option<PathBuf> {
    std::fs::read_dir(dir)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|path| {
            let name = path.file_name().unwrap_or_default().to_string_lossy();
            name.starts_with("libclang")
                && !name.starts_with("libclang-cpp")
                && (name.ends_with(".so") || name.contains(".so."))
        })
}

fn ensure_venv(needs: Needs) -> Result {
    let (file, imports, stamp_name) = needs.requirements();
    // The stamp holds every file the set reads: a change to the runtime set reinstalls both.
    ensure_python_set(&["python/requirements-run.txt", file], imports, stamp_name)
}

/// Installs the pinned requirements file `files.last()` into `.venv` (made first if missing)
/// unless the stamp `stamp_name` holds all of `files` as they are and `imports` runs.
fn ensure_python_set(files: &[&str], imports: &str, stamp_name: &str) -> Result {
    let file = files.last().expect("a requirements file");
    let requirements_path = root().join(file);
    let mut requirements = String::new();
    for name in files {
        let path = root().join(name);
        requirements += &std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    }
    let venv = root().join(".venv");
    let python = venv_python();
    if python.exists() && !imports_ok(&python, "import pip") {
        // Left by an interpreter without ensurepip: nothing can be installed into it.
        eprintln!("xtask: {} has no pip; making it anew", venv.display());
        std::fs::remove_dir_all(&venv)
            .map_err(|e| format!("cannot remove {}: {e}", venv.display()))?;
    }
    if !python.exists() {
        let base = ensure_base_python()?;
        exec(Command::new(&base).args(["-m", "venv"]).arg(&venv))
            .map_err(|e| format!("{e}; Python 3.11 with the venv module is required (set PYTHON to use another interpreter)"))?;
    }
    let stamp = venv.join(stamp_name);
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(requirements.as_str())
        && imports_ok(&python, imports)
    {
        eprintln!("xtask: .venv is up to date for {file}");
        return Ok(());
    }
    exec(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "-q",
                "-r",
            ])
            .arg(&requirements_path),
    )?;
    std::fs::write(&stamp, requirements)
        .map_err(|e| format!("cannot write {}: {e}", stamp.display()))
}

/// The venv's directory of executables (cargo-zigbuild; `python3` with `ziglang`).
pub fn venv_bin() -> PathBuf {
    root().join(".venv/bin")
}

/// zig and cargo-zigbuild for the linux64 build, from PyPI into `.venv`
/// (`python/requirements-build.txt`). cargo-zigbuild finds zig as `python3 -m ziglang` with
/// the venv's bin directory first on PATH ([`venv_bin`]).
pub fn ensure_zig() -> Result {
    const STAMP: &str = "requirements-build.stamp";
    let zigbuild = venv_bin().join("cargo-zigbuild");
    if !zigbuild.is_file() {
        // A stamp without the binary it stands for must not skip the install.
        let _ = std::fs::remove_file(root().join(".venv").join(STAMP));
    }
    ensure_python_set(&["python/requirements-build.txt"], "import ziglang", STAMP)?;
    if zigbuild.is_file() {
        Ok(())
    } else {
        Err(format!(
            "python/requirements-build.txt was installed but {} is missing",
            zigbuild.display()
        ))
    }
}

/// The rustc that builds binaries/win64: Debian's `rustc-web`. rustup's toolchains have no
/// standard library for x86_64-pc-windows-gnu here (rustup's own servers are out of reach), so
/// the FMU's build compiles one from `rust-web-src` with `-Zbuild-std`.
pub const WIN64_RUSTC: &str = "/usr/bin/rustc";
/// The win64 linker, from Debian's `gcc-mingw-w64-x86-64`.
pub const WIN64_LINKER: &str = "x86_64-w64-mingw32-gcc";
const WIN64_PACKAGES: [&str; 3] = ["rustc-web", "rust-web-src", "gcc-mingw-w64-x86-64"];

/// Whether the win64 toolchain is there: the rustc, its standard library's source (where
/// `-Zbuild-std` looks, under its sysroot) and the mingw-w64 linker.
pub fn win64_toolchain_found() -> bool {
    let sysroot = Command::new(WIN64_RUSTC)
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .filter(|out| out.status.success())
        .map(|out| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()));
    let source = sysroot.is_some_and(|dir| {
        dir.join("lib/rustlib/src/rust/library/Cargo.lock")
            .is_file()
    });
    source && runs(WIN64_LINKER, "--version")
}

/// Installs the win64 toolchain ([`WIN64_PACKAGES`]) with apt-get when it is missing.
pub fn ensure_win64_toolchain() -> Result {
    ensure_debian_packages(
        "binaries/win64",
        &WIN64_PACKAGES,
        win64_toolchain_found,
        "or build the FMU with binaries/linux64 alone: `cargo xtask fmu --linux64-only`",
    )
}

/// Where Wine's 64-bit loader is: Debian's `wine64` package installs it outside PATH (the
/// `wine` package adds the /usr/bin wrappers).
pub fn wine() -> Option<PathBuf> {
    ["wine64", "wine"]
        .iter()
        .find(|name| runs(name, "--version"))
        .map(PathBuf::from)
        .or_else(|| {
            let debian = PathBuf::from("/usr/lib/wine/wine64");
            debian.is_file().then_some(debian)
        })
}

/// Installs `packages` with apt-get unless `found` says they are there: as root (as CI is) or
/// through password-less sudo; otherwise the error says what `what` needs and how to install it.
pub fn ensure_debian_packages(
    what: &str,
    packages: &[&str],
    found: impl Fn() -> bool,
    otherwise: &str,
) -> Result {
    if found() {
        return Ok(());
    }
    let list = packages.join(" ");
    let apt: fn() -> Command = if is_root() {
        apt
    } else if Command::new("sudo")
        .args(["-n", "true"])
        .output()
        .is_ok_and(|out| out.status.success())
    {
        sudo_apt
    } else {
        let otherwise = if otherwise.is_empty() {
            String::new()
        } else {
            format!(", {otherwise}")
        };
        return Err(format!(
            "{what} needs {list} and they were not found; install them with \
             `sudo apt-get install -y --no-install-recommends {list}` (Debian 12){otherwise}"
        ));
    };
    eprintln!("xtask: {what} needs {list}; installing with apt-get");
    exec(apt().arg("update"))?;
    exec(
        apt()
            .args(["install", "-y", "--no-install-recommends"])
            .args(packages),
    )?;
    if found() {
        Ok(())
    } else {
        Err(format!(
            "{list} were installed but {what} still cannot find them"
        ))
    }
}

/// apt-get through password-less sudo (`-n`: fail rather than ask), never asking anything.
fn sudo_apt() -> Command {
    let mut cmd = Command::new("sudo");
    cmd.args(["-n", "env", "DEBIAN_FRONTEND=noninteractive", "apt-get"]);
    cmd
}

/// Whether `program arg` starts and exits 0.
fn runs(program: impl AsRef<std::ffi::OsStr>, arg: &str) -> bool {
    Command::new(program)
        .arg(arg)
        .output()
        .is_ok_and(|out| out.status.success())
}

/// The interpreter that makes the venv: `PYTHON`, or `python3`. Debian ships `venv` without
/// `ensurepip` (package python3-venv), and a venv made without it has no pip, so both are
/// checked before the venv is made; as root, a missing python3 or python3-venv is installed.
fn ensure_base_python() -> Result<String> {
    let chosen = std::env::var("PYTHON").ok();
    let base = chosen.clone().unwrap_or_else(|| "python3".into());
    let ready = || {
        Command::new(&base)
            .args(["-c", "import venv, ensurepip"])
            .output()
            .map(|out| out.status.success())
            .unwrap_or(false)
    };
    if ready() {
        return Ok(base);
    }
    if chosen.is_some() || !is_root() {
        return Err(format!(
            "{base} cannot make a venv with pip (it lacks the venv or ensurepip module); \
             on Debian/Ubuntu install it with `sudo apt-get install -y python3 python3-venv`, \
             or set PYTHON to an interpreter that has both"
        ));
    }
    eprintln!("xtask: python3 cannot make a venv with pip; installing python3-venv with apt-get");
    exec(apt().arg("update"))?;
    exec(apt().args([
        "install",
        "-y",
        "--no-install-recommends",
        "python3",
        "python3-venv",
    ]))?;
    if ready() {
        Ok(base)
    } else {
        Err("python3-venv was installed but python3 still lacks venv or ensurepip".into())
    }
}

/// A cheap check that the stamped venv still works (its base interpreter may have moved).
fn imports_ok(python: &Path, imports: &str) -> bool {
    Command::new(python)
        .args(["-c", imports])
        .output()
        .map(|out| out.status.success())
        .unwrap_or(false)
}
