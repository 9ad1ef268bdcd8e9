//! Reading and scheduling time and peak memory against size: 10 to 10,000
//! behaviours in one block, in four shapes (beats bound to one long speech,
//! unbound beats, a chain of nods each starting where the last ends, the
//! same chain written last nod first), and as many blocks of one beat each,
//! appended one after another; printed as a table with
//! time(10,000) / time(1,000).
//!
//! The sizes of a shape take turns, run after run (10, 100, 1,000, 10,000,
//! then back down), so that what other processes do to the machine falls on
//! every size alike; each size keeps its best run, and the ratio is also
//! given as the median of the ratios of the runs taken side by side.
//!
//! `cargo bench -p gestus-planner --bench scale [-- SHAPE]`; with a size
//! as well (`-- nods 10000`) one size of the shapes is scheduled over and
//! over for a profiler, printing the time per behaviour.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use gestus_body::Body;
use gestus_planner::bml::read_bml;
use gestus_planner::schedule::{schedule, DefaultTimers};

/// The system allocator, counting live bytes and their peak (the only way
/// to see the scheduler's own peak apart from the process's).
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Makes a block of n behaviours.
type Shape = fn(usize) -> String;

const HEADER: &str = "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"b\">\n";

fn beats_on_speech(n: usize) -> String {
    let mut text = String::new();
    let mut beats = String::new();
    for i in 0..n {
        text.push_str(&format!("and <sync id=\"s{i}\"/>then "));
        beats.push_str(&format!(
            "<gesture id=\"g{i}\" lexeme=\"BEAT\" stroke=\"sp:s{i}\"/>\n"
        ));
    }
    format!("{HEADER}<speech id=\"sp\"><text>{text}</text></speech>\n{beats}</bml>")
}

fn unbound_beats(n: usize) -> String {
    let beats: String = (0..n)
        .map(|i| format!("<gesture id=\"g{i}\" lexeme=\"BEAT\"/>\n"))
        .collect();
    format!("{HEADER}{beats}</bml>")
}

fn nod_chain(n: usize) -> String {
    let mut nods = String::from("<head id=\"h0\" lexeme=\"NOD\"/>\n");
    for i in 1..n {
        nods.push_str(&format!(
            "<head id=\"h{i}\" lexeme=\"NOD\" start=\"h{}:end\"/>\n",
            i - 1
        ));
    }
    format!("{HEADER}{nods}</bml>")
}

/// The same chain with each nod starting where the one written after it
/// ends: the first nod in the text is the last in time.
fn nod_chain_last_first(n: usize) -> String {
    let mut nods = String::new();
    for i in 0..n - 1 {
        nods.push_str(&format!(
            "<head id=\"h{i}\" lexeme=\"NOD\" start=\"h{}:end\"/>\n",
            i + 1
        ));
    }
    nods.push_str(&format!("<head id=\"h{}\" lexeme=\"NOD\"/>\n", n - 1));
    format!("{HEADER}{nods}</bml>")
}

/// Blocks of one beat each, every one appended after the last.
fn appended_blocks(n: usize) -> String {
    (0..n)
        .map(|i| {
            format!(
                "<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\" id=\"b{i}\" composition=\"APPEND\"><gesture id=\"g\" lexeme=\"BEAT\"/></bml>\n"
            )
        })
        .collect()
}

/// CPU time of the calling thread. On a machine whose cores are shared,
/// wall time counts the time other processes hold the core; the longer a
/// run, the more of that it catches, which would bend the ratio between
/// sizes. The thread's own CPU time is the work done.
fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write; the clock id is a constant
    // every Linux has.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "the thread CPU clock is readable");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// One size of one shape: its best run, and every run's CPU times.
struct Measured {
    read: Duration,
    cpu: Duration,
    wall: Duration,
    /// Peak of live memory during one schedule, above what was live before it.
    peak: usize,
    /// The scheduling CPU time of each run, in turn.
    runs: Vec<Duration>,
}

impl Measured {
    fn new() -> Self {
        Measured {
            read: Duration::MAX,
            cpu: Duration::MAX,
            wall: Duration::MAX,
            peak: 0,
            runs: Vec::new(),
        }
    }
}

/// Reads `xml` and schedules it once, caches evicted before; adds the
/// run to `m`.
fn run_once(xml: &str, timers: &DefaultTimers, sweep: &mut [u8], run: usize, m: &mut Measured) {
    let c = thread_cpu();
    let doc = read_bml("bench.xml", xml).expect("generated BML reads");
    m.read = m.read.min(thread_cpu() - c);
    assert!(doc.warnings.is_empty(), "{:?}", &doc.warnings[..1]);
    let ctx = timers.context();
    evict(sweep, run);
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let c = thread_cpu();
    let t = Instant::now();
    let r = schedule(&doc, &ctx);
    let wall = t.elapsed();
    let cpu = thread_cpu() - c;
    m.wall = m.wall.min(wall);
    m.cpu = m.cpu.min(cpu);
    m.runs.push(cpu);
    m.peak = m.peak.max(PEAK.load(Ordering::Relaxed) - before);
    assert!(r.warnings.is_empty(), "{:?}", &r.warnings[..1]);
}

