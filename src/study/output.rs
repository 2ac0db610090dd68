//! The output folder of a run: locked while whirl writes into it, and every file put in place by
//! a rename from a temporary that whirl itself created.
//!
//! * [`OutputDir::open`] makes the folder, refuses a dangling link or a non-folder, takes an
//!   exclusive lock on `DIR/.whirl.lock` (a second run into the same folder is refused, not
//!   interleaved) and removes temporaries left by a killed run.
//! * [`Staged`] holds one analysis's files as temporaries `DIR/.NAME.partial.EXT`, each created
//!   fresh (`create_new`: an existing file or symbolic link there is removed, never followed)
//!   and renamed into place together by [`Staged::commit`]. A rename replaces a link at
//!   `DIR/NAME.EXT` itself rather than writing through it, so nothing outside the folder is
//!   ever touched. Dropping an uncommitted stage removes its temporaries: no failure leaves a
//!   half-written or temporary file behind.

use serde::Serialize;
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

/// Output failures (I/O, plotting, a folder in use).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A plot failed.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// The output folder cannot be used (not a folder, a dangling link, cannot be made).
    #[error("{path}: {message}")]
    Folder {
        /// The folder.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// Another whirl process is writing into the folder.
    #[error(
        "{path}: another whirl run is writing into this folder (it holds {path}/.whirl.lock); \
         wait for it or choose another --out"
    )]
    Locked {
        /// The folder.
        path: String,
    },
}

impl OutputError {
    /// True when the folder itself is unusable (bad input: nothing was run).
    pub fn is_folder_error(&self) -> bool {
        matches!(
            self,
            OutputError::Folder { .. } | OutputError::Locked { .. }
        )
    }
}

pub(super) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Name of the lock file inside an output folder.
const LOCK: &str = ".whirl.lock";

/// An output folder locked for the life of this value.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    _lock: File,
}

impl OutputDir {
    /// Makes (if needed) and locks the folder `path`, and removes stale temporaries.
    pub fn open(path: &Path) -> Result<Self, OutputError> {
        let folder = |message: String| OutputError::Folder {
            path: path.display().to_string(),
            message,
        };
        if let Ok(meta) = std::fs::symlink_metadata(path) {
            if meta.file_type().is_symlink() && std::fs::metadata(path).is_err() {
                let target = std::fs::read_link(path)
                    .map(|t| t.display().to_string())
                    .unwrap_or_default();
                return Err(folder(format!(
                    "is a symbolic link to `{target}`, which does not exist; expected a folder"
                )));
            }
        }
        match std::fs::metadata(path) {
            Ok(m) if !m.is_dir() => {
                return Err(folder("exists and is not a folder".into()));
            }
            Ok(_) => {}
            Err(_) => std::fs::create_dir_all(path)
                .map_err(|e| folder(format!("cannot create the output folder: {e}")))?,
        }
        let lock_path = path.join(LOCK);
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(|e| folder(format!("cannot write into the output folder: {e}")))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(OutputError::Locked {
                    path: path.display().to_string(),
                })
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(folder(format!("cannot lock the output folder: {e}")))
            }
        }
        let dir = OutputDir {
            path: path.to_path_buf(),
            _lock: lock,
        };
        dir.remove_stale_temporaries();
        Ok(dir)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A stage for the files of analysis `name`.
    pub fn stage(&self, name: &str) -> Staged<'_> {
        Staged {
            dir: self,
            name: name.to_string(),
            files: Vec::new(),
        }
    }

    /// Writes `DIR/FILE` alone (summary.json), through a temporary and a rename.
    pub fn write_file(&self, file: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let (stem, ext) = file.rsplit_once('.').unwrap_or((file, ""));
        let mut s = self.stage(stem);
        s.write(ext, bytes)?;
        s.commit().map(|_| ())
    }

    /// Temporaries `.NAME.partial.EXT` of a run that was killed (we hold the lock, so no
    /// other whirl is writing them).
    fn remove_stale_temporaries(&self) {
        let Ok(entries) = std::fs::read_dir(&self.path) else {
            return;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            let is_file = e.file_type().is_ok_and(|t| t.is_file() || t.is_symlink());
            if is_file && name.starts_with('.') && name.contains(".partial") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// The files of one analysis, written as temporaries and renamed into place together.
#[derive(Debug)]
pub struct Staged<'a> {
    dir: &'a OutputDir,
    name: String,
    /// `(temporary, final)` pairs, in the order they were made.
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged<'_> {
    /// The final path `DIR/NAME.EXT`.
    pub fn path(&self, ext: &str) -> PathBuf {
        self.dir.path.join(file_name(&self.name, ext))
    }

    /// Creates the temporary of `NAME.EXT` (fresh: whatever stood there is removed, never
    /// followed) and returns it open for writing, for streamed rows.
    pub fn create(&mut self, ext: &str) -> Result<File, OutputError> {
        let target = self.path(ext);
        let tmp = self.dir.path.join(partial_name(&self.name, ext));
        if std::fs::symlink_metadata(&tmp).is_ok() {
            std::fs::remove_file(&tmp).map_err(io_err(&tmp))?;
        }
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(io_err(&tmp))?;
        self.files.retain(|(_, f)| *f != target);
        self.files.push((tmp, target));
        Ok(file)
    }

    /// Stages `bytes` as `NAME.EXT`.
    pub fn write(&mut self, ext: &str, bytes: &[u8]) -> Result<(), OutputError> {
        use std::io::Write;
        let mut f = self.create(ext)?;
        let tmp = self.files.last().expect("just staged").0.clone();
        f.write_all(bytes).map_err(io_err(&tmp))?;
        f.sync_data().map_err(io_err(&tmp))
    }

    /// Stages `value` as pretty JSON in `NAME.json`.
    pub fn json<T: Serialize>(&mut self, value: &T) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(value).expect("results serialise");
        self.write("json", text.as_bytes())
    }

    /// Stages `NAME.svg` and `NAME.png` drawn by `draw` (which writes the path it is given).
    pub fn render(
        &mut self,
        draw: impl Fn(&Path) -> Result<(), crate::plot::PlotError>,
    ) -> Result<(), OutputError> {
        for ext in ["svg", "png"] {
            drop(self.create(ext)?);
            let tmp = self.files.last().expect("just staged").0.clone();
            draw(&tmp)?;
        }
        Ok(())
    }

    /// Renames every staged file into place; returns their names (`NAME.EXT`).
    pub fn commit(mut self) -> Result<Vec<String>, OutputError> {
        // What would make a rename fail is looked for first, so the files of an analysis are
        // put in place all together or not at all.
        for (_, target) in &self.files {
            if std::fs::symlink_metadata(target).is_ok_and(|m| m.is_dir()) {
                let e = std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a folder");
                return Err(io_err(target)(e));
            }
        }
        let mut names = Vec::new();
        while !self.files.is_empty() {
            let (tmp, target) = self.files.remove(0);
            if let Err(e) = std::fs::rename(&tmp, &target) {
                let _ = std::fs::remove_file(&tmp);
                // The rest are removed when `self` drops.
                return Err(io_err(&target)(e));
            }
            names.push(
                target
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            );
        }
        Ok(names)
    }
}

