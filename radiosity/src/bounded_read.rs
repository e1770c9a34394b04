//! Reading inputs of unknown size safely: a cap on what a stream may deliver, and text files
//! refused by their kind and size before they are read.

use std::io::Read;
use std::path::Path;

/// Largest scene, OBJ or MTL file [`crate::scene::loader::load_scene`] reads (1 GiB): far above any
/// mesh it can render in memory, and a bound on what a mistaken path (a huge unrelated file)
/// costs before it is refused.
pub const MAX_SCENE_FILE_BYTES: u64 = 1 << 30;

/// Reads all of `r`, refusing more than `limit` bytes with an [`std::io::ErrorKind::InvalidData`]
/// error that names the limit, so an endless stream (`/dev/zero`, a pipe that never closes)
/// costs at most `limit` bytes of memory instead of all of it.
///
/// ```
/// use radiosity::bounded_read::read_capped;
/// assert_eq!(read_capped(&b"abc"[..], 3).unwrap(), b"abc");
/// assert!(read_capped(&b"abcd"[..], 3).is_err());
/// ```
pub fn read_capped(r: impl Read, limit: u64) -> std::io::Result<Vec<u8>> {
    let mut buf = Vec::new();
    r.take(limit.saturating_add(1)).read_to_end(&mut buf)?;
    if buf.len() as u64 > limit {
        return Err(too_large(limit));
    }
    Ok(buf)
}

fn too_large(limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("larger than the limit of {limit} bytes"),
    )
}

/// Reads the regular file `path` as UTF-8 text of at most `limit` bytes. Anything else is
/// refused before it is read: a missing path as "not found", a device, FIFO or socket (whose
/// size is unknown, and which may never end) and a directory as not a regular file, a file
/// larger than `limit` by its size alone.
///
/// ```
/// use radiosity::bounded_read::read_text_file;
/// let e = read_text_file(std::path::Path::new("/dev/zero"), 1 << 20).unwrap_err();
/// assert!(e.to_string().contains("not a regular file"), "{e}");
/// ```
pub fn read_text_file(path: &Path, limit: u64) -> std::io::Result<String> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the file does not exist",
            ));
        }
        Err(e) => return Err(e),
    };
    if !meta.is_file() {
        // Reading a FIFO would block and a device may never end: refuse them unopened.
        let kind = if meta.is_dir() {
            "a directory"
        } else {
            "a FIFO, socket or device"
        };
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("not a regular file (it is {kind})"),
        ));
    }
    if meta.len() > limit {
        return Err(too_large(limit));
    }
    // The size can grow between the check and the read: the read is capped as well.
    let bytes = read_capped(std::fs::File::open(path)?, limit)?;
    String::from_utf8(bytes)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
}
