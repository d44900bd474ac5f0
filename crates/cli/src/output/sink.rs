//! Output files: where bytes go ([`Sink`]: standard output, a temporary
//! file renamed on success, or a device written directly) and the check
//! that no output is an input or another output ([`check_distinct`]).

use std::io::{self, Seek, Write};
use std::path::{Path, PathBuf};

/// Where output goes: standard output, a temporary file beside the target
/// that becomes the target only on [`Sink::finish`], or (for a character
/// device or a FIFO) the target itself. A sink dropped without `finish`
/// deletes its temporary file, so a failed run leaves no partial output
/// file.
///
/// What [`Sink::create`] does with each kind of target:
///
/// | target | written to |
/// |---|---|
/// | `None`, `-` | standard output |
/// | a regular file, or nothing yet | a temporary file in the same directory, renamed onto it on `finish` (the old file keeps its permissions) |
/// | a symbolic link | the file it points to, the same way (the link stays a link) |
/// | a character device (`/dev/null`), a FIFO | directly: no temporary file, no rename (nothing to rewind) |
/// | a read-only file (no write permission bit, or not writable by this user) | refused: `PermissionDenied` |
/// | a directory, a block device, a socket | refused |
///
/// ```
/// use magfix_cli::output::Sink;
/// use std::io::Write;
/// let dir = tempfile::tempdir()?;
/// let target = dir.path().join("out.csv");
/// {
///     let mut sink = Sink::create(Some(&target))?;
///     sink.write_all(b"partial\n")?;
///     // Dropped without `finish` (a failed run): no output file.
/// }
/// assert!(!target.exists());
/// assert_eq!(std::fs::read_dir(dir.path())?.count(), 0);
/// # Ok::<(), std::io::Error>(())
/// ```
pub enum Sink {
    /// Standard output.
    Stdout(io::Stdout),
    /// A temporary file and its final path.
    File {
        /// The temporary file (in the target's directory).
        tmp: tempfile::NamedTempFile,
        /// The final path (symbolic links resolved: the file they point to).
        target: PathBuf,
    },
    /// A character device or a FIFO, written directly.
    Direct {
        /// The open target.
        file: std::fs::File,
        /// Its path (symbolic links resolved).
        target: PathBuf,
    },
    /// Discard everything (for commands that only read).
    Null,
}

impl Sink {
    /// Standard output for `None` or `-`; else the target as the table of
    /// [`Sink`] says. A FIFO is opened here, so this waits for its reader.
    ///
    /// ```
    /// use std::io::Write;
    /// let dir = tempfile::tempdir()?;
    /// let target = dir.path().join("out.csv");
    /// let mut sink = magfix_cli::output::Sink::create(Some(&target))?;
    /// sink.write_all(b"a\n")?;
    /// assert!(!target.exists());
    /// sink.finish()?;
    /// assert_eq!(std::fs::read(&target)?, b"a\n");
    /// // A directory is not a place to write to.
    /// assert!(magfix_cli::output::Sink::create(Some(dir.path())).is_err());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn create(path: Option<&Path>) -> io::Result<Sink> {
        let p = match path {
            None => return Ok(Sink::Stdout(io::stdout())),
            Some(p) if p.as_os_str() == "-" => return Ok(Sink::Stdout(io::stdout())),
            Some(p) => p,
        };
        let target = resolve_links(p)?;
        match std::fs::metadata(&target) {
            Ok(m) => {
                let ft = m.file_type();
                if ft.is_dir() {
                    return Err(io::Error::new(
                        io::ErrorKind::IsADirectory,
                        "is a directory",
                    ));
                }
                if is_stream_device(&ft) {
                    let file = std::fs::OpenOptions::new().write(true).open(&target)?;
                    return Ok(Sink::Direct { file, target });
                }
                if !ft.is_file() {
                    return Err(io::Error::new(
                        io::ErrorKind::Unsupported,
                        "not a regular file, character device or FIFO (magfix writes only those)",
                    ));
                }
                check_writable(&target, &m)?;
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let tmp = tempfile::Builder::new()
            .prefix(".magfix-")
            .suffix(".tmp")
            .tempfile_in(&dir)?;
        Ok(Sink::File { tmp, target })
    }

    /// `true` when the output can be rewound ([`Sink::rewind`]).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// assert!(!Sink::create(None)?.can_rewind());
    /// assert!(!Sink::create(Some("-".as_ref()))?.can_rewind());
    /// assert!(Sink::Null.can_rewind());
    /// # #[cfg(unix)]
    /// assert!(!Sink::create(Some("/dev/null".as_ref()))?.can_rewind());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn can_rewind(&self) -> bool {
        matches!(self, Sink::File { .. } | Sink::Null)
    }

