//! `gestus realize` with speech: the WAV output against its own sound, word
//! times in the feedback and the JSON clip, the provider choice, voice
//! options, and what happens when the engine or a voice is missing.
//!
//! Tests that need eSpeak NG print a note and pass on a machine without it,
//! unless GESTUS_REQUIRE_ESPEAK is set (as .ci/checks/21-speech-realize.sh does).

mod common;

use common::{scratch_dir, write_input};

use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use gestus_speech::{read_wav, EnergyProfile, Espeak};

const FPS: f64 = 60.0;
/// Longer than a word-internal stop closure, shorter than a comma pause.
const MIN_SILENCE: f64 = 0.06;

fn gestus() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gestus"));
    c.env_remove("GESTUS_ESPEAK_LIBRARY");
    c
}

/// Runs the command; a run that takes over a minute is a hang: killed, and the test fails.
fn run(cmd: &mut Command) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("gestus did not finish within 60 s: {cmd:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Whether eSpeak NG loads here; without it a test returns early with a
/// note, unless GESTUS_REQUIRE_ESPEAK is set.
fn espeak_present(test: &str) -> bool {
    match Espeak::new() {
        Ok(_) => true,
        Err(e) if std::env::var_os("GESTUS_REQUIRE_ESPEAK").is_some() => {
            panic!("{test}: {e} (install the Debian package espeak-ng)")
        }
        Err(e) => {
            eprintln!("note: {test} skipped: {e}");
            false
        }
    }
}

/// A beat on the word after a comma, in a speech that starts at 1.2 s.
const BEAT_ON_A_WORD: &str = r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="b1">
  <speech id="s1" start="1.2"><text>Look at this, <sync id="tm1"/>over there.</text></speech>
  <gesture id="g1" lexeme="beat" stroke="s1:tm1"/>
</bml>
"#;

fn attr(node: roxmltree::Node, name: &str) -> f64 {
    node.attribute(name).unwrap().parse().unwrap()
}

#[test]
fn a_beat_on_a_word_strokes_at_that_words_onset_in_the_written_audio() {
    if !espeak_present("a_beat_on_a_word_strokes_at_that_words_onset_in_the_written_audio") {
        return;
    }
    let dir = scratch_dir("beat");
    let input = write_input(&dir, "beat.xml", BEAT_ON_A_WORD);
    let (wav, json, fb) = (dir.join("s.wav"), dir.join("s.json"), dir.join("fb.xml"));
    let out = run(gestus()
        .arg("realize")
        .arg(&input)
        .arg("-o")
        .arg(&wav)
        .arg("-o")
        .arg(&json)
        .arg("--feedback")
        .arg(&fb));
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("speech timed by espeak-ng (1 speech)"),
        "{err}"
    );

    let text = std::fs::read_to_string(&fb).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let beat = doc
        .descendants()
        .find(|n| n.has_tag_name("gesture"))
        .unwrap();
    let stroke = attr(beat, "stroke");
    let speech = doc
        .descendants()
        .find(|n| n.has_tag_name("speech"))
        .unwrap();
    assert_eq!(
        speech.attribute(("urn:gestus:bml", "provider")),
        Some("espeak-ng")
    );
    let start = attr(speech, "start");
    assert!((start - 1.2).abs() < 1e-6, "{start}");

    // The word onsets, found in the written file's own sound: the stretch of
    // sound after the comma starts with "over", the word the beat is bound to.
    let audio = read_wav(&wav).unwrap();
    let segments = EnergyProfile::new(&audio).sound_segments(MIN_SILENCE);
    assert_eq!(segments.len(), 2, "{segments:?}");
    let frame = 1.0 / FPS;
    assert!(
        (segments[0].0 - start).abs() <= frame,
        "the sound starts at {:.4} s, the speech at {start:.4} s",
        segments[0].0
    );
    let onset = segments[1].0;
    assert!(
        (stroke - onset).abs() <= frame,
        "stroke {stroke:.4} s, \"over\" sounds from {onset:.4} s"
    );

    // The clip: as long as the audio, with the same word times.
    let clip = gestus_export::read_clip(&json).unwrap();
    let length = audio.samples.len() as f64 / f64::from(audio.sample_rate);
    assert!(
        (length - clip.duration()).abs() <= 0.5 / f64::from(audio.sample_rate),
        "{length} s of audio, {} s of clip",
        clip.duration()
    );
    let track = clip.speech.expect("the clip carries the speech");
    assert_eq!(track.speeches.len(), 1);
    let s = &track.speeches[0];
    assert_eq!((s.id.as_str(), s.provider.as_str()), ("b1:s1", "espeak-ng"));
    let words: Vec<&str> = s.words.iter().map(|w| w.text.as_str()).collect();
    assert_eq!(words, ["Look", "at", "this", "over", "there"]);
    assert!((s.words[3].start - stroke).abs() < 1e-6);
    assert_eq!(s.syncs.len(), 1);
    assert!((s.syncs[0].time - stroke).abs() < 1e-6);
    // The feedback's words are the clip's.
    let fb_words: Vec<(String, f64)> = speech
        .children()
        .filter(|n| n.has_tag_name(("urn:gestus:bml", "word")))
        .map(|n| (n.attribute("text").unwrap().to_string(), attr(n, "start")))
        .collect();
    assert_eq!(fb_words.len(), 5);
    for ((text, t), w) in fb_words.iter().zip(&s.words) {
        assert_eq!(text, &w.text);
        assert!((t - w.start).abs() < 1e-6);
    }
}

