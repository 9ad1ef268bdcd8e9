//! Scheduler tests on small BML documents.

use super::*;
use crate::bml::{read_bml, SyncName::*};
use crate::diagnostics::WarningType;

fn run(xml: &str) -> (Realization, Vec<Warning>) {
    let doc = read_bml("t.xml", xml).unwrap();
    let body = Body::default();
    let timers = DefaultTimers::new(&body);
    let r = schedule(&doc, &timers.context());
    let mut all = doc.warnings.clone();
    all.extend(r.warnings.iter().cloned());
    (r, all)
}

fn bml(body: &str) -> String {
    format!("<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"b1\">{body}</bml>")
}

fn t(r: &Realization, beh: &str, sync: SyncName) -> f64 {
    r.blocks[0]
        .behaviour(beh)
        .unwrap_or_else(|| panic!("{beh} not scheduled"))
        .time(sync)
}

fn text_sync(r: &Realization, beh: &str, id: &str) -> f64 {
    let b = r.blocks[0].behaviour(beh).unwrap();
    b.text_syncs.iter().find(|(s, _)| s == id).unwrap().1
}

const MS: f64 = 1e-3;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < MS
}

#[test]
fn equalities_with_offsets_are_solved_together_not_in_file_order() {
    // `early` refers to the gesture's start minus 1 s before the gesture is
    // read; nothing may start before 0, so the speech moves to 1 s.
    let (r, w) = run(&bml(
        r#"<speech id="s"><text><sync id="a"/>Hello there.</text></speech>
        <head id="early" lexeme="NOD" start="g:start-1"/>
        <gesture id="g" lexeme="BEAT" mode="RIGHT_HAND" start="s:a" end="s:a+2"/>"#,
    ));
    assert!(w.is_empty(), "{w:?}");
    assert!(close(t(&r, "early", Start), 0.0));
    assert!(close(t(&r, "g", Start), 1.0));
    assert!(close(text_sync(&r, "s", "a"), 1.0));
    assert!(close(t(&r, "s", Start), 1.0));
    assert!(close(t(&r, "g", End), 3.0));
}

#[test]
fn a_stroke_on_a_word_delays_the_speech_when_the_preparation_needs_it() {
    let (r, w) = run(&bml(
        r#"<speech id="s"><text>Look <sync id="tm"/>there.</text></speech>
        <gesture id="g" lexeme="BEAT" stroke="s:tm"/>"#,
    ));
    assert!(w.is_empty(), "{w:?}");
    let stroke = t(&r, "g", Stroke);
    assert!(close(stroke, text_sync(&r, "s", "tm")));
    // The gesture starts at 0 and prepares from rest (Fitts); the speech waits.
    assert!(close(t(&r, "g", Start), 0.0));
    assert!(t(&r, "s", Start) > 0.1);
    let prep = t(&r, "g", Ready) - t(&r, "g", Start);
    assert!(prep > 0.5 && prep < 1.0, "preparation {prep}");
    // No pre-stroke hold when none is needed.
    assert!(close(t(&r, "g", Ready), t(&r, "g", StrokeStart)));
}

#[test]
fn an_early_start_gives_a_pre_stroke_hold() {
    let (r, _) = run(&bml(
        r#"<speech id="s" start="2"><text>Look <sync id="tm"/>there.</text></speech>
        <gesture id="g" lexeme="BEAT" start="0" stroke="s:tm"/>"#,
    ));
    let hold = t(&r, "g", StrokeStart) - t(&r, "g", Ready);
    assert!(hold > 1.0, "hold {hold}");
    assert!(close(t(&r, "g", Stroke), text_sync(&r, "s", "tm")));
}

#[test]
fn before_and_after_order_their_children() {
    let (r, w) = run(&bml(
        r#"<speech id="s"><text>one two <sync id="x"/>three four.</text></speech>
        <head id="n1" lexeme="NOD"/>
        <head id="n2" lexeme="SHAKE" start="3"/>
        <constraint>
          <after ref="s:x"><sync ref="n1:stroke"/></after>
          <before ref="s:x"><sync ref="n2:end+0.5"/></before>
        </constraint>"#,
    ));
    assert!(w.is_empty(), "{w:?}");
    let x = text_sync(&r, "s", "x");
    assert!(t(&r, "n1", Stroke) >= x - 1e-9);
    // The earliest time that satisfies it: exactly on the word.
    assert!(close(t(&r, "n1", Stroke), x));
    assert!(t(&r, "n2", End) + 0.5 <= x + 1e-9);
    // The speech had to move later for n2 (starting at 3) to end before it.
    assert!(t(&r, "s", Start) > 3.0);
}

#[test]
fn infeasible_timing_drops_the_behaviour_with_the_reasons() {
    let (r, w) = run(&bml(
        r#"<head id="nod1" lexeme="NOD" start="2" end="0"/><head id="ok" lexeme="NOD"/>"#,
    ));
    assert!(r.blocks[0].behaviour("nod1").is_none());
    assert!(r.blocks[0].behaviour("ok").is_some());
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].kind, WarningType::ImpossibleToSchedule);
    assert_eq!(w[0].id, "b1:nod1");
    let m = &w[0].message;
    assert!(
        m.contains("start=\"2\" (1:100)") && m.contains("end=\"0\" (1:108)"),
        "{m}"
    );
    assert!(m.contains("2.350 s too tight"), "{m}");
}

