//! Roles, overrides, unit conversion and validation.

use std::f64::consts::PI;

use super::support::reference;
use crate::io::{parse_unit, Channel, ChannelMap, IoError, Quantity, Record, Role};

fn rec(channels: &[(&str, &str, Vec<f64>)]) -> Record {
    let n = channels[0].2.len();
    Record::new(
        (0..n).map(|k| k as f64 * 0.05).collect(),
        channels
            .iter()
            .map(|(n, u, v)| Channel {
                name: n.to_string(),
                unit: u.to_string(),
                values: v.clone(),
            })
            .collect(),
    )
    .unwrap()
}

#[test]
fn defaults_convert_to_si() {
    let r = rec(&[
        ("RotSpeed", "rpm", vec![12.0, 60.0 / PI]),
        ("BldPitch1", "deg", vec![90.0, -45.0]),
        ("RotThrust", "kN", vec![500.0, 1.5]),
        ("TTDspFA", "m", vec![0.3, 0.2]),
        ("GenTq", "kN-m", vec![43.09, 0.0]),
        ("GenPwr", "kW", vec![5000.0, 1.0]),
        ("Wind1VelX", "m/s", vec![12.0, 11.0]),
    ]);
    let m = ChannelMap::default();
    let w = r.signal(Role::RotorSpeed, &m).unwrap();
    assert!((w[0] - 12.0 * 2.0 * PI / 60.0).abs() < 1e-15 && (w[1] - 2.0).abs() < 1e-15);
    let p = r.signal(Role::BladePitch, &m).unwrap();
    assert!((p[0] - PI / 2.0).abs() < 1e-15 && (p[1] + PI / 4.0).abs() < 1e-15);
    // No RtAeroFxh here: RotThrust is the fallback, in N.
    let res = r.resolve(Role::Thrust, &m).unwrap();
    assert!(res.fallback);
    assert_eq!(res.channel.name, "RotThrust");
    assert_eq!(r.signal(Role::Thrust, &m).unwrap(), vec![5.0e5, 1.5e3]);
    assert_eq!(r.signal(Role::GeneratorTorque, &m).unwrap()[0], 43090.0);
    assert_eq!(r.signal(Role::GeneratorPower, &m).unwrap()[0], 5.0e6);
    // No RtVAvgxh: the reference wind falls back to the hub wind.
    assert_eq!(r.signal(Role::WindReference, &m).unwrap(), vec![12.0, 11.0]);
    let e = r.signal(Role::TowerTopAcceleration, &m).unwrap_err();
    assert!(
        matches!(&e, IoError::MissingChannel { tried, .. } if tried == &["YawBrTAxp"]),
        "{e}"
    );
}

#[test]
fn aerodynamic_thrust_is_preferred_and_rotthrust_carries_rotor_weight() {
    let r = Record::read(reference().join("openfast-runs/NREL5MW/U14_B_s1003/U14_B_s1003.outb"))
        .unwrap();
    let m = ChannelMap::default();
    let res = r.resolve(Role::Thrust, &m).unwrap();
    assert_eq!(
        (res.channel.name.as_str(), res.fallback),
        ("RtAeroFxh", false)
    );
    let aero = r.signal(Role::Thrust, &m).unwrap();
    let shaft = ChannelMap::with_overrides(&["thrust=RotThrust"]).unwrap();
    let rot = r.signal(Role::Thrust, &shaft).unwrap();
    let n = aero.len() as f64;
    let gap = rot.iter().zip(&aero).map(|(a, b)| a - b).sum::<f64>() / n;
    // The README: RotThrust sits about 97-100 kN above RtAeroFxh for the 5 MW.
    assert!(
        (90e3..110e3).contains(&gap),
        "mean RotThrust - RtAeroFxh = {gap} N"
    );
    let mean_aero = aero.iter().sum::<f64>() / n;
    assert!((400e3..500e3).contains(&mean_aero), "{mean_aero}");
    let v = r.signal(Role::WindReference, &m).unwrap();
    assert_eq!(
        r.resolve(Role::WindReference, &m).unwrap().channel.name,
        "RtVAvgxh"
    );
    assert!((v.iter().sum::<f64>() / n - 14.0).abs() < 1.0);
    assert_eq!(r.dt().unwrap(), 0.0125);
    r.require_len(48_000, "a 600 s horizon at 80 Hz").unwrap();
    let e = r.require_len(80_000, "a 1000 s horizon").unwrap_err();
    assert!(
        e.to_string().contains("52801") && e.to_string().contains("80000"),
        "{e}"
    );
}