#[test]
fn the_same_command_writes_the_same_files() {
    if !espeak_present("the_same_command_writes_the_same_files") {
        return;
    }
    let dir = scratch_dir("same");
    let input = write_input(&dir, "beat.xml", BEAT_ON_A_WORD);
    let mut runs = Vec::new();
    for k in 0..2 {
        let (wav, json) = (dir.join(format!("{k}.wav")), dir.join(format!("{k}.json")));
        let out = run(gestus()
            .arg("realize")
            .arg(&input)
            .args(["--fps", "30", "-o"])
            .arg(&wav)
            .arg("-o")
            .arg(&json));
        assert!(out.status.success(), "{}", stderr(&out));
        runs.push((std::fs::read(&wav).unwrap(), std::fs::read(&json).unwrap()));
    }
    assert!(runs[0] == runs[1], "two runs differ");
}

#[test]
fn voice_language_and_rate_from_the_command_line() {
    if !espeak_present("voice_language_and_rate_from_the_command_line") {
        return;
    }
    let dir = scratch_dir("voice");
    let input = write_input(
        &dir,
        "talk.xml",
        r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" xmlns:gestus="urn:gestus:bml" id="b">
  <speech id="a"><text>Twenty seven people were waiting for the train.</text></speech>
  <speech id="b" start="a:end+0.5" gestus:rate="175"><text>Twenty seven people were waiting for the train.</text></speech>
</bml>
"#,
    );
    let length = |extra: &[&str]| -> (f64, f64) {
        let json = dir.join("t.json");
        let out = run(gestus()
            .arg("realize")
            .arg(&input)
            .arg("-o")
            .arg(&json)
            .args(extra));
        assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
        let track = gestus_export::read_clip(&json).unwrap().speech.unwrap();
        let span = |k: usize| track.speeches[k].end - track.speeches[k].start;
        (span(0), span(1))
    };
    let (normal, b_normal) = length(&[]);
    let (slow, b_slow) = length(&["--rate", "100"]);
    // --rate sets the speech without its own rate; gestus:rate wins for the other.
    assert!(slow / normal > 1.4, "{slow} vs {normal}");
    assert!((b_slow - b_normal).abs() < 0.05, "{b_slow} vs {b_normal}");
    let (fast, _) = length(&["--rate", "200%", "--voice", "en-us", "--language", "en"]);
    assert!(fast / normal < 0.7, "{fast} vs {normal}");
    let (german, _) = length(&["--language", "de"]);
    assert!((german - normal).abs() > 0.05, "de {german} vs en {normal}");
}

