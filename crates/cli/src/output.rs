//! Writing output files so that nothing is left half-written: animation
//! clips are streamed frame by frame (never whole in memory), other outputs
//! are rendered in memory first; two outputs naming the same file are refused
//! before anything is written; regular files are written to a temporary
//! file beside their target and renamed into place only when every one is
//! complete. A symlink is written through (its target is replaced, the link
//! stays); a file that is not a regular one (a pipe, `/dev/stdout`, a
//! terminal) and `-` (standard output) are written to directly, since a
//! rename would put a regular file in their place.

use std::io::Write;
use std::path::{Path, PathBuf};

use gestus_clip::Clip;
use gestus_export::Format;

use crate::failure::Failure;

/// One output file, not yet written.
pub struct Rendered<'a> {
    pub path: PathBuf,
    pub content: Content<'a>,
}

/// What an output file holds.
pub enum Content<'a> {
    /// Bytes already in memory (feedback, audio, plots).
    Bytes(Vec<u8>),
    /// A clip, encoded as it is written.
    Clip(&'a Clip, Format),
}

impl Content<'_> {
    /// Writes the content to `out`; the message says why it could not.
    pub fn write_to(&self, mut out: impl Write) -> Result<(), String> {
        match self {
            Content::Bytes(bytes) => out
                .write_all(bytes)
                .and_then(|()| out.flush())
                .map_err(|e| format!("cannot write: {e}")),
            Content::Clip(clip, format) => {
                gestus_export::write(clip, *format, out).map_err(|e| e.to_string())
            }
        }
    }
}

/// One output per path for `clip` (format from the extension).
pub fn render_clip<'a>(clip: &'a Clip, outputs: &[PathBuf]) -> Result<Vec<Rendered<'a>>, Failure> {
    let mut rendered = Vec::with_capacity(outputs.len());
    for path in outputs {
        let format = Format::from_path(path).ok_or_else(|| {
            Failure::BadInput(format!(
                "{}: unknown output format; expected a file name ending in .bvh, .glb, .vrma or .json",
                path.display()
            ))
        })?;
        rendered.push(Rendered {
            path: path.clone(),
            content: Content::Clip(clip, format),
        });
    }
    Ok(rendered)
}

/// Renders `clip` once per output path (format from the extension) and writes
/// all files; if any fails, no regular file is replaced.
pub fn write_clip(clip: &Clip, outputs: &[PathBuf]) -> Result<(), Failure> {
    check_distinct(outputs.iter().map(PathBuf::as_path))?;
    write_all(&render_clip(clip, outputs)?)
}

/// Whether `path` means standard output.
fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// What a path names, for telling whether two outputs are one file.
#[derive(Debug, PartialEq, Eq)]
enum Identity {
    /// An existing file (device and inode), reached through any links.
    #[cfg(unix)]
    Existing(u64, u64),
    /// A file still to be made: its directory's real path and its name.
    Path(PathBuf),
}

fn identity(path: &Path) -> Identity {
    let path = if is_stdout(path) {
        Path::new("/dev/stdout")
    } else {
        path
    };
    #[cfg(unix)]
    if let Ok(meta) = std::fs::metadata(path) {
        use std::os::unix::fs::MetadataExt;
        return Identity::Existing(meta.dev(), meta.ino());
    }
    let resolved = resolve_links(path);
    let dir = match resolved.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
    Identity::Path(match resolved.file_name() {
        Some(name) => dir.join(name),
        None => resolved,
    })
}

/// Refuses (bad input, exit 2) two outputs that name the same file, under
/// any spelling or link, before anything is written.
pub fn check_distinct<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<(), Failure> {
    let mut seen: Vec<(&Path, Identity)> = Vec::new();
    for path in paths {
        let id = identity(path);
        if let Some((first, _)) = seen.iter().find(|(_, other)| *other == id) {
            let same = if *first == path {
                format!("{} is given twice", path.display())
            } else {
                format!(
                    "{} and {} are the same file",
                    first.display(),
                    path.display()
                )
            };
            return Err(Failure::BadInput(format!(
                "{same}: give each output its own file (nothing was written)"
            )));
        }
        seen.push((path, id));
    }
    Ok(())
}