impl Drop for Staged<'_> {
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

fn file_name(name: &str, ext: &str) -> String {
    if ext.is_empty() {
        name.to_string()
    } else {
        format!("{name}.{ext}")
    }
}

/// `.NAME.partial.EXT`: the extension is kept, since the PNG encoder chooses its format by it.
fn partial_name(name: &str, ext: &str) -> String {
    if ext.is_empty() {
        format!(".{name}.partial")
    } else {
        format!(".{name}.partial.{ext}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A link planted at DIR/NAME.csv pointing outside the folder is replaced, never written
    /// through (issue 14, item 1).
    #[test]
    fn a_link_in_the_folder_is_replaced_not_followed() {
        let top = tempfile::tempdir().unwrap();
        let victim = top.path().join("victim.txt");
        std::fs::write(&victim, "keep me").unwrap();
        let out = top.path().join("o");
        std::fs::create_dir(&out).unwrap();
        std::os::unix::fs::symlink(&victim, out.join("frf.csv")).unwrap();
        std::os::unix::fs::symlink(&victim, out.join(".frf.partial.csv")).unwrap();
        let dir = OutputDir::open(&out).unwrap();
        let mut s = dir.stage("frf");
        s.write("csv", b"omega\n").unwrap();
        assert_eq!(s.commit().unwrap(), vec!["frf.csv".to_string()]);
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
        assert_eq!(
            std::fs::read_to_string(out.join("frf.csv")).unwrap(),
            "omega\n"
        );
        assert!(!std::fs::symlink_metadata(out.join("frf.csv"))
            .unwrap()
            .file_type()
            .is_symlink());
    }

    /// A second lock on the same folder is refused while the first is held, and granted after.
    #[test]
    fn one_run_at_a_time() {
        let top = tempfile::tempdir().unwrap();
        let first = OutputDir::open(top.path()).unwrap();
        assert!(matches!(
            OutputDir::open(top.path()),
            Err(OutputError::Locked { .. })
        ));
        drop(first);
        OutputDir::open(top.path()).unwrap();
    }

    /// An uncommitted stage leaves no temporary; stale temporaries of a killed run are
    /// removed when the folder is opened.
    #[test]
    fn no_temporary_survives() {
        let top = tempfile::tempdir().unwrap();
        std::fs::write(top.path().join(".old.partial.json"), "{").unwrap();
        let dir = OutputDir::open(top.path()).unwrap();
        assert!(!top.path().join(".old.partial.json").exists());
        {
            let mut s = dir.stage("a");
            s.write("json", b"{}").unwrap();
            assert!(top.path().join(".a.partial.json").exists());
        }
        let left: Vec<_> = std::fs::read_dir(top.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, vec![LOCK.to_string()]);
    }

    /// A dangling link given as the folder is named as such (it used to say "File exists").
    #[test]
    fn dangling_link_as_folder() {
        let top = tempfile::tempdir().unwrap();
        let link = top.path().join("out");
        std::os::unix::fs::symlink(top.path().join("nowhere"), &link).unwrap();
        let e = OutputDir::open(&link).unwrap_err().to_string();
        assert!(e.contains("does not exist"), "{e}");
    }
}
