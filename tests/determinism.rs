//! The same case gives bit-identical output on repeat runs and for 1 and 2 threads: each
//! particle sums its own neighbours in a fixed order and totals are summed sequentially.

mod common;

use slosh::run::{run_case, RunResult, Silent};

fn run_with_threads(threads: usize) -> RunResult {
    let mut case = common::coarse_case();
    case.run.settling_time = 0.1;
    case.motion.omega = 8.0;
    case.motion.periods = 2.0;
    case.motion.transient_periods = 1.0;
    case.motion.ramp_periods = 0.5;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| run_case(&case, &mut Silent).expect("run succeeds"))
}

#[test]
fn identical_for_repeats_and_thread_counts() {
    let one = run_with_threads(1);
    let again = run_with_threads(1);
    let two = run_with_threads(2);
    assert!(one.motion.moments.len() > 1000);
    for other in [&again, &two] {
        assert_eq!(one.motion.times, other.motion.times);
        assert_eq!(one.motion.moments, other.motion.moments);
        assert_eq!(one.response, other.response);
    }
}