/// `path` with symlinks followed to the file they name (which may not
/// exist yet), so that writing replaces the target and keeps the link.
fn resolve_links(path: &Path) -> PathBuf {
    let mut current = path.to_path_buf();
    // A loop of links ends at the limit the kernel also uses.
    for _ in 0..40 {
        match std::fs::read_link(&current) {
            Ok(target) => {
                current = match current.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            Err(_) => break,
        }
    }
    current
}

/// How one output reaches its file.
enum Target {
    /// Standard output.
    Stdout,
    /// A pipe, device or terminal: written as it is.
    Direct(PathBuf),
    /// A regular file (or one still to be made): through a temporary file.
    Replace(PathBuf),
}

fn target(path: &Path) -> Target {
    if is_stdout(path) {
        return Target::Stdout;
    }
    // The kernel follows every link (also /dev/stdout's, through /proc).
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => {
            Target::Replace(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()))
        }
        Ok(meta) if !meta.is_dir() => Target::Direct(path.to_path_buf()),
        // A new file, perhaps through a dangling link.
        _ => Target::Replace(resolve_links(path)),
    }
}

/// The temporary file `path` is written to before it is renamed.
fn partial_path(path: &Path) -> Result<PathBuf, Failure> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Failure::BadInput(format!("{}: not a file name", path.display())))?;
    Ok(dir.join(format!(".{}.partial", name.to_string_lossy())))
}

fn cannot_write(path: &Path, e: impl std::fmt::Display) -> Failure {
    Failure::Environment(format!("{}: {e}", path.display()))
}

/// One output being written: its bytes go to a staging file (beside a
/// regular target, to be renamed over it; for a pipe, a device or standard
/// output, a nameless temporary file, to be copied there), which
/// [`commit`] puts in place. Dropped without a commit, it leaves nothing
/// behind.
pub struct Staged {
    /// The output as the user named it.
    pub path: PathBuf,
    file: std::fs::File,
    place: Place,
    committed: bool,
}

/// Where a staging file goes when every output is complete.
enum Place {
    /// Renamed from `tmp` over `target`.
    Rename { tmp: PathBuf, target: PathBuf },
    /// Copied to standard output.
    Stdout,
    /// Copied into a pipe, device or terminal.
    Direct(PathBuf),
}

/// A file open for reading and writing whose name is removed at once: it
/// lives as long as its handle, so nothing is left whatever happens.
fn nameless(dir: &Path, stem: &str) -> std::io::Result<std::fs::File> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let path = dir.join(format!(".{stem}.{}.{n}.partial", std::process::id()));
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(&path)?;
    std::fs::remove_file(&path)?;
    Ok(file)
}

impl Staged {
    /// Opens the staging file of `path` (check the paths with
    /// [`check_distinct`] first).
    pub fn open(path: &Path) -> Result<Staged, Failure> {
        let (file, place) = match target(path) {
            Target::Replace(resolved) => {
                let tmp = partial_path(&resolved)?;
                let file = std::fs::OpenOptions::new()
                    .read(true)
                    .write(true)
                    .create(true)
                    .truncate(true)
                    .open(&tmp)
                    .map_err(|e| cannot_write(path, format!("cannot write: {e}")))?;
                let place = Place::Rename {
                    tmp,
                    target: resolved,
                };
                (file, place)
            }
            other => {
                let file = nameless(&std::env::temp_dir(), "gestus-output").map_err(|e| {
                    cannot_write(path, format!("cannot make a temporary file: {e}"))
                })?;
                let place = match other {
                    Target::Direct(p) => Place::Direct(p),
                    _ => Place::Stdout,
                };
                (file, place)
            }
        };
        Ok(Staged {
            path: path.to_path_buf(),
            file,
            place,
            committed: false,
        })
    }

    /// The staging file, to write the output into.
    pub fn file(&mut self) -> &mut std::fs::File {
        &mut self.file
    }

    /// Another handle on the staging file (the same file and position),
    /// for an encoder that owns its writer.
    pub fn handle(&self) -> Result<std::fs::File, String> {
        self.file
            .try_clone()
            .map_err(|e| format!("{}: cannot write: {e}", self.path.display()))
    }

