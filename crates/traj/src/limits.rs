//! Limits on what a text input may hold, so that a hostile file is an error naming its
//! line, never an allocation the process dies of.

use std::io::Read;
use std::path::Path;

use crate::Error;

/// The longest line any text format may have (a trajectory row is under 200 bytes; a
/// TrajNet++ track line or an explanation line a few kilobytes).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The longest id of a person or POI, or name of a scene or action.
pub const MAX_ID_BYTES: usize = 4096;

fn too_long(path: &Path, line: u64) -> Error {
    Error::Malformed {
        path: path.to_path_buf(),
        line,
        message: format!("a line longer than {MAX_LINE_BYTES} bytes (no row of any format is)"),
    }
}

/// `Ok` when no line of `bytes` is longer than [`MAX_LINE_BYTES`].
pub fn check_lines(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    for (k, line) in bytes.split(|&b| b == b'\n').enumerate() {
        if line.len() > MAX_LINE_BYTES {
            return Err(too_long(path, k as u64 + 1));
        }
    }
    Ok(())
}

/// `Ok` when `id` (of a `what`, at `line`) is at most [`MAX_ID_BYTES`] long.
pub fn check_id(path: &Path, line: u64, what: &str, id: &str) -> Result<(), Error> {
    if id.len() > MAX_ID_BYTES {
        return Err(Error::Malformed {
            path: path.to_path_buf(),
            line,
            message: format!(
                "a {what} of {} bytes; at most {MAX_ID_BYTES} are allowed",
                id.len()
            ),
        });
    }
    Ok(())
}

/// A reader that fails, naming the line, once a line passes [`MAX_LINE_BYTES`]: a stream
/// (a pipe, stdin) is then never read into one huge buffer.
#[derive(Debug)]
pub struct LineLimit<R> {
    inner: R,
    run: usize,
    line: u64,
}

impl<R> LineLimit<R> {
    pub fn new(inner: R) -> Self {
        Self {
            inner,
            run: 0,
            line: 1,
        }
    }
}

impl<R: Read> Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == b'\n' {
                self.run = 0;
                self.line += 1;
            } else {
                self.run += 1;
                if self.run > MAX_LINE_BYTES {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("line {}: longer than {MAX_LINE_BYTES} bytes", self.line),
                    ));
                }
            }
        }
        Ok(n)
    }
}

/// Reads all of `input` (a stream named `path`) as UTF-8 text under [`LineLimit`].
pub fn read_text(path: &Path, input: impl Read) -> Result<String, Error> {
    let mut bytes = Vec::new();
    LineLimit::new(input)
        .read_to_end(&mut bytes)
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    utf8(path, bytes)
}

/// The bytes as text, or an error naming the line of the first byte that is not UTF-8.
pub(crate) fn utf8(path: &Path, bytes: Vec<u8>) -> Result<String, Error> {
    check_lines(path, &bytes)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        Error::Malformed {
            path: path.to_path_buf(),
            line,
            message: format!("byte {} is not UTF-8 text", at + 1),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_past_the_limit_is_an_error_naming_it() {
        let p = Path::new("x");
        let mut text = b"a,b\n1,2\n".to_vec();
        assert!(check_lines(p, &text).is_ok());
        text.extend(std::iter::repeat_n(b'x', MAX_LINE_BYTES + 1));
        let e = check_lines(p, &text).unwrap_err().to_string();
        assert!(e.starts_with("x:3: a line longer"), "{e}");
        let e = read_text(p, &text[..]).unwrap_err();
        assert!(format!("{e:#}").contains('x'));
        let mut out = Vec::new();
        let r = LineLimit::new(&text[..]).read_to_end(&mut out);
        assert!(r.unwrap_err().to_string().contains("line 3"));
        assert!(check_id(p, 2, "person id", &"y".repeat(MAX_ID_BYTES + 1)).is_err());
        assert!(check_id(p, 2, "person id", "p1").is_ok());
    }
}
