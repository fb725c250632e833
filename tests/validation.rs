//! The validation suite's dam break against Martin & Moyce, and the `slosh validate` report.

mod common;

use slosh::validate::{read_data, rms_error, run_validation, suite};

/// Linear interpolation of (t, value) samples at `t`.
fn at(curve: &[(f64, f64)], t: f64) -> f64 {
    let k = curve
        .partition_point(|p| p.0 <= t)
        .clamp(1, curve.len() - 1);
    let (a, b) = (curve[k - 1], curve[k]);
    a.1 + (t - a.0) / (b.0 - a.0) * (b.1 - a.1)
}

#[test]
fn dam_break_front_follows_martin_and_moyce() {
    let case = suite()
        .into_iter()
        .find(|c| c.name == "martin_moyce_2.25in")
        .unwrap();
    let simulated = run_validation(&case).expect("the dam break runs");
    let data = read_data(case.comparisons[0].data);
    let front = |t: f64| at(&simulated.curves[0], t);
    // The front is the leading edge of the liquid body: until it reaches the far wall (16a
    // away) it never moves back by more than a particle spacing (dp = a/20).
    for pair in simulated.curves[0].windows(2) {
        assert!(
            pair[1].1 > pair[0].1 - 1.0 / 20.0,
            "front moved back from Z/a {:.3} to {:.3} at T = {:.3}",
            pair[0].1,
            pair[1].1,
            pair[1].0
        );
    }
    // Early on the model runs ahead: 19% at T = 2, at 20, 40 and 80 particles across and with
    // the sound speed, viscosity, boundary placement or integrator changed
    // (docs/validation.md). It is the model's, not the resolution's: the experiment's gate
    // was still lifting and the repulsive floor is free-slip. The 15% is therefore
    // not claimed here; the lead must stay below 25%.
    let early = front(2.0) / at(&data, 2.0) - 1.0;
    assert!(
        early > 0.0 && early < 0.25,
        "front lead at T = 2: {early:.3}"
    );
    // Once the surge is established (T ≥ 7) the front speed is the experiment's: within 5%
    // at every measured point (digitising error is a few percent).
    for &(t, z) in data.iter().filter(|(t, _)| *t >= 7.0) {
        let error = front(t) / z - 1.0;
        assert!(error.abs() < 0.05, "T = {t}: Z/a {:.3} vs {z}", front(t));
    }
}