    /// A nameless temporary file beside the staging file (on the same file
    /// system), for a part of the output written out of order.
    pub fn scratch(&self) -> Result<std::fs::File, Failure> {
        let dir = match &self.place {
            Place::Rename { tmp, .. } => tmp
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
            Place::Stdout | Place::Direct(_) => std::env::temp_dir(),
        };
        nameless(&dir, "gestus-scratch")
            .map_err(|e| cannot_write(&self.path, format!("cannot make a temporary file: {e}")))
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let (false, Place::Rename { tmp, .. }) = (self.committed, &self.place) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Puts every staged output in place: first the pipes, devices and
/// standard output, which cannot be taken back, then the regular files by
/// renaming. If one fails, the regular files not yet renamed are left
/// untouched (their staging files removed).
pub fn commit(mut staged: Vec<Staged>) -> Result<(), Failure> {
    use std::io::{Seek, SeekFrom};
    for s in staged.iter_mut() {
        let copied = match &s.place {
            Place::Rename { .. } => continue,
            Place::Stdout => s
                .file
                .seek(SeekFrom::Start(0))
                .and_then(|_| std::io::copy(&mut s.file, &mut std::io::stdout().lock()))
                .and_then(|_| std::io::stdout().flush()),
            Place::Direct(path) => {
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .and_then(|mut out| {
                        s.file.seek(SeekFrom::Start(0))?;
                        std::io::copy(&mut s.file, &mut out)?;
                        out.flush()
                    })
            }
        };
        copied.map_err(|e| cannot_write(&s.path, format!("cannot write: {e}")))?;
    }
    for s in staged.iter_mut() {
        if let Place::Rename { tmp, target } = &s.place {
            std::fs::rename(tmp, target).map_err(|e| cannot_write(&s.path, e))?;
        }
        s.committed = true;
    }
    Ok(())
}

/// Writes every file: two naming one file are refused first; every
/// content is then written to its staging file, and if one cannot be
/// written none of the targets is touched; then [`commit`].
pub fn write_all(files: &[Rendered]) -> Result<(), Failure> {
    check_distinct(files.iter().map(|f| f.path.as_path()))?;
    commit(stage(files)?)
}

/// Writes every content to its staging file; if one cannot be written,
/// the others are removed.
pub fn stage(files: &[Rendered]) -> Result<Vec<Staged>, Failure> {
    let mut staged = Vec::with_capacity(files.len());
    for file in files {
        let mut s = Staged::open(&file.path)?;
        file.content
            .write_to(s.file())
            .map_err(|e| cannot_write(&file.path, e))?;
        staged.push(s);
    }
    Ok(staged)
}

/// Writes `bytes` to `path` as [`write_all`] does.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    write_all(&[Rendered {
        path: path.to_path_buf(),
        content: Content::Bytes(bytes.to_vec()),
    }])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("gestus-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn rendered(path: &Path, text: &str) -> Rendered<'static> {
        Rendered {
            path: path.to_path_buf(),
            content: Content::Bytes(text.as_bytes().to_vec()),
        }
    }

    #[test]
    fn the_same_file_twice_is_refused_before_anything_is_written() {
        let dir = scratch("twice");
        let a = dir.join("a.bvh");
        let e = write_all(&[rendered(&a, "1"), rendered(&a, "2")]).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("a.bvh is given twice"), "{e}");
        assert!(!a.exists(), "nothing is written");
        // Another spelling of the same new file, and a link to an existing one.
        let other = dir.join(".").join("a.bvh");
        assert_eq!(
            write_all(&[rendered(&a, "1"), rendered(&other, "2")])
                .unwrap_err()
                .exit_code(),
            2
        );
        std::fs::write(&a, "old").unwrap();
        let link = dir.join("link.bvh");
        std::os::unix::fs::symlink(&a, &link).unwrap();
        let e = write_all(&[rendered(&a, "1"), rendered(&link, "2")]).unwrap_err();
        assert!(e.to_string().contains("are the same file"), "{e}");
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old");
    }

    #[test]
    fn a_symlink_is_written_through_and_stays_a_link() {
        let dir = scratch("link");
        let real = dir.join("real.xml");
        std::fs::write(&real, "old").unwrap();
        let link = dir.join("feedback.xml");
        std::os::unix::fs::symlink("real.xml", &link).unwrap();
        write_atomically(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        // A dangling link makes its target.
        let dangling = dir.join("dangling.xml");
        std::os::unix::fs::symlink("made.xml", &dangling).unwrap();
        write_atomically(&dangling, b"made").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("made.xml")).unwrap(),
            "made"
        );
    }

    #[test]
    fn a_pipe_is_written_to_and_not_replaced() {
        let dir = scratch("fifo");
        let fifo = dir.join("out.xml");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
        };
        write_atomically(&fifo, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), "through the pipe");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    }
}