    /// Discards everything written so far (temporary files only).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// use std::io::Write;
    /// let dir = tempfile::tempdir()?;
    /// let target = dir.path().join("out.csv");
    /// let mut sink = Sink::create(Some(&target))?;
    /// sink.write_all(b"first try\n")?;
    /// sink.rewind()?;
    /// sink.write_all(b"second\n")?;
    /// sink.finish()?;
    /// assert_eq!(std::fs::read(&target)?, b"second\n");
    /// assert!(Sink::create(None)?.rewind().is_err());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn rewind(&mut self) -> io::Result<()> {
        match self {
            Sink::File { tmp, .. } => {
                let f = tmp.as_file_mut();
                f.set_len(0)?;
                f.rewind()?;
                Ok(())
            }
            Sink::Null => Ok(()),
            Sink::Stdout(_) => Err(io::Error::other("standard output cannot be rewound")),
            Sink::Direct { .. } => Err(io::Error::other(
                "a character device or FIFO cannot be rewound",
            )),
        }
    }

    /// Flushes, and moves a temporary file to its target (keeping the
    /// permissions of a file it replaces, else read/write for the owner and
    /// readable by others).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// use std::io::Write;
    /// let dir = tempfile::tempdir()?;
    /// let target = dir.path().join("out.csv");
    /// std::fs::write(&target, "old contents\n")?;
    /// let mut sink = Sink::create(Some(&target))?;
    /// sink.write_all(b"new\n")?;
    /// // Until `finish`, the old file is untouched.
    /// assert_eq!(std::fs::read(&target)?, b"old contents\n");
    /// sink.finish()?;
    /// assert_eq!(std::fs::read(&target)?, b"new\n");
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn finish(self) -> io::Result<()> {
        match self {
            Sink::Stdout(mut s) => s.flush(),
            Sink::Null => Ok(()),
            Sink::Direct { mut file, .. } => file.flush(),
            Sink::File { mut tmp, target } => {
                tmp.flush()?;
                let perms = match std::fs::metadata(&target) {
                    Ok(m) => Some(m.permissions()),
                    Err(_) => default_permissions(),
                };
                if let Some(p) = perms {
                    tmp.as_file().set_permissions(p)?;
                }
                tmp.persist(&target).map_err(|e| e.error)?;
                Ok(())
            }
        }
    }
}

