//! A seeded, structure-aware fuzzer of the project's own (issue #66), on stable Rust: valid
//! seeds from each target are mutated as their layout suggests (CDR's aligned lengths and
//! numbers, a binary file's offsets, YAML's lines and scalars), run under `catch_unwind`, and
//! the bytes the run allocated beyond what was live before it counted by the counting
//! allocator that each binary installs. `tests/fuzz.rs` replays the committed corpus
//! (`fuzz/corpus/TARGET/`) and a short fixed-seed campaign; `examples/fuzz.rs` runs long ones
//! (`scripts/fuzz.sh`).

pub mod targets;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use targets::{Layout as InputLayout, Target};

/// The system allocator, counting the bytes live and their peak.
pub struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size >= layout.size() {
            let live = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// The most one input may make a target allocate beyond what was live before it: inputs are
/// at most a few MB, and what they declare must not be taken on trust.
pub const MAX_GROWTH: usize = 256 << 20;

/// What one input did.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Accepted,
    Refused,
    /// A panic, with its message.
    Panicked(String),
    /// Allocated more than [`MAX_GROWTH`] (bytes).
    Allocated(usize),
}

/// Runs `input` through `target`, a panic caught and its message kept (the hook that would
/// print it is silenced by [`quiet_panics`]); the second value is the bytes it allocated
/// beyond what was live before.
pub fn run(target: &Target, input: &[u8]) -> (Outcome, usize) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    IN_TARGET.with(|t| t.set(true));
    let result = std::panic::catch_unwind(|| (target.run)(input));
    IN_TARGET.with(|t| t.set(false));
    let growth = PEAK.load(Ordering::Relaxed).saturating_sub(before);
    let outcome = match result {
        Err(panic) => Outcome::Panicked(
            panic.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| panic.downcast_ref::<String>().cloned()).unwrap_or_default(),
        ),
        Ok(_) if growth > MAX_GROWTH => Outcome::Allocated(growth),
        Ok(Ok(())) => Outcome::Accepted,
        Ok(Err(_)) => Outcome::Refused,
    };
    (outcome, growth)
}

thread_local! {
    /// Whether this thread is inside a target run by [`run`].
    static IN_TARGET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Keeps the panics that [`run`] catches off stderr (a campaign may catch thousands); any
/// other panic, a test's failed assertion, is reported as before.
pub fn quiet_panics() {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let report = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_TARGET.with(|t| t.get()) {
                report(info)
            }
        }));
    });
}

/// What a campaign tried and found.
#[derive(Debug, Default)]
pub struct Campaign {
    pub tried: u64,
    pub accepted: u64,
    pub refused: u64,
    /// The inputs that crashed, and how.
    pub crashes: Vec<(Vec<u8>, Outcome)>,
    /// The most any input allocated beyond what was live before it (bytes).
    pub peak_growth: usize,
    pub elapsed: Duration,
}

/// Mutates `target`'s seeds (and the inputs it accepts, which join the pool) for `iterations`
/// inputs or until `until`, from `seed`.
pub fn campaign(target: &Target, seed: u64, iterations: u64, until: Option<Instant>) -> Campaign {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut pool = (target.seeds)();
    let start = Instant::now();
    let mut found = Campaign::default();
    while found.tried < iterations && until.is_none_or(|t| Instant::now() < t) {
        let base = &pool[rng.random_range(0..pool.len())];
        let input = mutate(&mut rng, base, target.layout, &pool);
        let (outcome, growth) = run(target, &input);
        found.tried += 1;
        found.peak_growth = found.peak_growth.max(growth);
        match outcome {
            Outcome::Accepted => {
                found.accepted += 1;
                // Accepted inputs reach deeper code: keep some, boundedly.
                if pool.len() < 64 && input.len() < 4 << 20 {
                    pool.push(input);
                }
            }
            Outcome::Refused => found.refused += 1,
            crash => found.crashes.push((input, crash)),
        }
    }
    found.elapsed = start.elapsed();
    found
}

/// Values that break length and index arithmetic.
const EDGE_U32: [u32; 14] = [0, 1, 2, 3, 4, 7, 8, 0x7f, 0xff, 0x1_0000, 0x7fff_ffff, 0x8000_0000, 0xffff_fffe, 0xffff_ffff];
/// Numbers that break float arithmetic: NaN, the infinities, f16's limit and past it, f32's.
const EDGE_F32: [f32; 9] = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 65504.0, 65505.0, 3.0e38, -0.0, 1.0e-45, -1.0];
/// YAML scalars of every type and extreme.
const EDGE_YAML: [&str; 14] =
    [".nan", "-.inf", ".inf", "1e40", "-1", "0", "99999999999", "true", "\"x\"", "[]", "{}", "~", "0.0000001", "\"a\\nb\""];

