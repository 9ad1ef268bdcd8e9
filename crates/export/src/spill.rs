//! Where a writer keeps the parts of a file that it learns in another
//! order than the file holds them, so that frames can be written as they
//! are rendered: the JSON clip lists every frame's DOF values before every
//! frame's world positions, and glTF keeps each animation channel
//! contiguous (all of one joint's keys, then the next joint's) while a
//! renderer gives all channels of one frame at a time. In memory (`Vec<u8>`)
//! for a whole clip; in a temporary file (`std::fs::File`, opened for
//! reading and writing) when the clip is rendered straight to a file, so
//! that memory does not grow with the clip.

use std::fs::File;
use std::io::{self, Read, Seek, SeekFrom, Write};

/// A section written in order and appended to the file when it is due.
pub trait Spill: Write {
    /// Appends everything written so far to `out`.
    fn append_to<W: Write>(&mut self, out: &mut W) -> io::Result<()>;
}

impl Spill for Vec<u8> {
    fn append_to<W: Write>(&mut self, out: &mut W) -> io::Result<()> {
        out.write_all(self)
    }
}

impl Spill for File {
    fn append_to<W: Write>(&mut self, out: &mut W) -> io::Result<()> {
        self.flush()?;
        self.seek(SeekFrom::Start(0))?;
        io::copy(self, out).map(|_| ())
    }
}

/// A block of bytes filled at known offsets, in any order.
pub trait ChannelStore {
    /// Writes `bytes` at `offset` from the block's start.
    fn write_at(&mut self, offset: u64, bytes: &[u8]) -> io::Result<()>;
    /// Appends the first `len` bytes of the block to `out`.
    fn append_to<W: Write>(&mut self, len: u64, out: &mut W) -> io::Result<()>;
}

impl ChannelStore for Vec<u8> {
    fn write_at(&mut self, offset: u64, bytes: &[u8]) -> io::Result<()> {
        let start = usize::try_from(offset).map_err(io::Error::other)?;
        let end = start + bytes.len();
        if self.len() < end {
            self.resize(end, 0);
        }
        self[start..end].copy_from_slice(bytes);
        Ok(())
    }

    fn append_to<W: Write>(&mut self, len: u64, out: &mut W) -> io::Result<()> {
        let len = usize::try_from(len).map_err(io::Error::other)?;
        if self.len() < len {
            self.resize(len, 0);
        }
        out.write_all(&self[..len])
    }
}

impl ChannelStore for File {
    fn write_at(&mut self, offset: u64, bytes: &[u8]) -> io::Result<()> {
        self.seek(SeekFrom::Start(offset))?;
        self.write_all(bytes)
    }

    fn append_to<W: Write>(&mut self, len: u64, out: &mut W) -> io::Result<()> {
        self.flush()?;
        self.seek(SeekFrom::Start(0))?;
        let copied = io::copy(&mut Read::by_ref(self).take(len), out)?;
        if copied < len {
            return Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                "the temporary file of the animation channels is shorter than written",
            ));
        }
        Ok(())
    }
}
