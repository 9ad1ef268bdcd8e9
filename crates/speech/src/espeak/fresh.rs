//! Every synthesis from the same engine state: in a copy of the process.
//!
//! eSpeak NG 1.51 carries state from one synthesis into the next (the wave
//! generator's pitch and phase go on, pauses at commas grow after some texts
//! and voices: the same text came out 1-40 ms different at its words), and
//! its API resets none of it: `espeak_Initialize` again keeps it, and
//! `espeak_Terminate`, needed before the library could be loaded afresh,
//! can block forever in its queue thread (`fifo_stop`). So the process
//! initializes the engine once and never speaks with it itself: each call
//! that speaks or selects a voice runs in a child forked from it, a
//! copy-on-write copy of the engine exactly as initialization left it,
//! which sends its result back through a pipe and exits. Every synthesis
//! therefore starts from the same state, in this process and in any other:
//! the same text and options give the same samples and times whatever was
//! spoken before. A crash of the library in the child is an error of that
//! one text, not of the process.
//!
//! The child only runs eSpeak, the callback, and `write` and `_exit`;
//! memory allocation after `fork` in a threaded process is safe with
//! glibc, which resets its allocator's locks in the child. The engine lock
//! is held only while the child is made ([`spawn_copy`]: the pipe, the
//! fork, and closing the parent's copy of the pipe's write end), not while
//! it speaks: the parent never speaks itself, so the engine it forks from
//! never changes, and the lock keeps only what the parent does call
//! (the voice list, the sample rate) from running during a fork, and keeps
//! a second child from inheriting the write end of the first one's pipe
//! (which would hold back the first one's end of answer until the second
//! exited). Syntheses of several threads thus run in parallel, each in its
//! own child.

use std::ffi::c_int;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::FromRawFd;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use super::engine::{Engine, RawEvent};

/// A child that has not answered in this long is killed (a synthesis is at
/// most 600 s of audio, which eSpeak makes in well under this).
const CHILD_TIMEOUT: Duration = Duration::from_secs(120);

/// What a child reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The audio and the events of a synthesis.
    Spoken {
        samples: Vec<i16>,
        events: Vec<RawEvent>,
    },
    /// The voice (or language) is selected; nothing was spoken.
    Selected,
    UnknownVoice,
    UnknownLanguage,
    /// `espeak_SetParameter(espeakRATE)` refused the rate.
    RateRejected,
    /// The engine refused the text (or the call failed): why.
    Rejected(String),
}

/// A copy of the engine running a job, not yet answered.
pub struct Child {
    pid: libc::pid_t,
    pipe: File,
}

/// Starts `job` on a fresh copy of `engine` (see the module
/// documentation). Must be called with the engine lock held; the answer
/// ([`Child::answer`]) is waited for without it.
pub fn spawn_copy(engine: &Engine, job: impl FnOnce(&Engine) -> Outcome) -> Result<Child, String> {
    let mut fds = [0 as c_int; 2];
    // SAFETY: `fds` has room for the two descriptors pipe2 writes.
    if unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) } != 0 {
        return Err(format!(
            "cannot make a pipe for eSpeak NG: {}",
            std::io::Error::last_os_error()
        ));
    }
    let [read_end, write_end] = fds;
    // SAFETY: see the module documentation for what the child does.
    let pid = unsafe { libc::fork() };
    if pid < 0 {
        let error = std::io::Error::last_os_error();
        // SAFETY: both descriptors are ours and open.
        unsafe {
            libc::close(read_end);
            libc::close(write_end);
        }
        return Err(format!("cannot start a copy of eSpeak NG: {error}"));
    }
    if pid == 0 {
        // The child: speak, answer, and exit without running anything of
        // the parent's (no destructors, no atexit handlers, no stdio flush).
        // SAFETY: the read end is ours; the write end becomes the File's.
        unsafe { libc::close(read_end) };
        let mut pipe = unsafe { File::from_raw_fd(write_end) };
        let outcome = catch_unwind(AssertUnwindSafe(|| job(engine)))
            .unwrap_or_else(|_| Outcome::Rejected("the synthesis failed".into()));
        let written = pipe.write_all(&encode(&outcome)).is_ok();
        // SAFETY: ends the child at once.
        unsafe { libc::_exit(if written { 0 } else { 1 }) };
    }
    // SAFETY: the write end is the child's now; the read end becomes the File's.
    unsafe { libc::close(write_end) };
    let pipe = unsafe { File::from_raw_fd(read_end) };
    Ok(Child { pid, pipe })
}

