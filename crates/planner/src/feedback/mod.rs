//! BML 1.0 feedback: a `<predictionFeedback>` per block and a
//! `<warningFeedback>` per problem, collected in one `<feedback>` document.
//! See docs/feedback.md.

mod read;

pub use read::{read_prediction, FeedbackBehaviour};

use std::fmt::Write;

use crate::bml::{BehaviourKind, Document, SyncName, BML_NAMESPACE};
use crate::diagnostics::Warning;
use crate::schedule::{Realization, ScheduledBehaviour, ScheduledBlock};
use gestus_plan::{GazeInfluence, HeadMovementKind, Side, SyncPoints};
use gestus_speech::GESTUS_BML_NAMESPACE;

/// Seconds with at most six decimals (microseconds), trailing zeros dropped.
pub fn format_time(t: f64) -> String {
    let mut s = format!("{:.6}", t);
    while s.ends_with('0') {
        s.pop();
    }
    if s.ends_with('.') {
        s.pop();
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// One `<warningFeedback>` element.
pub fn warning_element(w: &Warning) -> String {
    format!(
        "<warningFeedback xmlns=\"{BML_NAMESPACE}\" id=\"{}\" type=\"{}\">{}</warningFeedback>",
        escape(&w.id),
        w.kind.as_str(),
        escape(&w.located_message())
    )
}

/// The attributes that say what a behaviour does, as performed.
fn describing_attributes(
    doc_kind: Option<&BehaviourKind>,
    b: &ScheduledBehaviour,
) -> Vec<(&'static str, String)> {
    let mut attrs = Vec::new();
    match doc_kind {
        Some(BehaviourKind::Gesture(g)) if !g.lexeme.is_empty() => {
            attrs.push(("lexeme", g.lexeme.clone()))
        }
        Some(BehaviourKind::Pointing(p)) => attrs.push(("target", p.target.clone())),
        Some(BehaviourKind::Head(h)) => {
            attrs.push(("lexeme", h.lexeme.clone()));
            if h.repetition > 1 {
                attrs.push(("repetition", h.repetition.to_string()));
            }
        }
        Some(BehaviourKind::Gaze(g)) | Some(BehaviourKind::GazeShift(g)) => {
            attrs.push(("target", g.target.clone()));
            attrs.push(("influence", g.influence.as_str().to_string()));
        }
        _ => {}
    }
    if let Some(h) = b.hands {
        attrs.push(("mode", h.as_mode().to_string()));
    }
    attrs
}

/// The seven times a behaviour of `block` is predicted at: its scheduled
/// ones, except that a gesture flowing into the next one on its arms
/// without a retraction (co-articulation) keeps those arms, held where its
/// stroke left them, until the next one's preparation starts: that is when
/// it ends.
pub fn predicted_sync(block: &ScheduledBlock, b: &ScheduledBehaviour) -> [f64; 7] {
    let mut sync = b.sync;
    let next = b
        .coarticulates_into
        .as_deref()
        .and_then(|id| block.behaviours.iter().find(|n| n.id == id && n.performed));
    if let Some(n) = next {
        let end = SyncName::End.index();
        sync[end] = sync[end].max(n.time(SyncName::Start));
    }
    sync
}

/// One `<predictionFeedback>` for a block: the block's `<bml>` with its
/// global start and end, and every behaviour that will run with its seven
/// sync points; speech `<sync>` points and further strokes as `<sync>` children.
pub fn prediction_element(doc: &Document, block: &ScheduledBlock) -> String {
    let source = doc.blocks.iter().find(|b| b.id == block.id);
    let mut out = String::new();
    let _ = writeln!(out, "<predictionFeedback xmlns=\"{BML_NAMESPACE}\">");
    let _ = writeln!(
        out,
        "  <bml id=\"{}\" globalStart=\"{}\" globalEnd=\"{}\"/>",
        escape(&block.id),
        format_time(block.start),
        format_time(block.end)
    );
    for b in block.behaviours.iter().filter(|b| b.performed) {
        let kind = source
            .and_then(|s| s.behaviours.get(b.index))
            .map(|s| &s.kind);
        let _ = write!(
            out,
            "  <{} id=\"{}:{}\"",
            b.element,
            escape(&block.id),
            escape(&b.id)
        );
        if let Some(provider) = b.speech_provider.as_deref().filter(|_| b.speech.is_some()) {
            let _ = write!(
                out,
                " xmlns:gestus=\"{GESTUS_BML_NAMESPACE}\" gestus:provider=\"{}\"",
                escape(provider)
            );
        }
        for (name, value) in describing_attributes(kind, b) {
            let _ = write!(out, " {name}=\"{}\"", escape(&value));
        }
        let sync = predicted_sync(block, b);
        for s in SyncName::ALL {
            let _ = write!(out, " {}=\"{}\"", s.as_str(), format_time(sync[s.index()]));
        }
        let mut children: Vec<(f64, String)> = b
            .text_syncs
            .iter()
            .cloned()
            .chain(
                b.stroke_repeats
                    .iter()
                    .enumerate()
                    .map(|(k, t)| (format!("stroke:{}", k + 2), *t)),
            )
            .map(|(id, t)| {
                (
                    t,
                    format!("<sync id=\"{}\" time=\"{}\"/>", escape(&id), format_time(t)),
                )
            })
            .collect();
        // Words in a gestus extension element, in spoken order among the
        // sync points (a sync point before a word at that word's onset).
        if let Some(timing) = &b.speech {
            let start = b.time(SyncName::Start);
            children.extend(timing.words.iter().map(|w| {
                (
                    start + w.start,
                    format!(
                        "<gestus:word text=\"{}\" start=\"{}\" end=\"{}\"/>",
                        escape(&w.text),
                        format_time(start + w.start),
                        format_time(start + w.end)
                    ),
                )
            }));
            // Stable: among equal times the sync points stay first.
            children.sort_by(|x, y| x.0.total_cmp(&y.0));
        }
        if children.is_empty() {
            out.push_str("/>\n");
        } else {
            out.push_str(">\n");
            for (_, element) in children {
                let _ = writeln!(out, "    {element}");
            }
            let _ = writeln!(out, "  </{}>", b.element);
        }
    }
    out.push_str("</predictionFeedback>\n");
    out
}

fn belongs_to(w: &Warning, block: &str) -> bool {
    w.id == block
        || w.id
            .strip_prefix(block)
            .is_some_and(|rest| rest.starts_with(':'))
}

/// The whole feedback of a document: for each block in order its warnings
/// (reading, then scheduling) and, unless the block failed or was replaced,
/// its prediction. Warnings of no block come first.
/// The prediction of a movement plan that did not come from BML (a MURML
/// utterance): one `<predictionFeedback>` for the block `block_id`, every
/// gesture with its seven sync points, ids `block_id:gesture`.
pub fn plan_prediction(block_id: &str, plan: &gestus_plan::MovementPlan) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<predictionFeedback xmlns=\"{BML_NAMESPACE}\">");
    let start = plan
        .gestures
        .iter()
        .map(|g| g.sync.start)
        .fold(f64::INFINITY, f64::min);
    let start = if start.is_finite() {
        start.min(0.0)
    } else {
        0.0
    };
    let _ = writeln!(
        out,
        "  <bml id=\"{}\" globalStart=\"{}\" globalEnd=\"{}\"/>",
        escape(block_id),
        format_time(start),
        format_time(plan.end_time())
    );
    let item =
        |out: &mut String, element: &str, id: &str, attrs: &[(&str, &str)], s: &SyncPoints| {
            let _ = write!(
                out,
                "  <{element} id=\"{}:{}\"",
                escape(block_id),
                escape(id)
            );
            for (name, value) in attrs {
                let _ = write!(out, " {name}=\"{}\"", escape(value));
            }
            let times = [
                s.start,
                s.ready,
                s.stroke_start,
                s.stroke,
                s.stroke_end,
                s.relax,
                s.end,
            ];
            for (name, t) in SyncName::ALL.iter().zip(times) {
                let _ = write!(out, " {}=\"{}\"", name.as_str(), format_time(t));
            }
            out.push_str("/>\n");
        };
    for g in &plan.gestures {
        // The arms it moves, as BML's `mode` names them.
        let moves = |side| g.limbs.uses(side) || g.constraints_for(side).next().is_some();
        let mode = match (moves(Side::Left), moves(Side::Right)) {
            (true, true) => Some("BOTH_HANDS"),
            (true, false) => Some("LEFT_HAND"),
            (false, true) => Some("RIGHT_HAND"),
            (false, false) => None,
        };
        let attrs: Vec<(&str, &str)> = mode.iter().map(|m| ("mode", *m)).collect();
        item(&mut out, "gesture", &g.id, &attrs, &g.sync);
    }
    // What a gesture's head and gaze constraints became.
    for h in &plan.head_movements {
        let lexeme = match h.kind {
            HeadMovementKind::Nod => "NOD",
            HeadMovementKind::Shake => "SHAKE",
            HeadMovementKind::Tilt => "TILT",
        };
        item(&mut out, "head", &h.id, &[("lexeme", lexeme)], &h.sync);
    }
    for g in &plan.gazes {
        let influence = match g.influence {
            GazeInfluence::Eyes => "EYES",
            GazeInfluence::Head => "NECK",
            GazeInfluence::Shoulder => "SHOULDER",
            GazeInfluence::Waist => "WAIST",
            GazeInfluence::Whole => "WHOLE",
        };
        item(
            &mut out,
            "gaze",
            &g.id,
            &[("influence", influence)],
            &g.sync,
        );
    }
    out.push_str("</predictionFeedback>\n");
    out
}

