//! The byte sink of the streaming writers: frames are formatted straight
//! into one buffer of about [`CHUNK`] bytes, which is handed to the
//! underlying `io::Write` whenever it fills, so a file is written in large
//! chunks as its frames are formatted and never has to fit in memory (and
//! no line is copied twice).

use std::io::Write;

use crate::error::ExportError;

/// Bytes handed to the underlying writer at a time.
const CHUNK: usize = 1 << 16;

pub(crate) struct Stream<W: Write> {
    out: W,
    /// What is formatted and not yet written.
    pub buf: Vec<u8>,
}

impl<W: Write> Stream<W> {
    pub fn new(out: W) -> Stream<W> {
        Stream {
            out,
            buf: Vec::with_capacity(CHUNK + CHUNK / 4),
        }
    }

    /// Call after each record (a frame's line): writes the buffer out once
    /// it holds a chunk.
    pub fn record_done(&mut self) -> Result<(), ExportError> {
        if self.buf.len() >= CHUNK {
            self.out.write_all(&self.buf).map_err(write_error)?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Writes what is buffered, flushes the writer and hands it back.
    pub fn into_inner(mut self) -> Result<W, ExportError> {
        self.out.write_all(&self.buf).map_err(write_error)?;
        self.buf.clear();
        self.out.flush().map_err(write_error)?;
        Ok(self.out)
    }
}

pub(crate) fn write_error(e: std::io::Error) -> ExportError {
    ExportError::Write {
        message: e.to_string(),
    }
}