#[test]
fn unknown_voices_and_languages_warn_or_fail_as_asked() {
    if !espeak_present("unknown_voices_and_languages_warn_or_fail_as_asked") {
        return;
    }
    let dir = scratch_dir("unknown");
    let input = write_input(&dir, "beat.xml", BEAT_ON_A_WORD);
    let json = dir.join("u.json");

    // auto: a warning, and the estimator times the speech.
    let out = run(gestus()
        .arg("realize")
        .arg(&input)
        .args(["--voice", "nobody", "-o"])
        .arg(&json));
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: --voice: espeak-ng: unknown voice \"nobody\"")
            && err.contains("speech times come from the built-in estimator"),
        "{err}"
    );
    let track = gestus_export::read_clip(&json).unwrap().speech.unwrap();
    assert_eq!(track.speeches[0].provider, "estimator");
    std::fs::remove_file(&json).unwrap();

    // --speech espeak: bad input, nothing written.
    for flags in [["--voice", "nobody"], ["--language", "xq"]] {
        let out = run(gestus()
            .arg("realize")
            .arg(&input)
            .args(["--speech", "espeak"])
            .args(flags)
            .arg("-o")
            .arg(&json));
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(&format!("error: {}: espeak-ng: unknown", flags[0])));
        assert!(!json.exists());
    }

    // A <speech> naming an unknown voice: that speech falls back with a
    // positioned warning; the WAV cannot hold it; --speech espeak refuses.
    let bml = write_input(
        &dir,
        "voices.xml",
        r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" xmlns:gestus="urn:gestus:bml" id="b1">
  <speech id="s1"><text>Hello there.</text></speech>
  <speech id="s2" start="s1:end+0.3" gestus:voice="nobody"><text>Who is <sync id="x"/>speaking?</text></speech>
</bml>
"#,
    );
    let fb = dir.join("fb.xml");
    let out = run(gestus()
        .arg("realize")
        .arg(&bml)
        .arg("-o")
        .arg(&json)
        .arg("--feedback")
        .arg(&fb));
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("CANNOT_CREATE_BEHAVIOR [b1:s2]")
            && err.contains("voices.xml:3:3:")
            && err.contains("unknown voice \"nobody\""),
        "{err}"
    );
    assert!(
        err.contains("speech timed by espeak-ng (1 speech), estimator (1 speech)"),
        "{err}"
    );
    let providers: Vec<String> = gestus_export::read_clip(&json)
        .unwrap()
        .speech
        .unwrap()
        .speeches
        .into_iter()
        .map(|s| s.provider)
        .collect();
    assert_eq!(providers, ["espeak-ng", "estimator"]);
    let text = std::fs::read_to_string(&fb).unwrap();
    assert!(text.contains("gestus:provider=\"estimator\""), "{text}");
    let wav = dir.join("v.wav");
    for extra in [
        vec!["-o", wav.to_str().unwrap()],
        vec!["--speech", "espeak"],
    ] {
        let json2 = dir.join("v.json");
        let out = run(gestus()
            .arg("realize")
            .arg(&bml)
            .args(&extra)
            .arg("-o")
            .arg(&json2));
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains("b1:s2"), "{err}");
        assert!(!wav.exists() && !json2.exists());
    }
}

#[test]
fn the_estimator_writes_no_audio_but_word_times() {
    let dir = scratch_dir("estimator");
    let input = write_input(&dir, "beat.xml", BEAT_ON_A_WORD);
    let (wav, json, fb) = (dir.join("e.wav"), dir.join("e.json"), dir.join("fb.xml"));
    let out = run(gestus()
        .arg("realize")
        .arg(&input)
        .args(["--speech", "estimator", "-o"])
        .arg(&json)
        .arg("-o")
        .arg(&wav)
        .arg("--feedback")
        .arg(&fb));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("e.wav: no audio to write: speech is timed by the built-in estimator"),
        "{err}"
    );
    assert!(!wav.exists() && !json.exists() && !fb.exists());
    // Without the WAV: word times in the clip and the feedback.
    let out = run(gestus()
        .arg("realize")
        .arg(&input)
        .args(["--speech", "estimator", "-o"])
        .arg(&json)
        .arg("--feedback")
        .arg(&fb));
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("speech timed by estimator (1 speech)"));
    let track = gestus_export::read_clip(&json).unwrap().speech.unwrap();
    let s = &track.speeches[0];
    assert_eq!(s.provider, "estimator");
    assert_eq!(s.words.len(), 5);
    let text = std::fs::read_to_string(&fb).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let stroke = attr(
        doc.descendants()
            .find(|n| n.has_tag_name("gesture"))
            .unwrap(),
        "stroke",
    );
    assert!((s.words[3].start - stroke).abs() < 1e-6);
    // The clip lasts until the speech has ended.
    let clip = gestus_export::read_clip(&json).unwrap();
    assert!(
        clip.duration() + 1e-9 >= s.end,
        "{} < {}",
        clip.duration(),
        s.end
    );
}