/// Runs of each size.
const RUNS: usize = 10;

/// The load average of the last minute (`/proc/loadavg`), if there is one.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".into())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// More than the caches hold (L2 is 2 MiB a core here): written over
/// before every timed schedule, so that each starts with nothing of the
/// last run in cache. Otherwise a block that fits (1,000 behaviours, 3-4 MB)
/// would be timed hot and one that does not (10,000) cold.
const EVICT_BYTES: usize = 64 << 20;

fn evict(sweep: &mut [u8], run: usize) {
    for (i, b) in sweep.iter_mut().enumerate().step_by(64) {
        *b = b.wrapping_add((i ^ run) as u8);
    }
    std::hint::black_box(&sweep);
}

fn ms(d: Duration) -> String {
    format!("{:.3} ms", d.as_secs_f64() * 1e3)
}

fn main() {
    // `cargo bench` passes --bench; a word picks the shapes whose name
    // contains it, a number one size to profile.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let filter = args.iter().find(|a| a.parse::<usize>().is_err());
    let profile: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let body = Body::default();
    let timers = DefaultTimers::new(&body);
    let sizes = [10usize, 100, 1_000, 10_000];
    let shapes: [(&str, Shape); 5] = [
        ("beats bound to one speech", beats_on_speech),
        ("unbound beats", unbound_beats),
        ("chain of nods", nod_chain),
        ("chain of nods written last first", nod_chain_last_first),
        ("appended blocks of one beat", appended_blocks),
    ];
    let chosen = shapes
        .into_iter()
        .filter(|(name, _)| filter.is_none_or(|f| name.contains(f.as_str())));
    if !profile.is_empty() {
        for (name, make) in chosen {
            for &n in &profile {
                let doc = read_bml("bench.xml", &make(n)).expect("generated BML reads");
                let ctx = timers.context();
                let rounds = (2_000_000 / n).max(1);
                let c = thread_cpu();
                for _ in 0..rounds {
                    std::hint::black_box(schedule(&doc, &ctx));
                }
                let each = (thread_cpu() - c).as_secs_f64() / (rounds * n) as f64;
                println!("{name}, {n}: {:.3} µs per behaviour", each * 1e6);
            }
        }
        return;
    }
    let load_before = load();
    println!(
        "| shape | behaviours | read (CPU) | schedule (CPU) | schedule (wall) | peak memory |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    let mut ratios = Vec::new();
    let mut sweep = vec![0u8; EVICT_BYTES];
    for (name, make) in chosen {
        let texts: Vec<String> = sizes.iter().map(|&n| make(n)).collect();
        let mut rows: Vec<Measured> = sizes.iter().map(|_| Measured::new()).collect();
        for run in 0..RUNS {
            // Up, then down: no size always follows the same one.
            let order: Vec<usize> = if run % 2 == 0 {
                (0..sizes.len()).collect()
            } else {
                (0..sizes.len()).rev().collect()
            };
            for k in order {
                run_once(&texts[k], &timers, &mut sweep, run, &mut rows[k]);
            }
        }
        for (&n, m) in sizes.iter().zip(&rows) {
            println!(
                "| {name} | {n} | {} | {} | {} | {:.2} MB |",
                ms(m.read),
                ms(m.cpu),
                ms(m.wall),
                m.peak as f64 / 1e6
            );
        }
        let (small, large) = (&rows[2], &rows[3]);
        let best = |f: fn(&Measured) -> Duration| f(large).as_secs_f64() / f(small).as_secs_f64();
        let paired = median(
            small
                .runs
                .iter()
                .zip(&large.runs)
                .map(|(a, b)| b.as_secs_f64() / a.as_secs_f64())
                .collect(),
        );
        ratios.push((
            name,
            best(|m| m.read),
            best(|m| m.cpu),
            paired,
            best(|m| m.wall),
        ));
    }
    println!();
    println!("time(10000) / time(1000):");
    println!();
    println!("| shape | read (CPU) | schedule (CPU, best runs) | schedule (CPU, median of side-by-side runs) | schedule (wall) |");
    println!("|---|---:|---:|---:|---:|");
    for (name, read, cpu, paired, wall) in ratios {
        println!("| {name} | {read:.1} | {cpu:.1} | {paired:.1} | {wall:.1} |");
    }
    println!();
    println!(
        "best of {RUNS} runs a size, sizes in turn; load average {load_before} before, {} after",
        load()
    );
}
