//! Files written whole or not at all: one file or several atomically, and an output
//! folder that replaces the previous one in one step.

use crate::OutputError;
use std::path::{Path, PathBuf};

/// Writes `contents` to `path` atomically: into a temporary file in the same folder, then
/// renamed over the target, so readers see the old file or the new one, never a part.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OutputError> {
    write_files(&[(path.to_path_buf(), contents.to_vec())])
}

/// Writes several files, each to its own path: every one into a temporary file beside its
/// target first, and only when all are written, each renamed over its target. A failure
/// while writing (a full disk, a path that cannot be written) leaves every target as it
/// was and no temporary file behind.
pub fn write_files(files: &[(PathBuf, Vec<u8>)]) -> Result<(), OutputError> {
    let mut staged: Vec<(PathBuf, &Path)> = Vec::with_capacity(files.len());
    let outcome = files.iter().try_for_each(|(path, contents)| {
        let temporary = temporary_beside(path)?;
        std::fs::write(&temporary, contents).map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            OutputError(format!("{}: cannot write: {e}", path.display()))
        })?;
        staged.push((temporary, path));
        Ok(())
    });
    if let Err(e) = outcome {
        for (temporary, _) in &staged {
            let _ = std::fs::remove_file(temporary);
        }
        return Err(e);
    }
    for (temporary, path) in &staged {
        std::fs::rename(temporary, path).map_err(|e| {
            let _ = std::fs::remove_file(temporary);
            OutputError(format!("{}: cannot write: {e}", path.display()))
        })?;
    }
    Ok(())
}

/// A temporary file name beside `path` (its folder created when missing).
fn temporary_beside(path: &Path) -> Result<PathBuf, OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)
        .map_err(|e| OutputError(format!("{}: cannot create the folder: {e}", dir.display())))?;
    let name = path
        .file_name()
        .ok_or_else(|| OutputError(format!("{}: not a file name", path.display())))?;
    Ok(dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// An output folder written as one unit: its files go into a staging folder beside it,
/// and [`OutputFolder::commit`] puts the staging folder in its place in one step, so a
/// reader, or a kill at any moment, sees the previous set of files or the new set, never
/// a mix. Only a folder that holds nothing but files loadplan writes (`names`) is
/// replaced; anything else in it is refused, so a folder of the user's is never swept
/// away.
pub struct OutputFolder {
    dir: PathBuf,
    staging: PathBuf,
    names: &'static [&'static str],
    committed: bool,
}

impl OutputFolder {
    /// A staging folder for `dir`, whose files will be among `names` (`*.svg` style
    /// patterns allowed: a leading `*` matches any prefix). Fails when `dir` exists and
    /// holds anything else.
    pub fn new(dir: &Path, names: &'static [&'static str]) -> Result<Self, OutputError> {
        if dir.exists() {
            let entries = std::fs::read_dir(dir).map_err(|e| {
                OutputError(format!("{}: cannot read the folder: {e}", dir.display()))
            })?;
            for entry in entries {
                let entry = entry.map_err(|e| OutputError(format!("{}: {e}", dir.display())))?;
                let name = entry.file_name().to_string_lossy().into_owned();
                let ours = entry.path().is_file() && names.iter().any(|n| matches(n, &name));
                if !ours {
                    return Err(OutputError(format!(
                        "{}: holds '{name}', which loadplan did not write: give an empty or new --out folder",
                        dir.display()
                    )));
                }
            }
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = dir
            .file_name()
            .ok_or_else(|| OutputError(format!("{}: not a folder name", dir.display())))?;
        let prefix = format!(".{}.staging-", name.to_string_lossy());
        remove_abandoned(parent, &prefix);
        let staging = parent.join(format!("{prefix}{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir_all(&staging).map_err(|e| {
            OutputError(format!(
                "{}: cannot create the folder: {e}",
                parent.display()
            ))
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            staging,
            names,
            committed: false,
        })
    }

    /// Writes `name` (one of the folder's names) into the staging folder.
    pub fn write(&self, name: &str, contents: &[u8]) -> Result<(), OutputError> {
        debug_assert!(self.names.iter().any(|n| matches(n, name)), "{name}");
        std::fs::write(self.staging.join(name), contents).map_err(|e| {
            OutputError(format!(
                "{}: cannot write: {e}",
                self.dir.join(name).display()
            ))
        })
    }

    /// Puts the staging folder in place of the output folder (an atomic exchange on
    /// Linux; elsewhere the old folder is moved aside first) and removes the old files.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let failed =
            |e: std::io::Error| OutputError(format!("{}: cannot write: {e}", self.dir.display()));
        if !self.dir.exists() {
            std::fs::rename(&self.staging, &self.dir).map_err(failed)?;
        } else {
            exchange(&self.staging, &self.dir).map_err(failed)?;
            let _ = std::fs::remove_dir_all(&self.staging);
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Removes staging folders `PREFIX<pid>` in `parent` whose process is gone (one killed
/// before it could commit leaves its staging folder behind).
fn remove_abandoned(parent: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let pid = name
            .strip_prefix(prefix)
            .and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(|pid| pid != std::process::id() && !process_alive(pid)) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// Whether process `pid` exists (on Linux, by its `/proc` entry; elsewhere assumed alive,
/// so nothing of another run is removed).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

/// True when `name` matches `pattern` (a leading `*` matches any prefix).
fn matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_prefix('*') {
        Some(suffix) => name.ends_with(suffix),
        None => pattern == name,
    }
}

/// Swaps two folders' contents in one atomic step (Linux `renameat2` with
/// `RENAME_EXCHANGE`): afterwards `a` holds what `b` held and the reverse.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        std::ffi::CString::new(p.as_os_str().as_bytes())
            .map_err(|_| std::io::Error::other("a path with a NUL byte"))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both are valid NUL-terminated paths for the duration of the call.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Swaps two folders where no atomic exchange exists: `b` is moved aside, `a` into its
/// place, and the old `b` to `a`'s name (a kill between the first two steps leaves the
/// old folder under a temporary name, not lost).
#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    let aside = b.with_extension("previous");
    std::fs::rename(b, &aside)?;
    std::fs::rename(a, b)?;
    std::fs::rename(&aside, a)
}
