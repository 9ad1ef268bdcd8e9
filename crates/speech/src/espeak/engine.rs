//! The process-wide eSpeak NG engine. eSpeak keeps global state and is not
//! thread-safe: every call into it in this process, and every fork of a
//! copy that speaks (fresh.rs), happens while [`ENGINE_LOCK`] is held; the
//! copies speak without it, each in its own process.

use std::ffi::{c_int, c_short, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;
use std::sync::{Mutex, MutexGuard, OnceLock};

use super::ffi::{self, Api, Event};
use super::fresh::{spawn_copy, Outcome};

/// Serializes every call into the library in this process and every fork.
static ENGINE_LOCK: Mutex<()> = Mutex::new(());
/// The library, loaded and initialized once per process (or the reason it could not be).
static ENGINE: OnceLock<Result<Engine, String>> = OnceLock::new();
/// What the synthesis callback has received for the synthesis in progress.
static COLLECTED: Mutex<Collected> = Mutex::new(Collected::new());

/// Synthesis stops (and reports an error) beyond this much audio, so a
/// pathological text cannot fill memory.
pub const MAX_AUDIO_SECONDS: u32 = 600;

pub struct Engine {
    api: Api,
    pub sample_rate: u32,
}

/// One engine event, copied out of the callback.
#[derive(Debug, Clone, PartialEq)]
pub struct RawEvent {
    pub kind: c_int,
    pub text_position: i32,
    pub length: i32,
    pub audio_ms: i32,
    pub mark: Option<String>,
}

struct Collected {
    samples: Vec<i16>,
    events: Vec<RawEvent>,
    max_samples: usize,
    overflow: bool,
}

impl Collected {
    const fn new() -> Self {
        Self {
            samples: Vec::new(),
            events: Vec::new(),
            max_samples: 0,
            overflow: false,
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic elsewhere cannot leave these values inconsistent: they are reset per synthesis.
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Receives audio and events; runs on the thread inside `espeak_Synth`.
unsafe extern "C" fn on_synth(wav: *mut c_short, count: c_int, events: *mut Event) -> c_int {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let mut collected = lock(&COLLECTED);
        if !wav.is_null() && count > 0 {
            // SAFETY: eSpeak passes `count` valid samples at `wav` for the duration of the call.
            let chunk = unsafe { std::slice::from_raw_parts(wav, count as usize) };
            if collected.samples.len() + chunk.len() > collected.max_samples {
                collected.overflow = true;
                return 1;
            }
            collected.samples.extend_from_slice(chunk);
        }
        let mut event = events;
        // SAFETY: the list is terminated by an event of type LIST_TERMINATED;
        // a MARK's name is a NUL-terminated string valid during the call.
        unsafe {
            while !event.is_null() && (*event).kind != ffi::EVENT_LIST_TERMINATED {
                let e = &*event;
                let mark = if e.kind == ffi::EVENT_MARK && !e.id.name.is_null() {
                    Some(CStr::from_ptr(e.id.name).to_string_lossy().into_owned())
                } else {
                    None
                };
                collected.events.push(RawEvent {
                    kind: e.kind,
                    text_position: e.text_position,
                    length: e.length,
                    audio_ms: e.audio_position,
                    mark,
                });
                event = event.add(1);
            }
        }
        0
    }));
    outcome.unwrap_or(1)
}

/// Why a voice could not be chosen.
pub enum VoiceError {
    Voice,
    Language,
}

/// Runs `f` with exclusive use of the initialized engine, in this process:
/// only for what does not change how later speech sounds (the voice list,
/// the sample rate).
pub fn with_engine<R>(f: impl FnOnce(&Engine) -> R) -> Result<R, String> {
    let _guard = lock(&ENGINE_LOCK);
    let engine = ENGINE
        .get_or_init(Engine::start)
        .as_ref()
        .map_err(Clone::clone)?;
    Ok(f(engine))
}

/// Runs `job` on a fresh copy of the engine as initialization left it
/// (fresh.rs): for everything that speaks or selects a voice. The lock is
/// held while the copy is made, not while it runs, so several threads'
/// jobs run in parallel.
pub fn with_fresh_engine(job: impl FnOnce(&Engine) -> Outcome) -> Result<Outcome, String> {
    let child = with_engine(|engine| spawn_copy(engine, job))??;
    child.answer()
}

impl Engine {
    fn start() -> Result<Engine, String> {
        let api = Api::load()?;
        // SAFETY: called once, under ENGINE_LOCK, before any other eSpeak function.
        let rate = unsafe {
            (api.initialize)(
                ffi::AUDIO_OUTPUT_SYNCHRONOUS,
                0,
                ptr::null(),
                ffi::INITIALIZE_DONT_EXIT,
            )
        };
        if rate <= 0 {
            return Err("espeak_Initialize failed (is espeak-ng-data installed?)".into());
        }
        // SAFETY: `on_synth` matches t_espeak_callback and never unwinds.
        unsafe { (api.set_synth_callback)(on_synth) };
        Ok(Engine {
            api,
            sample_rate: rate as u32,
        })
    }

    /// Selects a voice by eSpeak name (`en-us`, `de`, `en+f3`).
    pub fn set_voice_by_name(&self, name: &str) -> Result<(), VoiceError> {
        let name = CString::new(name).map_err(|_| VoiceError::Voice)?;
        // SAFETY: a NUL-terminated string, under the engine lock.
        let status = unsafe { (self.api.set_voice_by_name)(name.as_ptr()) };
        if status == ffi::EE_OK {
            Ok(())
        } else {
            Err(VoiceError::Voice)
        }
    }

    /// The language names of every installed voice (`en-gb`, `de`, ...), lower case.
    pub fn voice_languages(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        // SAFETY: a NULL spec lists all voices; the array is NULL-terminated and
        // owned by the library; each `languages` is (priority byte, name, NUL)* NUL.
        unsafe {
            let list = (self.api.list_voices)(ptr::null_mut());
            if list.is_null() {
                return out;
            }
            let mut entry = list;
            while !(*entry).is_null() {
                let voice = &**entry;
                let name = if voice.identifier.is_null() {
                    String::new()
                } else {
                    CStr::from_ptr(voice.identifier)
                        .to_string_lossy()
                        .into_owned()
                };
                let mut p = voice.languages;
                while !p.is_null() && *p != 0 {
                    let language = CStr::from_ptr(p.add(1));
                    let bytes = language.to_bytes().len();
                    out.push((
                        language.to_string_lossy().to_ascii_lowercase(),
                        name.clone(),
                    ));
                    p = p.add(bytes + 2);
                }
                entry = entry.add(1);
            }
        }
        out
    }

    /// Selects the preferred voice for a language tag already known to exist.
    pub fn set_voice_by_language(&self, language: &str) -> Result<(), VoiceError> {
        let tag = CString::new(language).map_err(|_| VoiceError::Language)?;
        let mut spec = ffi::Voice {
            name: ptr::null(),
            languages: tag.as_ptr(),
            identifier: ptr::null(),
            gender: 0,
            age: 0,
            variant: 0,
            xx1: 0,
            score: 0,
            spare: ptr::null_mut(),
        };
        // SAFETY: `spec` and `tag` outlive the call, under the engine lock.
        let status = unsafe { (self.api.set_voice_by_properties)(&mut spec) };
        if status == ffi::EE_OK {
            Ok(())
        } else {
            Err(VoiceError::Language)
        }
    }

    pub fn set_rate(&self, words_per_minute: i32) -> bool {
        // SAFETY: plain integers, under the engine lock.
        unsafe { (self.api.set_parameter)(ffi::PARAMETER_RATE, words_per_minute, 0) == ffi::EE_OK }
    }

    /// Synthesizes SSML text; returns the audio and the events, or why not.
    pub fn synthesize(&self, ssml: &str) -> Result<(Vec<i16>, Vec<RawEvent>), String> {
        let text =
            CString::new(ssml).map_err(|_| "the text contains a NUL character".to_string())?;
        {
            let mut collected = lock(&COLLECTED);
            collected.samples.clear();
            collected.events.clear();
            collected.overflow = false;
            collected.max_samples = (self.sample_rate * MAX_AUDIO_SECONDS) as usize;
        }
        // SAFETY: in synchronous mode espeak_Synth calls `on_synth` and returns when done;
        // `text` outlives the call.
        let status = unsafe {
            (self.api.synth)(
                text.as_ptr().cast(),
                text.as_bytes_with_nul().len(),
                0,
                ffi::POS_CHARACTER,
                0,
                ffi::CHARS_UTF8 | ffi::SSML,
                ptr::null_mut(),
                ptr::null_mut(),
            )
        };
        let mut collected = lock(&COLLECTED);
        if collected.overflow {
            return Err(format!("the speech is longer than {MAX_AUDIO_SECONDS} s"));
        }
        if status != ffi::EE_OK {
            return Err(format!("espeak_Synth returned error {status}"));
        }
        Ok((
            std::mem::take(&mut collected.samples),
            std::mem::take(&mut collected.events),
        ))
    }
}