#[test]
fn a_cycle_of_references_is_detected() {
    // a starts 1 s after b starts, b starts 1 s after a starts.
    let (r, w) = run(&bml(
        r#"<head id="a" lexeme="NOD" start="b:start+1"/><head id="b" lexeme="NOD" start="a:start+1"/>"#,
    ));
    assert_eq!(w.len(), 2, "{w:?}");
    // The later one is given up with the reasons; a's timing refers to it, so
    // a goes with it and no reference is left dangling.
    assert_eq!(w[0].id, "b1:b");
    assert!(
        w[0].message.contains("2.000 s too tight"),
        "{}",
        w[0].message
    );
    assert!(
        w[0].message.contains("start=\"a:start+1\" (1:142)"),
        "{}",
        w[0].message
    );
    assert_eq!(w[1].id, "b1:a");
    assert!(
        w[1].message.contains("\"b\" was left out"),
        "{}",
        w[1].message
    );
    assert!(r.blocks[0].behaviours.is_empty());
}

#[test]
fn a_required_constraint_is_kept_and_the_other_one_goes() {
    let (r, w) = run(&bml(r#"<head id="n" lexeme="NOD"/>
        <constraint id="soft"><synchronize><sync ref="n:start"/><sync ref="1"/></synchronize></constraint>
        <required><constraint id="hard"><synchronize><sync ref="n:start"/><sync ref="2"/></synchronize></constraint></required>"#));
    assert!(close(t(&r, "n", Start), 2.0));
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].id, "b1:soft");
    assert!(w[0].message.ends_with("it is ignored"), "{}", w[0].message);
}

#[test]
fn required_constraints_that_conflict_fail_the_block() {
    let (r, w) = run(&bml(r#"<head id="n" lexeme="NOD"/>
        <required>
          <constraint><synchronize><sync ref="n:start"/><sync ref="1"/></synchronize></constraint>
          <constraint><synchronize><sync ref="n:start"/><sync ref="2"/></synchronize></constraint>
        </required>"#));
    assert!(r.blocks[0].failed);
    assert!(r.blocks[0].behaviours.is_empty());
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].id, "b1");
    assert!(
        w[0].message.contains("block \"b1\" is not performed"),
        "{}",
        w[0].message
    );
}

#[test]
fn a_required_behaviour_outlives_an_optional_one() {
    // The conflict is between n's own timing and m's reference to it: m goes.
    let (r, w) = run(&bml(
        r#"<required><head id="n" lexeme="NOD" start="1" end="3"/></required>
        <head id="m" lexeme="NOD" start="n:end" end="n:start"/>"#,
    ));
    assert!(r.blocks[0].behaviour("n").is_some());
    assert!(r.blocks[0].behaviour("m").is_none());
    assert_eq!(w[0].id, "b1:m");
}

#[test]
fn references_to_missing_behaviours_and_sync_points() {
    let (r, w) = run(&bml(
        r#"<speech id="s"><text>Hi <sync id="x"/>you.</text></speech>
        <head id="a" lexeme="NOD" start="ghost:end"/>
        <head id="b" lexeme="NOD" start="s:y"/>
        <head id="c" lexeme="NOD" start="a:end"/>
        <head id="d" lexeme="NOD" start="s:x"/>"#,
    ));
    let ids: Vec<&str> = r.blocks[0]
        .behaviours
        .iter()
        .map(|b| b.id.as_str())
        .collect();
    assert_eq!(ids, ["s", "d"]);
    let msgs: Vec<&str> = w.iter().map(|w| w.message.as_str()).collect();
    assert!(msgs[0].contains("has no behaviour \"ghost\""), "{msgs:?}");
    assert!(
        msgs[1].contains("\"s\" has no sync point \"y\""),
        "{msgs:?}"
    );
    assert!(msgs[2].contains("\"a\" was left out"), "{msgs:?}");
}

#[test]
fn proportional_stretch_and_repetitions() {
    let (r, _) = run(&bml(
        r#"<head id="n" lexeme="NOD" repetition="2" start="0" end="3.5"/>"#,
    ));
    let b = r.blocks[0].behaviour("n").unwrap();
    // Preferred 0.1 + 2 x 0.5 + 0.15 = 1.25 s, stretched to 3.5 s: factor 2.8.
    assert!(close(b.time(Ready), 0.28));
    assert!(close(b.time(Stroke), 0.28 + 0.7));
    assert!(close(b.stroke_repeats[0], 0.28 + 0.7 + 1.4));
    assert!(close(b.time(StrokeEnd), 0.28 + 2.8));
}