#[test]
fn a_missing_engine_is_a_warning_or_an_error_never_a_hang() {
    let dir = scratch_dir("missing");
    let input = write_input(&dir, "beat.xml", BEAT_ON_A_WORD);
    let json = dir.join("m.json");
    let missing = dir.join("no-such-libespeak-ng.so.1");
    let out = run(gestus()
        .env("GESTUS_ESPEAK_LIBRARY", &missing)
        .arg("realize")
        .arg(&input)
        .arg("-o")
        .arg(&json));
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: speech engine unavailable: cannot load the eSpeak NG library (install the espeak-ng package)")
            && err.contains("speech timed by estimator (1 speech)"),
        "{err}"
    );
    assert!(json.exists());
    std::fs::remove_file(&json).unwrap();
    // Demanded: an error of the environment (exit 1), nothing written.
    let out = run(gestus()
        .env("GESTUS_ESPEAK_LIBRARY", &missing)
        .arg("realize")
        .arg(&input)
        .args(["--speech", "espeak", "-o"])
        .arg(&json));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with(
            "error: --speech espeak: speech engine unavailable: cannot load the eSpeak NG library"
        ),
        "{err}"
    );
    assert!(!json.exists());
    // A WAV without an engine: bad input (exit 2) before anything is done.
    let wav = dir.join("m.wav");
    let out = run(gestus()
        .env("GESTUS_ESPEAK_LIBRARY", &missing)
        .arg("realize")
        .arg(&input)
        .arg("-o")
        .arg(&wav));
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(!wav.exists());
}

#[test]
fn malformed_speech_options_exit_2() {
    let dir = scratch_dir("options");
    let input = write_input(&dir, "beat.xml", BEAT_ON_A_WORD);
    for (flags, message) in [
        (
            vec!["--rate", "900"],
            "error: --rate 900: 900 words/min is outside 80..450",
        ),
        (
            vec!["--rate", "fast"],
            "error: --rate fast: expected words per minute (e.g. 150) or a percentage (e.g. 120%)",
        ),
        (
            vec!["--language", "x y"],
            "error: --language \"x y\": not a language tag (expected e.g. en, en-GB, de)",
        ),
        (
            vec!["--voice", "a<b"],
            "error: --voice \"a<b\": not a voice name",
        ),
        (
            vec!["--speech", "festival"],
            "unknown speech provider \"festival\" (expected auto, espeak or estimator)",
        ),
        (
            vec!["-o", "clip.mp3"],
            "clip.mp3: unknown output format; expected a file name ending in .bvh, .glb, .vrma, .json or .wav",
        ),
    ] {
        let out = run(gestus().arg("realize").arg(&input).args(&flags));
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(message), "{flags:?}: {err}");
    }
}

#[test]
fn a_murml_utterance_with_a_wav_output_gets_silence_of_the_clips_length() {
    if !espeak_present("a_murml_utterance_with_a_wav_output_gets_silence_of_the_clips_length") {
        return;
    }
    let dir = scratch_dir("murml");
    let input = write_input(
        &dir,
        "u.us",
        r#"<definition><utterance><behaviorspec id="b1">
  <gesture id="g" scope="hand">
    <timing onset="0.2" end="1.0"/>
    <constraints><static scope="right_arm" slot="HandShape" value="BSflat"/></constraints>
  </gesture>
</behaviorspec></utterance></definition>"#,
    );
    let (wav, json) = (dir.join("u.wav"), dir.join("u.json"));
    let out = run(gestus()
        .arg("realize")
        .arg(&input)
        .arg("-o")
        .arg(&wav)
        .arg("-o")
        .arg(&json));
    assert!(out.status.success(), "{}", stderr(&out));
    let audio = read_wav(&wav).unwrap();
    let clip = gestus_export::read_clip(&json).unwrap();
    assert!(clip.speech.is_none());
    let length = audio.samples.len() as f64 / f64::from(audio.sample_rate);
    assert!(
        (length - clip.duration()).abs() < 1e-3,
        "{length} vs {}",
        clip.duration()
    );
    assert!(audio.samples.iter().all(|&s| s == 0));
}
