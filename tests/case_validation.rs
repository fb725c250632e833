//! Every bad case value is refused with a message naming the field and the value.

use slosh::case::{Case, CaseError, WallPressureForce, WallSlip, DEFAULT_CASE_TOML};

/// The default case with `line` (a `key = value` of the default file) replaced by `new`.
fn with(old: &str, new: &str) -> String {
    let line = DEFAULT_CASE_TOML
        .lines()
        .find(|l| l.starts_with(old))
        .unwrap_or_else(|| panic!("no line starting with {old}"));
    DEFAULT_CASE_TOML.replacen(line, new, 1)
}

fn error_of(text: &str) -> String {
    match Case::from_toml(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_names(old: &str, new: &str, field: &str, value: &str) {
    let message = error_of(&with(old, new));
    assert!(
        message.contains(field) && message.contains(value),
        "`{new}` gave `{message}`: should name {field} and {value}"
    );
}

#[test]
fn the_default_case_is_valid_and_printable() {
    let case = Case::from_toml(DEFAULT_CASE_TOML).unwrap();
    assert_eq!(Case::from_toml(&case.to_toml()).unwrap(), case);
}

#[test]
fn liquid_deeper_than_the_tank() {
    assert_names("depth =", "depth = 0.2", "liquid.depth", "0.2");
}

#[test]
fn negative_or_nan_values() {
    assert_names(
        "particle_spacing =",
        "particle_spacing = -0.001",
        "sph.particle_spacing",
        "-0.001",
    );
    assert_names("breadth =", "breadth = nan", "tank.breadth", "NaN");
    assert_names(
        "sound_speed =",
        "sound_speed = -25.0",
        "sph.sound_speed",
        "-25",
    );
    assert_names("density =", "density = 0.0", "liquid.density", "0");
    assert_names("width =", "width = inf", "tank.width", "inf");
    assert_names("omega =", "omega = -1.0", "motion.omega", "-1");
    assert_names(
        "viscosity_alpha =",
        "viscosity_alpha = -0.1",
        "sph.viscosity_alpha",
        "-0.1",
    );
    assert_names(
        "settling_time =",
        "settling_time = -1.0",
        "run.settling_time",
        "-1",
    );
    assert_names("height =", "height = 0.0", "tank.height", "0");
    assert_names(
        "bottom_above_axis =",
        "bottom_above_axis = nan",
        "tank.bottom_above_axis",
        "NaN",
    );
    assert_names(
        "boundary_force_coefficient =",
        "boundary_force_coefficient = 0.0",
        "sph.boundary_force_coefficient",
        "0",
    );
    assert_names(
        "output_interval =",
        "output_interval = -0.1",
        "run.output_interval",
        "-0.1",
    );
}

#[test]
fn spacing_larger_than_the_depth_allows() {
    assert_names(
        "particle_spacing =",
        "particle_spacing = 0.02",
        "sph.particle_spacing",
        "0.02",
    );
}

#[test]
fn tank_that_does_not_fit_the_resolution() {
    let text = with("breadth =", "breadth = 0.02");
    let message = error_of(&text);
    assert!(
        message.contains("tank.breadth") && message.contains("0.02"),
        "{message}"
    );
}

#[test]
fn boundary_spacing_wider_than_the_kernel() {
    assert_names(
        "boundary_spacing =",
        "boundary_spacing = 0.01",
        "sph.boundary_spacing",
        "0.01",
    );
}

#[test]
fn model_ranges() {
    assert_names(
        "smoothing_ratio =",
        "smoothing_ratio = 3.0",
        "sph.smoothing_ratio",
        "3",
    );
    assert_names(
        "integrator =",
        "integrator = \"leapfrog\"\ncourant_factor = 1.5",
        "sph.courant_factor",
        "1.5",
    );
    let unknown = error_of(&with("integrator =", "integrator = \"euler\""));
    assert!(
        unknown.contains("euler") && unknown.contains("predictor-corrector"),
        "{unknown}"
    );
    assert_names(
        "roll_amplitude_deg =",
        "roll_amplitude_deg = 60.0",
        "motion.roll_amplitude_deg",
        "60",
    );
    assert_names("heel_deg =", "heel_deg = 44.0", "motion.heel_deg", "44");
    assert_names(
        "ramp_periods =",
        "ramp_periods = 5.0",
        "motion.ramp_periods",
        "5",
    );
    assert_names(
        "transient_periods =",
        "transient_periods = 9.5",
        "motion.transient_periods",
        "9.5",
    );
    assert_names("periods =", "periods = 0.0", "motion.periods", "0");
}

#[test]
fn unknown_and_missing_keys() {
    let unknown = DEFAULT_CASE_TOML.replace("[liquid]", "[liquid]\ncolour = 3");
    let message = error_of(&unknown);
    assert!(message.contains("colour"), "{message}");
    let missing = with("depth =", "");
    let message = error_of(&missing);
    assert!(message.contains("depth"), "{message}");
    assert!(matches!(Case::from_toml("[tank"), Err(CaseError::Parse(_))));
}

#[test]
fn density_diffusion_values() {
    let field = |value: &str| format!("integrator = \"leapfrog\"\ndensity_diffusion = {value}");
    for (value, shown) in [
        ("nan", "NaN"),
        ("-0.1", "-0.1"),
        ("1.5", "1.5"),
        ("inf", "inf"),
    ] {
        assert_names(
            "integrator =",
            &field(value),
            "sph.density_diffusion",
            shown,
        );
    }
    let wrong_type = error_of(&with(
        "integrator =",
        "integrator = \"leapfrog\"\ndensity_diffusion_hydrostatic = 1",
    ));
    assert!(
        wrong_type.contains("density_diffusion_hydrostatic"),
        "{wrong_type}"
    );
    // 0.1, 0 and 1 are accepted; absent and 0 are the same case, text and fingerprint.
    let on = Case::from_toml(&with("integrator =", &field("0.1"))).unwrap();
    assert_eq!(on.sph.density_diffusion, 0.1);
    assert!(on.sph.density_diffusion_hydrostatic);
    Case::from_toml(&with("integrator =", &field("1.0"))).unwrap();
    let zero = Case::from_toml(&with("integrator =", &field("0.0"))).unwrap();
    let default = Case::from_toml(DEFAULT_CASE_TOML).unwrap();
    assert_eq!(zero, default);
    assert_eq!(zero.fingerprint(), default.fingerprint());
    assert!(!default.to_toml().contains("density_diffusion"));
    assert_ne!(on.fingerprint(), default.fingerprint());
    // The choices round-trip through the stored case text.
    let plain = Case::from_toml(&with(
        "integrator =",
        "integrator = \"leapfrog\"\ndensity_diffusion = 0.1\ndensity_diffusion_hydrostatic = false",
    ))
    .unwrap();
    assert!(!plain.sph.density_diffusion_hydrostatic);
    assert_eq!(Case::from_toml(&plain.to_toml()).unwrap(), plain);
    assert_ne!(plain.fingerprint(), on.fingerprint());
}

#[test]
fn wall_slip_values() {
    let field = |walls: &str, slip: &str| {
        format!("integrator = \"leapfrog\"\nwalls = \"{walls}\"\nwall_slip = \"{slip}\"")
    };
    // The repulsive walls have no viscous term to make a no-slip wall: refused, naming both.
    let message = error_of(&with("integrator =", &field("repulsive", "no-slip")));
    assert!(
        message.contains("sph.wall_slip")
            && message.contains("\"no-slip\"")
            && message.contains("repulsive"),
        "{message}"
    );
    let unknown = error_of(&with("integrator =", &field("dummy", "sticky")));
    assert!(
        unknown.contains("wall_slip") && unknown.contains("sticky") && unknown.contains("no-slip"),
        "{unknown}"
    );
    let no_slip = Case::from_toml(&with("integrator =", &field("dummy", "no-slip"))).unwrap();
    assert_eq!(no_slip.sph.wall_slip, WallSlip::NoSlip);
    assert_eq!(Case::from_toml(&no_slip.to_toml()).unwrap(), no_slip);
    // "free" written out is the default: the same case, text and fingerprint.
    let free = Case::from_toml(&with("integrator =", &field("repulsive", "free"))).unwrap();
    let default = Case::from_toml(DEFAULT_CASE_TOML).unwrap();
    assert_eq!(free, default);
    assert_eq!(free.fingerprint(), default.fingerprint());
    assert!(!default.to_toml().contains("wall_slip"));
    assert_ne!(no_slip.fingerprint(), default.fingerprint());
    for slip in WallSlip::ALL {
        assert_eq!(slip.name().parse::<WallSlip>(), Ok(slip));
    }
    assert!("sticky".parse::<WallSlip>().unwrap_err().contains("sticky"));
}

#[test]
fn wall_pressure_force_values() {
    let field = |walls: &str, force: &str| {
        format!("integrator = \"leapfrog\"\nwalls = \"{walls}\"\nwall_pressure_force = \"{force}\"")
    };
    // The repulsive walls push along their normal already: refused, naming the field and value.
    let message = error_of(&with("integrator =", &field("repulsive", "smooth")));
    assert!(
        message.contains("sph.wall_pressure_force")
            && message.contains("\"smooth\"")
            && message.contains("repulsive"),
        "{message}"
    );
    let unknown = error_of(&with("integrator =", &field("dummy", "sideways")));
    assert!(
        unknown.contains("wall_pressure_force")
            && unknown.contains("sideways")
            && unknown.contains("smooth"),
        "{unknown}"
    );
    let smooth = Case::from_toml(&with("integrator =", &field("dummy", "smooth"))).unwrap();
    assert_eq!(smooth.sph.wall_pressure_force, WallPressureForce::Smooth);
    assert_eq!(Case::from_toml(&smooth.to_toml()).unwrap(), smooth);
    // "central" written out is the default: the same case, text and fingerprint.
    let central = Case::from_toml(&with("integrator =", &field("repulsive", "central"))).unwrap();
    let default = Case::from_toml(DEFAULT_CASE_TOML).unwrap();
    assert_eq!(central, default);
    assert_eq!(central.fingerprint(), default.fingerprint());
    assert!(!default.to_toml().contains("wall_pressure_force"));
    assert_ne!(smooth.fingerprint(), default.fingerprint());
    for force in WallPressureForce::ALL {
        assert_eq!(force.name().parse::<WallPressureForce>(), Ok(force));
    }
    assert!("sideways"
        .parse::<WallPressureForce>()
        .unwrap_err()
        .contains("sideways"));
}