#[test]
fn a_closely_following_gesture_takes_over_the_retraction() {
    // As the reference parser's testoffset: g2 lasts 1 s and ends where g1 begins.
    let (r, w) = run(&bml(
        r#"<gesture id="g2" lexeme="BEAT" start="g1:start-1" end="g1:start"/>
        <gesture id="g1" lexeme="BEAT" start="4"/>"#,
    ));
    assert!(w.is_empty(), "{w:?}");
    let g2 = r.blocks[0].behaviour("g2").unwrap();
    let g1 = r.blocks[0].behaviour("g1").unwrap();
    assert_eq!(g2.hands, g1.hands);
    assert_eq!(g2.coarticulates_into.as_deref(), Some("g1"));
    assert_eq!(g1.coarticulated_from.as_deref(), Some("g2"));
    assert!(close(g2.time(Start), 3.0) && close(g2.time(End), 4.0));
    // No retraction between them, and g1 prepares from where g2's stroke
    // ended: the wrist stays, the hand takes its form in the shortest
    // preparation.
    assert!(close(g2.time(Relax), g2.time(End)));
    assert!(close(
        g1.time(Ready) - g1.time(Start),
        crate::schedule::timing::HAND_FORMING
    ));
}

#[test]
fn blocks_append_and_refer_to_earlier_blocks() {
    let xml = r#"<bmls>
      <bml id="a"><head id="n" lexeme="NOD" start="1" end="2"/></bml>
      <bml id="b" composition="APPEND"><head id="m" lexeme="NOD"/></bml>
      <bml id="c"><head id="k" lexeme="NOD" start="a:n:end+0.5"/></bml>
    </bmls>"#;
    let (r, w) = run(xml);
    assert!(w.is_empty(), "{w:?}");
    assert!(close(r.blocks[1].start, 2.0));
    assert!(close(r.blocks[1].behaviours[0].time(Start), 2.0));
    assert!(close(r.blocks[2].behaviours[0].time(Start), 2.5));
    let replaced = run(r#"<bmls><bml id="a"><head id="n" lexeme="NOD"/></bml><bml id="b" composition="REPLACE"/></bmls>"#).0;
    assert!(replaced.blocks[0].replaced);
}

#[test]
fn later_blocks_see_earlier_arms_speech_syncs_and_replacement() {
    let xml = r#"<bmls>
      <bml id="a"><speech id="s"><text>Look <sync id="tm"/>over there.</text></speech>
        <gesture id="g" lexeme="BEAT" mode="RIGHT_HAND" stroke="s:tm"/></bml>
      <bml id="b"><gesture id="h" lexeme="BEAT" stroke="a:s:tm"/></bml>
      <bml id="c" composition="APPEND"><head id="k" lexeme="NOD" start="a:s:tm+1"/></bml>
      <bml id="d" composition="REPLACE"/>
      <bml id="e"><head id="m" lexeme="NOD" start="a:s:tm"/></bml>
    </bmls>"#;
    let (r, w) = run(xml);
    let tm = r.blocks[0].behaviour("s").unwrap().text_syncs[0].1;
    // b's gesture strokes with a's on the same word: the right arm is
    // busy, so it takes the left.
    let h = r.blocks[1].behaviour("h").unwrap();
    assert!(close(h.time(Stroke), tm));
    assert_eq!(h.hands, Some(Hands::One(Arm::Left)));
    assert!(close(r.blocks[2].behaviours[0].time(Start), tm + 1.0));
    assert!(r.blocks[..3].iter().all(|b| b.replaced) && !r.blocks[3].replaced);
    // After the REPLACE, block a is gone.
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].message.contains("no block \"a\" came before this one"),
        "{}",
        w[0].message
    );
}

#[test]
fn speech_voice_attributes_change_its_timing() {
    let text = "<text>A few words to be spoken at some rate.</text>";
    let normal = run(&bml(&format!(r#"<speech id="s">{text}</speech>"#))).0;
    let fast = run(&format!(
        "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" xmlns:gestus=\"urn:gestus:bml\" id=\"b1\"><speech id=\"s\" gestus:rate=\"350\">{text}</speech></bml>"
    ))
    .0;
    let d = |r: &Realization| t(r, "s", End) - t(r, "s", Start);
    // Twice the rate, half the duration (the estimator scales with 175 / rate).
    assert!(
        (d(&fast) - d(&normal) / 2.0).abs() < 1e-9,
        "{} vs {}",
        d(&fast),
        d(&normal)
    );
}

#[test]
fn a_speech_with_many_sync_points_starts_at_the_block_start() {
    let text: String = (0..60)
        .map(|i| format!("hello<sync id=\"x{i}\"/> "))
        .collect();
    let (r, w) = run(&bml(&format!(
        r#"<speech id="s"><text>{text}</text></speech>"#
    )));
    assert!(w.is_empty(), "{w:?}");
    assert!(close(t(&r, "s", Start), 0.0), "{}", t(&r, "s", Start));
    let last = text_sync(&r, "s", "x59");
    assert!(last > 5.0 && last < t(&r, "s", End) + MS, "{last}");
}