pub fn write_feedback(doc: &Document, realization: &Realization, extra: &[Warning]) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<feedback>\n");
    let warnings: Vec<&Warning> = doc
        .warnings
        .iter()
        .chain(&realization.warnings)
        .chain(extra)
        .collect();
    let block_ids: Vec<&str> = realization.blocks.iter().map(|b| b.id.as_str()).collect();
    for w in warnings
        .iter()
        .filter(|w| !block_ids.iter().any(|b| belongs_to(w, b)))
    {
        let _ = writeln!(out, "{}", warning_element(w));
    }
    for block in &realization.blocks {
        for w in warnings.iter().filter(|w| belongs_to(w, &block.id)) {
            let _ = writeln!(out, "{}", warning_element(w));
        }
        if !block.failed && !block.replaced {
            out.push_str(&prediction_element(doc, block));
        }
    }
    out.push_str("</feedback>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bml::read_bml;
    use crate::schedule::{schedule, DefaultTimers};
    use gestus_body::Body;

    #[test]
    fn times_are_short_and_exact_to_the_microsecond() {
        assert_eq!(format_time(2.0), "2");
        assert_eq!(format_time(0.33999999999999997), "0.34");
        assert_eq!(format_time(1.2345678), "1.234568");
        assert_eq!(format_time(-0.0000001), "0");
        assert_eq!(format_time(10.5), "10.5");
    }

    #[test]
    fn feedback_is_well_formed_and_carries_every_sync_point() {
        let xml = r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="bml1">
  <speech id="s1"><text>Look <sync id="tm"/>there &amp; here.</text></speech>
  <gesture id="g1" lexeme="BEAT" stroke="s1:tm"/>
  <head id="n" lexeme="NOD" repetition="2" start="2" end="0"/>
  <head id="n2" lexeme="NOD" repetition="2"/>
  <faceLexeme id="f" lexeme="SMILE"/>
</bml>"#;
        let doc = read_bml("in<1>.xml", xml).unwrap();
        let body = Body::default();
        let timers = DefaultTimers::new(&body);
        let r = schedule(&doc, &timers.context());
        let text = write_feedback(&doc, &r, &[]);
        let fb = roxmltree::Document::parse(&text).unwrap();
        let root = fb.root_element();
        assert_eq!(root.tag_name().name(), "feedback");
        let kids: Vec<_> = root.children().filter(|n| n.is_element()).collect();
        // Two warnings (unsupported face, impossible nod), then the prediction.
        assert_eq!(kids.len(), 3, "{text}");
        assert_eq!(
            kids[0].attribute("type"),
            Some("BEHAVIOR_TYPE_NOT_SUPPORTED")
        );
        assert_eq!(kids[0].attribute("id"), Some("bml1:f"));
        assert!(
            kids[0].text().unwrap().starts_with("in<1>.xml:6:3: "),
            "{text}"
        );
        assert_eq!(kids[1].attribute("type"), Some("IMPOSSIBLE_TO_SCHEDULE"));
        assert_eq!(kids[1].attribute("id"), Some("bml1:n"));
        let pred = kids[2];
        assert_eq!(pred.tag_name().name(), "predictionFeedback");
        assert_eq!(pred.tag_name().namespace(), Some(BML_NAMESPACE));
        let items: Vec<_> = pred.children().filter(|n| n.is_element()).collect();
        assert_eq!(items[0].tag_name().name(), "bml");
        assert_eq!(items[0].attribute("globalStart"), Some("0"));
        let names: Vec<_> = items[1..]
            .iter()
            .map(|n| (n.tag_name().name(), n.attribute("id").unwrap()))
            .collect();
        assert_eq!(
            names,
            [
                ("speech", "bml1:s1"),
                ("gesture", "bml1:g1"),
                ("head", "bml1:n2")
            ]
        );
        let block = &r.blocks[0];
        for item in &items[1..] {
            let id = item.attribute("id").unwrap().strip_prefix("bml1:").unwrap();
            let b = block.behaviour(id).unwrap();
            for s in SyncName::ALL {
                let v: f64 = item.attribute(s.as_str()).unwrap().parse().unwrap();
                assert!((v - b.time(s)).abs() <= 5e-7, "{id}:{s}");
            }
        }
        let tm: f64 = items[1]
            .children()
            .find(|n| n.has_tag_name((BML_NAMESPACE, "sync")))
            .unwrap()
            .attribute("time")
            .unwrap()
            .parse()
            .unwrap();
        let stroke: f64 = items[2].attribute("stroke").unwrap().parse().unwrap();
        assert!((tm - stroke).abs() < 1e-6);
        assert_eq!(items[2].attribute("mode"), Some("RIGHT_HAND"));
        let repeat = items[3].children().find(|n| n.is_element()).unwrap();
        assert_eq!(repeat.attribute("id"), Some("stroke:2"));
        let global_end: f64 = items[0].attribute("globalEnd").unwrap().parse().unwrap();
        assert!((global_end - block.end).abs() < 1e-6);
    }

    #[test]
    fn a_gesture_flowing_into_the_next_ends_when_the_next_one_starts() {
        // The second beat follows before the arm could be back at rest.
        let xml = r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="b">
  <gesture id="g1" lexeme="BEAT" stroke="1"/>
  <gesture id="g2" lexeme="BEAT" stroke="2.5"/>
</bml>"#;
        let doc = read_bml("in.xml", xml).unwrap();
        let body = Body::default();
        let timers = DefaultTimers::new(&body);
        let r = schedule(&doc, &timers.context());
        let block = &r.blocks[0];
        let (g1, g2) = (
            block.behaviour("g1").unwrap(),
            block.behaviour("g2").unwrap(),
        );
        assert_eq!(g1.coarticulates_into.as_deref(), Some("g2"));
        // Scheduled without a retraction; predicted to hold the arm until
        // g2 starts preparing from where g1's stroke left it.
        assert!(g1.time(SyncName::End) < g2.time(SyncName::Start) - 0.1);
        let p1 = predicted_sync(block, g1);
        assert_eq!(p1[SyncName::End.index()], g2.time(SyncName::Start));
        assert_eq!(p1[..6], g1.sync[..6]);
        assert_eq!(predicted_sync(block, g2), g2.sync);
        let text = write_feedback(&doc, &r, &[]);
        let want = format!("end=\"{}\"", format_time(g2.time(SyncName::Start)));
        let line = text.lines().find(|l| l.contains("\"b:g1\"")).unwrap();
        assert!(line.contains(&want), "{line}");
    }
}