impl Child {
    /// What the child answers (it is then reaped); needs no lock.
    pub fn answer(mut self) -> Result<Outcome, String> {
        let answer = read_answer(&mut self.pipe, self.pid);
        reap(self.pid);
        let bytes = answer?;
        decode(&bytes).ok_or_else(|| {
            "the copy of eSpeak NG ended without an answer (the library crashed on this text)"
                .to_string()
        })
    }
}

/// Everything the child writes, waiting at most [`CHILD_TIMEOUT`]; a child
/// that takes longer is killed.
fn read_answer(pipe: &mut File, pid: libc::pid_t) -> Result<Vec<u8>, String> {
    let deadline = Instant::now() + CHILD_TIMEOUT;
    let mut bytes = Vec::new();
    let mut chunk = vec![0u8; 64 * 1024];
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let mut poll = libc::pollfd {
            fd: std::os::fd::AsRawFd::as_raw_fd(pipe),
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd.
        let ready =
            unsafe { libc::poll(&mut poll, 1, left.as_millis().min(i32::MAX as u128) as i32) };
        if ready < 0 {
            if std::io::Error::last_os_error().kind() == std::io::ErrorKind::Interrupted {
                continue;
            }
            return Err(format!(
                "waiting for eSpeak NG: {}",
                std::io::Error::last_os_error()
            ));
        }
        if ready == 0 {
            // SAFETY: the child is ours and not yet reaped.
            unsafe { libc::kill(pid, libc::SIGKILL) };
            return Err(format!(
                "eSpeak NG did not finish within {} s",
                CHILD_TIMEOUT.as_secs()
            ));
        }
        match pipe.read(&mut chunk) {
            Ok(0) => return Ok(bytes),
            Ok(n) => bytes.extend_from_slice(&chunk[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(format!("reading from eSpeak NG: {e}")),
        }
    }
}

/// Waits for the child to end (it has closed its pipe, or was killed).
fn reap(pid: libc::pid_t) {
    let mut status: c_int = 0;
    loop {
        // SAFETY: `status` is a plain out-parameter; the pid is our child.
        let done = unsafe { libc::waitpid(pid, &mut status, 0) };
        if done >= 0 || std::io::Error::last_os_error().kind() != std::io::ErrorKind::Interrupted {
            return;
        }
    }
}

// The answer on the pipe: a tag byte, then for `Spoken` the samples and the
// events, for `Rejected` the reason; integers little-endian, lengths u32.

const TAG_SPOKEN: u8 = 1;
const TAG_SELECTED: u8 = 2;
const TAG_UNKNOWN_VOICE: u8 = 3;
const TAG_UNKNOWN_LANGUAGE: u8 = 4;
const TAG_RATE_REJECTED: u8 = 5;
const TAG_REJECTED: u8 = 6;
/// An event without a mark name.
const NO_MARK: u32 = u32::MAX;

fn encode(outcome: &Outcome) -> Vec<u8> {
    let mut out = Vec::new();
    let put = |out: &mut Vec<u8>, x: u32| out.extend_from_slice(&x.to_le_bytes());
    match outcome {
        Outcome::Spoken { samples, events } => {
            out.push(TAG_SPOKEN);
            put(&mut out, samples.len() as u32);
            for s in samples {
                out.extend_from_slice(&s.to_le_bytes());
            }
            put(&mut out, events.len() as u32);
            for e in events {
                for x in [e.kind, e.text_position, e.length, e.audio_ms] {
                    out.extend_from_slice(&x.to_le_bytes());
                }
                match &e.mark {
                    Some(mark) => {
                        put(&mut out, mark.len() as u32);
                        out.extend_from_slice(mark.as_bytes());
                    }
                    None => put(&mut out, NO_MARK),
                }
            }
        }
        Outcome::Selected => out.push(TAG_SELECTED),
        Outcome::UnknownVoice => out.push(TAG_UNKNOWN_VOICE),
        Outcome::UnknownLanguage => out.push(TAG_UNKNOWN_LANGUAGE),
        Outcome::RateRejected => out.push(TAG_RATE_REJECTED),
        Outcome::Rejected(why) => {
            out.push(TAG_REJECTED);
            out.extend_from_slice(why.as_bytes());
        }
    }
    out
}

/// Reads what [`encode`] wrote; `None` for a short or damaged answer.
fn decode(bytes: &[u8]) -> Option<Outcome> {
    let (&tag, rest) = bytes.split_first()?;
    let mut r = Reader(rest);
    let outcome = match tag {
        TAG_SPOKEN => {
            let n = r.u32()? as usize;
            let samples = r
                .take(n.checked_mul(2)?)?
                .chunks_exact(2)
                .map(|b| i16::from_le_bytes([b[0], b[1]]))
                .collect();
            let count = r.u32()? as usize;
            let mut events = Vec::with_capacity(count.min(1 << 16));
            for _ in 0..count {
                let (kind, text_position, length, audio_ms) =
                    (r.i32()?, r.i32()?, r.i32()?, r.i32()?);
                let mark = match r.u32()? {
                    NO_MARK => None,
                    len => Some(String::from_utf8_lossy(r.take(len as usize)?).into_owned()),
                };
                events.push(RawEvent {
                    kind,
                    text_position,
                    length,
                    audio_ms,
                    mark,
                });
            }
            Outcome::Spoken { samples, events }
        }
        TAG_SELECTED => Outcome::Selected,
        TAG_UNKNOWN_VOICE => Outcome::UnknownVoice,
        TAG_UNKNOWN_LANGUAGE => Outcome::UnknownLanguage,
        TAG_RATE_REJECTED => Outcome::RateRejected,
        TAG_REJECTED => Outcome::Rejected(String::from_utf8_lossy(r.take(r.0.len())?).into_owned()),
        _ => return None,
    };
    r.0.is_empty().then_some(outcome)
}

/// The unread rest of an answer.
struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let head = self.0.get(..n)?;
        self.0 = &self.0[n..];
        Some(head)
    }

    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }

    fn i32(&mut self) -> Option<i32> {
        Some(i32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_read_back_as_written_and_short_ones_are_refused() {
        let spoken = Outcome::Spoken {
            samples: vec![0, -1, i16::MAX, i16::MIN],
            events: vec![
                RawEvent {
                    kind: 1,
                    text_position: 7,
                    length: 3,
                    audio_ms: 250,
                    mark: None,
                },
                RawEvent {
                    kind: 3,
                    text_position: 12,
                    length: 0,
                    audio_ms: 400,
                    mark: Some("s0".into()),
                },
            ],
        };
        for outcome in [
            spoken,
            Outcome::Selected,
            Outcome::UnknownVoice,
            Outcome::UnknownLanguage,
            Outcome::RateRejected,
            Outcome::Rejected("espeak_Synth returned error 2".into()),
        ] {
            let bytes = encode(&outcome);
            assert_eq!(decode(&bytes), Some(outcome.clone()));
            if bytes.len() > 1 && !matches!(outcome, Outcome::Rejected(_)) {
                assert_eq!(decode(&bytes[..bytes.len() - 1]), None, "{outcome:?}");
            }
        }
        assert_eq!(decode(&[]), None);
        assert_eq!(decode(&[99]), None);
    }
}