#[test]
fn validate_writes_a_report() {
    let out = std::env::temp_dir().join(format!("slosh-validate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    common::slosh_ok(&[
        "validate",
        "--case",
        "koshizuka_oka",
        "--out",
        out.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(out.join("validation.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 2, "{csv}");
    assert!(rows[0].starts_with("case,comparison,data_file,metric,value"));
    let fields: Vec<&str> = rows[1].split(',').collect();
    assert_eq!(fields[0], "koshizuka_oka");
    let rms: f64 = fields[4].parse().unwrap();
    assert!(rms.is_finite() && rms >= 0.0);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("<img src=\"koshizuka_oka_front.png\"") && html.ends_with("</html>\n"));
    // The report says at which resolution the case ran: L/20 with L = 0.146 m.
    assert!(html.contains("dp = 7.3000e-3 m"), "{html}");
    // The simulated curve is written next to its figure, one row per output sample.
    let curve = std::fs::read_to_string(out.join("koshizuka_oka_front.csv")).unwrap();
    let samples: Vec<Vec<f64>> = curve
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(samples.len() > 100 && samples.iter().all(|r| r.len() == 2));
    // The first sample is one step after release: the column is still L wide (the toe has
    // moved well under a particle spacing, L/20).
    assert!((samples[0][1] - 1.0).abs() < 0.01, "{:?}", samples[0]);
    let png = std::fs::read(out.join("koshizuka_oka_front.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn shallow_water_bores_arrive_with_bouscasse() {
    let case = suite().into_iter().find(|c| c.name == "bouscasse").unwrap();
    let simulated = run_validation(&case).expect("the sloshing case runs");
    let data = read_data(case.comparisons[0].data);
    // Each of the three measured periods (t/T in 8.5-11) holds one bore: its crest (time, height).
    let crest = |curve: &[(f64, f64)], from: f64| -> (f64, f64) {
        curve
            .iter()
            .filter(|p| p.0 >= from && p.0 < from + 1.0)
            .cloned()
            .fold(
                (0.0, f64::NEG_INFINITY),
                |a, p| if p.1 > a.1 { p } else { a },
            )
    };
    for from in [8.5, 9.5, 10.5] {
        let (t_data, eta_data) = crest(&data, from);
        let (t_sim, eta_sim) = crest(&simulated.curves[0], from);
        // Phase within 0.05 T (18°), half the 0.1 T over which the measured bore rises.
        assert!(
            (t_sim - t_data).abs() < 0.05,
            "crest at t/T {t_sim:.3}, measured {t_data:.3}"
        );
        // Height within 20%, about two particle spacings (dp = 5 mm, six rows across the 3 cm
        // depth) of the 5-6 cm crest.
        assert!(
            (eta_sim / eta_data - 1.0).abs() < 0.2,
            "crest {eta_sim:.4} m, measured {eta_data:.4} m"
        );
    }
}

#[test]
fn sway_sloshing_elevation_follows_faltinsen() {
    let case = suite().into_iter().find(|c| c.name == "faltinsen").unwrap();
    let simulated = run_validation(&case).expect("the sloshing case runs");
    let data = read_data(case.comparisons[0].data);
    let (rms, points) = rms_error(&data, &simulated.curves[0]);
    assert!(points > 150, "{points} measured points compared");
    // The measured crests reach 0.09-0.14 m; an RMS error of 0.03 m is a quarter of them. A
    // wave out of phase, or 1.5× too high (as with the wall normals shifted by the sway), fails.
    assert!(rms < 0.03, "RMS error {rms:.4} m");
}

#[test]
fn every_case_is_valid_with_either_wall_model_and_kernel() {
    // `slosh validate --walls --kernel --diffusion` sets the models side by side: each case must accept
    // them. (The repulsive walls with Wendland's h = 2 dp cannot hold the dam-break columns and
    // are refused with their numbers: their force falls as 1/h.)
    use slosh::case::WallKind;
    use slosh::sph::kernel::KernelShape;
    for (walls, kernels) in [
        (WallKind::Repulsive, &[KernelShape::CubicSpline][..]),
        (
            WallKind::Dummy,
            &[KernelShape::CubicSpline, KernelShape::WendlandC2][..],
        ),
    ] {
        for case in suite() {
            let name = case.name;
            for &kernel in kernels {
                let model = slosh::validate::ModelOverride {
                    walls: Some(walls),
                    kernel: Some(kernel),
                    smoothing_ratio: None,
                    density_diffusion: Some(0.1),
                    wall_pressure_force: None,
                };
                case.clone()
                    .with_model(&model)
                    .case
                    .validate()
                    .unwrap_or_else(|e| panic!("{name} with {walls:?} walls, {kernel:?}: {e}"));
            }
        }
    }
}

#[test]
fn a_case_that_stops_is_reported_as_failed_and_the_others_are_kept() {
    // A stopped simulation leaves a `failed` row with its error and no value, so that the
    // report of the other cases is not lost and a reader cannot take an empty value for a
    // result.
    let out = common::scratch("validate-failure");
    let suite = suite();
    let mut report = slosh::validate::Report::new(&out).unwrap();
    let lobovsky = suite.iter().find(|c| c.name == "lobovsky").unwrap();
    report.add_failure(
        lobovsky,
        "at t = 0.5 s fluid particle 7 left the tank,\nsomewhere",
    );
    report.finish().unwrap();
    let csv = std::fs::read_to_string(out.join("validation.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), lobovsky.comparisons.len(), "{csv}");
    for row in &rows {
        assert_eq!(row.len(), 7, "{csv}");
        assert_eq!(row[0], "lobovsky");
        assert!(row[3].starts_with("failed: at t = 0.5 s"), "{csv}");
        assert!(row[4].is_empty(), "{csv}");
    }
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("The simulation stopped:"), "{html}");
}

#[test]
fn the_papers_force_coefficient_stops_at_the_lobovsky_impact_and_says_why() {
    // validate.rs gives Lobovsky's dam break 4× the paper's f: the impact jet (about
    // 2 √(2gH) = 4.9 m/s) runs faster than f = 0.01 c_s² can stop (3.1 m/s at c_s = 24 m/s).
    // With the paper's f the run must stop with the walls' limit and the remedies named,
    // not with a bare "unstable".
    let mut lobovsky = suite()
        .into_iter()
        .find(|c| c.name == "lobovsky")
        .expect("the suite has Lobovsky's dam break");
    lobovsky.case.sph.boundary_force_coefficient = 0.01;
    let message = match run_validation(&lobovsky) {
        Ok(_) => panic!("the paper's f held Lobovsky's impact"),
        Err(error) => error.to_string(),
    };
    eprintln!("{message}");
    let c_s = lobovsky.case.sph.sound_speed;
    let largest = (2.0 * 22.0 / 27.0 * 0.01 * c_s * c_s).sqrt();
    for needed in [
        "time step collapsed".to_string(),
        format!("up to {largest:.2} m/s"),
        "sph.boundary_force_coefficient".to_string(),
        "sph.walls = \"dummy\"".to_string(),
    ] {
        assert!(message.contains(&needed), "no {needed:?} in: {message}");
    }
}