/// One to four mutations of `input`, chosen for its layout.
pub fn mutate(rng: &mut StdRng, input: &[u8], layout: InputLayout, pool: &[Vec<u8>]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        match layout {
            InputLayout::Text => mutate_text(rng, &mut out),
            InputLayout::Cdr | InputLayout::Binary => mutate_binary(rng, &mut out, layout, pool),
        }
    }
    out
}

fn mutate_binary(rng: &mut StdRng, out: &mut Vec<u8>, layout: InputLayout, pool: &[Vec<u8>]) {
    // CDR numbers sit at 4-byte boundaries after the 4-byte encapsulation header.
    let align = if layout == InputLayout::Cdr { 4 } else { 1 };
    let at = |rng: &mut StdRng, out: &[u8], width: usize| -> Option<usize> {
        (out.len() >= width + 4).then(|| {
            let k = rng.random_range(0..=(out.len() - width) / align) * align;
            k.max(if align == 4 { 4 } else { 0 }).min(out.len() - width)
        })
    };
    match rng.random_range(0..9) {
        0 => {
            if let Some(k) = at(rng, out, 4) {
                let old = u32::from_le_bytes(out[k..k + 4].try_into().unwrap());
                let v = match rng.random_range(0..3) {
                    0 => EDGE_U32[rng.random_range(0..EDGE_U32.len())],
                    1 => old.wrapping_add(rng.random_range(0..3)).wrapping_sub(1),
                    _ => old.wrapping_mul(2),
                };
                out[k..k + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        1 => {
            if let Some(k) = at(rng, out, 4) {
                out[k..k + 4].copy_from_slice(&EDGE_F32[rng.random_range(0..EDGE_F32.len())].to_le_bytes());
            }
        }
        2 => {
            if let Some(k) = at(rng, out, 8) {
                let v = [f64::NAN, f64::INFINITY, 1e308, u64::MAX as f64][rng.random_range(0..4)];
                out[k..k + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
        3 => {
            if !out.is_empty() {
                let k = rng.random_range(0..out.len());
                out[k] ^= 1 << rng.random_range(0..8);
            }
        }
        4 => {
            let keep = rng.random_range(0..=out.len());
            out.truncate(keep);
        }
        5 => {
            if let Some(k) = at(rng, out, 4) {
                let n = [align, 4, 8][rng.random_range(0..3)];
                out.drain(k..(k + n).min(out.len()));
            }
        }
        6 => {
            let k = rng.random_range(0..=out.len()) / align * align;
            let bytes: Vec<u8> = (0..4).map(|_| rng.random()).collect();
            out.splice(k..k, bytes);
        }
        7 => {
            // A chunk of another input at the same place: headers and bodies of different shapes.
            let other = &pool[rng.random_range(0..pool.len())];
            if !other.is_empty() && !out.is_empty() {
                let from = rng.random_range(0..other.len());
                let len = rng.random_range(1..=(other.len() - from).min(256));
                let k = rng.random_range(0..out.len());
                let end = (k + len).min(out.len());
                out.splice(k..end, other[from..from + len].iter().copied());
            }
        }
        _ => {
            // A chunk repeated: lists longer than their lengths say, or the other way round.
            if !out.is_empty() {
                let from = rng.random_range(0..out.len());
                let len = rng.random_range(1..=(out.len() - from).min(64));
                let chunk = out[from..from + len].to_vec();
                out.splice(from..from, chunk);
            }
        }
    }
}

fn mutate_text(rng: &mut StdRng, out: &mut Vec<u8>) {
    let text = String::from_utf8_lossy(out).into_owned();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let k = rng.random_range(0..lines.len());
    match rng.random_range(0..6) {
        0 => {
            lines.remove(k);
        }
        1 => {
            let line = lines[k].clone();
            lines.insert(k, line);
        }
        2 => {
            // A scalar replaced: the value after a key's colon.
            if let Some(colon) = lines[k].find(": ") {
                let key = lines[k][..colon + 2].to_string();
                lines[k] = key + EDGE_YAML[rng.random_range(0..EDGE_YAML.len())];
            }
        }
        3 => {
            lines[k] = if rng.random() { format!("  {}", lines[k]) } else { lines[k].trim_start_matches(' ').to_string() };
        }
        4 => {
            let indent = " ".repeat(rng.random_range(0..4) * 2);
            lines.insert(k, format!("{indent}bogus_{}: {}", rng.random_range(0..10), EDGE_YAML[rng.random_range(0..EDGE_YAML.len())]));
        }
        _ => {
            let j = rng.random_range(0..lines.len());
            lines.swap(k, j);
        }
    }
    *out = lines.join("\n").into_bytes();
    if rng.random_range(0..8) == 0 && !out.is_empty() {
        let k = rng.random_range(0..out.len());
        out[k] = rng.random();
    }
}
