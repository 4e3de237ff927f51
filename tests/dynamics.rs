//! Dynamics profiles: the named ones in `robots/dynamics.toml` agree with the constructors in code,
//! and command-line overrides change exactly one field or fail clearly.

use qnav::sim::DynamicsProfile;

#[test]
fn named_profiles_match_the_code() {
    let named = DynamicsProfile::named().unwrap();
    let get = |n: &str| named.iter().find(|p| p.name == n).unwrap().clone();
    assert_eq!(get("ideal"), DynamicsProfile::ideal());
    assert_eq!(get("paper"), DynamicsProfile::paper());
    assert_eq!(get("noisy"), DynamicsProfile::noisy());
    for n in ["slippery", "heavy", "worn-motors"] {
        assert_ne!(
            get(n).physics,
            DynamicsProfile::paper().physics,
            "{n} changes nothing physical"
        );
    }
}

#[test]
fn overrides_change_one_field() {
    let mut p = DynamicsProfile::resolve("paper").unwrap();
    p.set("physics.wheel_friction_left=0.4").unwrap();
    p.set("heading_jitter_deg=2").unwrap();
    assert_eq!(p.physics.wheel_friction_left, 0.4);
    assert_eq!(p.heading_jitter_deg, 2.0);
    assert_eq!(p.physics.wheel_friction_right, 1.0);
    for (bad, needle) in [
        ("physics.wheel_grip=1", "wheel_grip"),
        ("nonsense", "expected FIELD=VALUE"),
        ("physics.mass_scale=-1", "positive"),
        ("translation_noise_frac=abc", "not a number"),
        ("sensor=1", "numeric"),
    ] {
        let e = DynamicsProfile::paper().set(bad).unwrap_err().to_string();
        assert!(e.contains(needle), "{bad}: {e}");
    }
}