/// Follows symbolic links from `p` to the path they end at (which need not
/// exist: a dangling link names the file to create). Relative links are
/// resolved against the link's directory.
fn resolve_links(p: &Path) -> io::Result<PathBuf> {
    let mut p = p.to_path_buf();
    // The kernel's own limit (ELOOP after 40 links).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

#[cfg(unix)]
fn is_stream_device(ft: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    ft.is_char_device() || ft.is_fifo()
}

#[cfg(not(unix))]
fn is_stream_device(_: &std::fs::FileType) -> bool {
    false
}

/// Refuses to replace a file the user could not write in place, as `cp`
/// would: one without any write permission bit (checked on the bits, so
/// that it holds for root too, whom the kernel lets write anything), or one
/// this user cannot open for writing. Nothing is written or truncated.
fn check_writable(target: &Path, m: &std::fs::Metadata) -> io::Result<()> {
    let denied = |why: String| io::Error::new(io::ErrorKind::PermissionDenied, why);
    if m.permissions().readonly() {
        return Err(denied(format!(
            "Permission denied: the file is read-only{}; magfix does not replace it",
            mode_suffix(m)
        )));
    }
    match std::fs::OpenOptions::new().write(true).open(target) {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::PermissionDenied => Err(denied(format!(
            "Permission denied: this user cannot write the file{}; magfix does not replace it",
            mode_suffix(m)
        ))),
        Err(e) => Err(e),
    }
}

#[cfg(unix)]
fn mode_suffix(m: &std::fs::Metadata) -> String {
    use std::os::unix::fs::PermissionsExt;
    format!(" (mode {:04o})", m.permissions().mode() & 0o7777)
}

#[cfg(not(unix))]
fn mode_suffix(_: &std::fs::Metadata) -> String {
    String::new()
}

#[cfg(unix)]
fn default_permissions() -> Option<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Some(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn default_permissions() -> Option<std::fs::Permissions> {
    None
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Sink::Stdout(s) => s.write(buf),
            Sink::File { tmp, .. } => tmp.write(buf),
            Sink::Direct { file, .. } => file.write(buf),
            Sink::Null => Ok(buf.len()),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.lock().write_all(buf),
            Sink::File { tmp, .. } => tmp.write_all(buf),
            Sink::Direct { file, .. } => file.write_all(buf),
            Sink::Null => Ok(()),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File { tmp, .. } => tmp.flush(),
            Sink::Direct { file, .. } => file.flush(),
            Sink::Null => Ok(()),
        }
    }
}

/// Writes `bytes` to `path` atomically (temporary file beside it, renamed on
/// success; see [`Sink::create`] for links and special files).
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let p = dir.path().join("s.json");
/// magfix_cli::output::write_atomic(&p, b"[]")?;
/// assert_eq!(std::fs::read(&p)?, b"[]");
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut s = Sink::create(Some(path))?;
    s.write_all(bytes)?;
    s.finish()
}

/// One file a command reads or writes, for [`check_distinct`].
///
/// ```
/// use magfix_cli::output::{check_distinct, Endpoint, FileArg};
/// use std::path::Path;
/// assert_eq!(FileArg::input(Path::new("in.csv")), FileArg::Path(Path::new("in.csv")));
/// // Reading standard input while writing standard output is fine; two
/// // outputs to standard output clash.
/// let stdin = Endpoint { name: "standard input".into(), file: FileArg::Stdin, output: false };
/// let out = |n: &str| Endpoint { name: n.into(), file: FileArg::Stdout, output: true };
/// assert!(check_distinct(&[stdin, out("-o -")]).is_ok());
/// assert!(check_distinct(&[out("-o -"), out("--summary -")]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileArg<'a> {
    /// A path as given on the command line (`-` is standard input for an
    /// input, standard output for an output).
    Path(&'a Path),
    /// Standard input.
    Stdin,
    /// Standard output.
    Stdout,
}

impl<'a> FileArg<'a> {
    /// An input argument: `-` is standard input.
    ///
    /// ```
    /// use magfix_cli::output::FileArg;
    /// assert_eq!(FileArg::input("-".as_ref()), FileArg::Stdin);
    /// ```
    pub fn input(p: &'a Path) -> Self {
        if p.as_os_str() == "-" {
            FileArg::Stdin
        } else {
            FileArg::Path(p)
        }
    }

    /// An output argument: absent or `-` is standard output.
    ///
    /// ```
    /// use magfix_cli::output::FileArg;
    /// assert_eq!(FileArg::output(None), FileArg::Stdout);
    /// assert_eq!(FileArg::output(Some("-".as_ref())), FileArg::Stdout);
    /// ```
    pub fn output(p: Option<&'a Path>) -> Self {
        match p {
            Some(p) if p.as_os_str() != "-" => FileArg::Path(p),
            _ => FileArg::Stdout,
        }
    }
}

