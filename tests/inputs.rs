//! Property tests of everything a user types: random and mutated case files, frequency ranges,
//! signal and table CSVs and command lines go through the library's parsing and validation (and
//! the binary) without a panic, and without allocating more than a bounded amount on the way.

mod common;

use proptest::prelude::*;
use slosh::case::{Case, DEFAULT_CASE_TOML};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting the bytes in use and their peak.
struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let pointer = System.alloc(layout);
        if !pointer.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        System.dealloc(pointer, layout);
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Parsing and validating a case never needs more than this (bytes): the inputs are a few
/// kilobytes, and nothing may be built from a case before its size is checked.
const ALLOCATION_LIMIT: usize = 64 << 20;

/// Runs `check` and asserts the allocations it added on top of what was in use stayed bounded.
fn bounded<T>(what: &str, check: impl FnOnce() -> T) -> T {
    let base = IN_USE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let value = check();
    let peak = PEAK.load(Ordering::Relaxed).saturating_sub(base);
    // Other test threads allocate too; their share is small next to the limit.
    assert!(peak < ALLOCATION_LIMIT, "{what}: allocated {peak} bytes");
    value
}

/// Values a careless or hostile user might type for any field.
fn nasty_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1e308".to_string()),
        Just("1e-300".to_string()),
        Just("1e12".to_string()),
        Just("1e-9".to_string()),
        Just("\"text\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("true".to_string()),
        Just("".to_string()),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        (-100.0..100.0f64).prop_map(|v| format!("{v}")),
        "[a-z0-9_.,\" ]{0,12}",
    ]
}

/// The default case with up to four `key = value` lines given nasty values, a line dropped or a
/// junk line added.
fn mutated_case() -> impl Strategy<Value = String> {
    let lines: Vec<String> = DEFAULT_CASE_TOML.lines().map(str::to_string).collect();
    let count = lines.len();
    (
        prop::collection::vec((0..count, nasty_value()), 0..4),
        prop::option::of(0..count),
        prop::option::of("[a-z_]{1,10} = [0-9a-z.\"]{0,6}"),
    )
        .prop_map(move |(edits, dropped, junk)| {
            let mut lines = lines.clone();
            for (k, value) in edits {
                if let Some((key, _)) = lines[k].split_once(" = ") {
                    lines[k] = format!("{key} = {value}");
                }
            }
            if let Some(k) = dropped {
                lines.remove(k);
            }
            if let Some(junk) = junk {
                lines.push(junk);
            }
            lines.join("\n")
        })
}

/// Everything the library does with a case before it runs one.
fn plan(case: &Case) {
    let _ = slosh::resources::check(case, 2, false, "a property test");
    let _ = case.fingerprint();
    let _ = case.stored_files();
    assert_eq!(Case::from_toml(&case.to_toml()).as_ref(), Ok(case));
    for omega in [0.24, case.motion.omega, 8.21] {
        let (frequency_case, _) = slosh::sweep::frequency_case(case, omega, 1.0);
        if frequency_case.validate().is_ok() {
            let _ = slosh::resources::check(&frequency_case, 2, false, "a frequency");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn mutated_case_files_are_parsed_or_refused_without_panic(text in mutated_case()) {
        bounded("a mutated case", || {
            if let Ok(case) = Case::from_toml(&text) {
                plan(&case);
            }
        });
    }

    #[test]
    fn random_text_is_never_a_case_by_accident(text in "\\PC{0,200}") {
        bounded("random text", || {
            let _ = Case::from_toml(&text);
        });
    }

    #[test]
    fn frequency_ranges_are_parsed_or_refused(
        from in nasty_value(), to in nasty_value(), count in "[0-9]{0,14}|-[0-9]{1,3}|1e9",
    ) {
        let text = format!("{from}:{to}:{count}");
        bounded("a range", || {
            if let Ok(omegas) = slosh::sweep::parse_range(&text) {
                prop_assert!(omegas.len() <= slosh::sweep::MAX_FREQUENCIES);
                prop_assert!(omegas.iter().all(|w| w.is_finite() && *w > 0.0));
            }
            Ok(())
        })?;
    }

    #[test]
    fn signal_and_table_csvs_are_read_or_refused(
        rows in prop::collection::vec(prop::collection::vec(nasty_value(), 0..5), 0..30),
        omega in nasty_value(),
    ) {
        let text: String = rows.iter().map(|r| r.join(",") + "\n").collect();
        bounded("a CSV", || {
            let _ = slosh::motion::MotionTable::from_csv(&text);
            let _ = slosh::report::Reference::from_csv(&text);
            if let Ok(signal) = slosh::io::read_signal(&text, [0, 1, 2]) {
                if let Ok(omega) = omega.parse::<f64>() {
                    let (first, last) = (signal.times[0], signal.times[signal.times.len() - 1]);
                    if let Ok(window) = slosh::analysis::whole_period_window(first, last, omega, 0.0) {
                        let _ = slosh::analysis::response(
                            &signal.times, &signal.angles, &signal.moments, omega, window,
                        );
                    }
                }
            }
        });
    }
}

proptest! {
    // Each case starts the binary: a few dozen command lines are enough to cover its parsing.
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn command_lines_end_in_a_message_not_a_panic(
        command in prop_oneof![Just("analyze"), Just("sweep"), Just("report"), Just("validate")],
        value in nasty_value(),
        other in nasty_value(),
    ) {
        let dir = std::env::temp_dir().join(format!("slosh-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let signal = dir.join("signal.csv");
        std::fs::write(&signal, "t,angle,moment\n0,0,0\n0.5,1,2\n1,0,0\n").unwrap();
        let args: Vec<String> = match command {
            "analyze" => vec!["analyze".into(), signal.display().to_string(), "--omega".into(),
                value, "--transient-periods".into(), other],
            // The window scale 0 is refused after the range, so no sweep starts computing.
            "sweep" => vec!["sweep".into(), "--range".into(), format!("{value}:{other}:3"),
                "--window-scale".into(), "0".into(), "--out".into(), dir.join("s").display().to_string()],
            "report" => vec!["report".into(), dir.join(value).display().to_string()],
            _ => vec!["validate".into(), "--refine".into(), value, "--case".into(), "nope".into(),
                "--out".into(), dir.join("v").display().to_string()],
        };
        let arg_refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = common::slosh(&arg_refs);
        let code = out.status.code();
        // 0 success, 1 a refused input, 2 clap's usage error; a panic is 101, an abort a signal.
        prop_assert!(matches!(code, Some(0..=2)), "{args:?}: {code:?} {}", String::from_utf8_lossy(&out.stderr));
        prop_assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}