#[test]
fn overrides_parse_and_apply() {
    let r = rec(&[
        ("MyThrust", "MN", vec![0.5, 0.25]),
        ("Omega", "", vec![1.0, 1.2]),
        ("RtAeroFxh", "N", vec![1.0, 2.0]),
    ]);
    let m = ChannelMap::with_overrides(&["thrust=MyThrust", "rotor_speed = Omega[rad/s]"]).unwrap();
    assert_eq!(r.signal(Role::Thrust, &m).unwrap(), vec![5e5, 2.5e5]);
    assert_eq!(r.signal(Role::RotorSpeed, &m).unwrap(), vec![1.0, 1.2]);
    // Without the unit override, the empty unit is refused.
    let m2 = ChannelMap::with_overrides(&["RotorSpeed=Omega"]).unwrap();
    let e = r.signal(Role::RotorSpeed, &m2).unwrap_err();
    assert!(matches!(e, IoError::BadUnit { .. }), "{e}");
    // A user-chosen channel that is missing is not silently replaced by a default.
    let m3 = ChannelMap::with_overrides(&["thrust=Nope"]).unwrap();
    assert!(matches!(
        r.signal(Role::Thrust, &m3),
        Err(IoError::MissingChannel { .. })
    ));
    for bad in [
        "thrust",
        "=RotThrust",
        "thrustt=RotThrust",
        "thrust=",
        "thrust=Rot Thrust",
        "thrust=RotThrust[rpm]",
        "thrust=RotThrust[kN",
    ] {
        let e = ChannelMap::with_overrides(&[bad]).unwrap_err();
        assert!(matches!(e, IoError::BadOverride { .. }), "{bad}: {e}");
        assert!(e.to_string().contains(bad), "{bad}: {e}");
    }
    let e = ChannelMap::with_overrides(&["thrustt=X"]).unwrap_err();
    assert!(
        e.to_string().contains("tower_top_deflection"),
        "lists roles: {e}"
    );
    for r in Role::ALL {
        assert_eq!(r.name().parse::<Role>().unwrap(), r);
    }
    assert_eq!(
        "TowerTopDeflection".parse::<Role>().unwrap(),
        Role::TowerTopDeflection
    );
}

#[test]
fn unit_table() {
    let f = |u| parse_unit(u).unwrap();
    assert_eq!(f("kN"), (Quantity::Force, 1e3));
    assert_eq!(f("(kN-m)"), (Quantity::Moment, 1e3));
    assert_eq!(f("kW"), (Quantity::Power, 1e3));
    assert_eq!(f("rpm"), (Quantity::AngularVelocity, PI / 30.0));
    assert_eq!(f("deg"), (Quantity::Angle, PI / 180.0));
    assert_eq!(f("m/s^2"), (Quantity::Acceleration, 1.0));
    assert!(parse_unit("furlong").is_none());
    let r = rec(&[("TTDspFA", "deg", vec![1.0])]);
    let e = r
        .signal(Role::TowerTopDeflection, &ChannelMap::default())
        .unwrap_err();
    assert!(
        e.to_string().contains("TTDspFA") && e.to_string().contains("length"),
        "{e}"
    );
}

#[test]
fn validation_names_file_channel_and_row() {
    let mut r = rec(&[("TTDspFA", "m", vec![0.1, 0.2, 0.3, 0.4, 0.5])]);
    r.path = "run.outb".into();
    assert!((r.dt().unwrap() - 0.05).abs() < 1e-15);
    r.channels[0].values[3] = f64::NAN;
    let e = r
        .signal(Role::TowerTopDeflection, &ChannelMap::default())
        .unwrap_err();
    assert!(
        matches!(&e, IoError::NonFinite { channel, row: 3, .. } if channel == "TTDspFA"),
        "{e}"
    );
    assert!(e.to_string().contains("run.outb"), "{e}");
    assert!(r.check_finite().is_err());
    r.time_s[3] = 0.16;
    let e = r.dt().unwrap_err();
    assert!(matches!(e, IoError::NonUniformTime { row: 3, .. }), "{e}");
    assert!(r.dt_with_tolerance(0.3).is_ok());
    r.time_s = vec![0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(r.dt().is_err(), "zero step");
}

#[test]
fn window_selects_inclusive_range() {
    let r = rec(&[("A", "m", (0..101).map(|k| k as f64).collect())]);
    let w = r.window(1.0, 2.0).unwrap();
    assert_eq!(w.len(), 21);
    assert_eq!(w.time_s[0], 1.0);
    assert_eq!(w.channels[0].values[0], 20.0);
    assert_eq!(*w.channels[0].values.last().unwrap(), 40.0);
    assert!(matches!(
        r.window(6.0, 7.0),
        Err(IoError::EmptyWindow { .. })
    ));
    assert!(matches!(
        r.window(2.0, 1.0),
        Err(IoError::EmptyWindow { .. })
    ));
}