/// A file of a command with its role, for [`check_distinct`].
///
/// ```
/// use magfix_cli::output::{check_distinct, Endpoint};
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("in.csv");
/// std::fs::write(&input, "gx\n")?;
/// // An output that is the input is refused, naming both.
/// let err = check_distinct(&[Endpoint::input(&input), Endpoint::output("-o", Some(&input))]).unwrap_err();
/// assert!(err.overwrites_input);
/// assert_eq!(err.first, format!("the input {}", input.display()));
/// assert_eq!(err.second, format!("-o {}", input.display()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Endpoint<'a> {
    /// How messages name it, e.g. `the input in.csv` or `--summary s.json`.
    pub name: String,
    /// The file.
    pub file: FileArg<'a>,
    /// `true` for a file the command writes.
    pub output: bool,
}

impl<'a> Endpoint<'a> {
    /// An input, named `the input NAME` (or `standard input`).
    ///
    /// ```
    /// use magfix_cli::output::Endpoint;
    /// assert_eq!(Endpoint::input("in.csv".as_ref()).name, "the input in.csv");
    /// assert_eq!(Endpoint::input("-".as_ref()).name, "standard input");
    /// ```
    pub fn input(p: &'a Path) -> Self {
        Self::input_as("the input", p)
    }

    /// An input named `WHAT NAME` (e.g. `the --truth file t.csv`).
    ///
    /// ```
    /// use magfix_cli::output::Endpoint;
    /// assert_eq!(Endpoint::input_as("--truth", "t.csv".as_ref()).name, "--truth t.csv");
    /// ```
    pub fn input_as(what: &str, p: &'a Path) -> Self {
        let file = FileArg::input(p);
        let name = match file {
            FileArg::Path(p) => format!("{what} {}", p.display()),
            _ => "standard input".to_string(),
        };
        Self {
            name,
            file,
            output: false,
        }
    }

    /// An output given by option `flag` (`None` or `-`: standard output).
    ///
    /// ```
    /// use magfix_cli::output::Endpoint;
    /// assert_eq!(Endpoint::output("-o", Some("out.csv".as_ref())).name, "-o out.csv");
    /// assert_eq!(Endpoint::output("-o", None).name, "standard output");
    /// assert_eq!(Endpoint::output("--summary", Some("-".as_ref())).name, "--summary - (standard output)");
    /// ```
    pub fn output(flag: &str, p: Option<&'a Path>) -> Self {
        let file = FileArg::output(p);
        let name = match (file, p) {
            (FileArg::Path(p), _) => format!("{flag} {}", p.display()),
            (_, Some(_)) => format!("{flag} - (standard output)"),
            (_, None) => "standard output".to_string(),
        };
        Self {
            name,
            file,
            output: true,
        }
    }
}

/// Two files of a command that are one file, where one of them is written.
///
/// ```
/// use magfix_cli::output::{check_distinct, Endpoint};
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("in.csv");
/// std::fs::write(&input, "gx,gy,gz,bx,by,bz\n")?;
/// let same = dir.path().join(".").join("in.csv");
/// let err = check_distinct(&[Endpoint::input(&input), Endpoint::output("-o", Some(&same))]).unwrap_err();
/// assert!(err.overwrites_input);
/// assert!(err.to_string().contains("is the same file as the input"));
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", same_file_message(self))]
pub struct SameFile {
    /// The earlier of the two (as [`Endpoint::name`]).
    pub first: String,
    /// The later one (always an output).
    pub second: String,
    /// `true` when `first` is an input.
    pub overwrites_input: bool,
}

fn same_file_message(e: &SameFile) -> String {
    if e.overwrites_input {
        format!(
            "{} is the same file as {}: refusing to overwrite an input (write the output to another file)",
            e.second, e.first
        )
    } else {
        format!(
            "{} and {} are the same file: each output needs a file of its own",
            e.first, e.second
        )
    }
}

/// What identifies a file: its device and inode when it exists, else the
/// path it would be created at (canonical directory and name).
#[derive(Debug, Clone, PartialEq, Eq)]
enum FileKey {
    /// An existing file. Character devices (`/dev/null`, a terminal) may be
    /// shared: nothing kept in them can be overwritten.
    Node { dev: u64, ino: u64, shareable: bool },
    /// A path that does not exist yet.
    New(PathBuf),
}

#[cfg(unix)]
fn node_key(m: &std::fs::Metadata) -> FileKey {
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    FileKey::Node {
        dev: m.dev(),
        ino: m.ino(),
        shareable: m.file_type().is_char_device(),
    }
}

/// The key of a path, following links; `None` when it cannot be known (a
/// missing directory: opening or creating it fails later with its own
/// message).
fn path_key(p: &Path) -> Option<FileKey> {
    #[cfg(unix)]
    if let Ok(m) = std::fs::metadata(p) {
        return Some(node_key(&m));
    }
    #[cfg(not(unix))]
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(FileKey::New(c));
    }
    let real = resolve_links(p).ok()?;
    let name = real.file_name()?;
    let dir = match real.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(FileKey::New(std::fs::canonicalize(dir).ok()?.join(name)))
}

/// The key of standard input or output (`fd` 0 or 1).
#[cfg(unix)]
fn stdio_key(stdout: bool) -> Option<FileKey> {
    use std::os::fd::AsFd;
    let fd = if stdout {
        io::stdout().as_fd().try_clone_to_owned()
    } else {
        io::stdin().as_fd().try_clone_to_owned()
    };
    let m = std::fs::File::from(fd.ok()?).metadata().ok()?;
    Some(node_key(&m))
}

#[cfg(not(unix))]
fn stdio_key(_: bool) -> Option<FileKey> {
    None
}

fn key(f: FileArg) -> Option<FileKey> {
    match f {
        FileArg::Path(p) => path_key(p),
        FileArg::Stdin => stdio_key(false),
        FileArg::Stdout => stdio_key(true),
    }
}

/// Refuses, before anything is read or written, an output that is the same
/// file as an input or as another output: the same device and inode
/// (whatever the spelling: `./in.csv`, a symbolic link, a hard link;
/// standard input or output redirected from or to the file included), or,
/// for outputs that do not exist yet, the same canonical directory and name.
/// Two outputs to standard output clash too. Character devices such as
/// `/dev/null` or a terminal may be shared; inputs may share a file.
///
/// ```
/// use magfix_cli::output::{check_distinct, Endpoint};
/// let dir = tempfile::tempdir()?;
/// let a = dir.path().join("x.csv");
/// let b = dir.path().join(".").join("x.csv");
/// // Neither exists yet, but both would be the same new file.
/// let err = check_distinct(&[Endpoint::output("-o", Some(&a)), Endpoint::output("--summary", Some(&b))]).unwrap_err();
/// assert!(!err.overwrites_input);
/// // Distinct files are fine.
/// let c = dir.path().join("s.json");
/// check_distinct(&[Endpoint::output("-o", Some(&a)), Endpoint::output("--summary", Some(&c))])?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check_distinct(files: &[Endpoint]) -> Result<(), SameFile> {
    let keys: Vec<Option<FileKey>> = files.iter().map(|f| key(f.file)).collect();
    for (j, b) in files.iter().enumerate() {
        for (i, a) in files[..j].iter().enumerate() {
            if !a.output && !b.output {
                continue;
            }
            let both_stdout =
                a.output && b.output && a.file == FileArg::Stdout && b.file == FileArg::Stdout;
            let same = both_stdout
                || match (&keys[i], &keys[j]) {
                    (
                        Some(FileKey::Node {
                            shareable: true, ..
                        }),
                        _,
                    ) => false,
                    (Some(ka), Some(kb)) => ka == kb,
                    _ => false,
                };
            if same {
                // An input is named first.
                let (first, second) = if b.output { (a, b) } else { (b, a) };
                return Err(SameFile {
                    first: first.name.clone(),
                    second: second.name.clone(),
                    overwrites_input: !first.output,
                });
            }
        }
    }
    Ok(())
}
