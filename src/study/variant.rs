//! The ways each case runs: which controller, and where the towerwse estimate enters it.
//!
//! `docs/controller-study.md` describes each and how to set it up in ROSCO or in one's
//! own controller. Every ROSCO variant is compared against the ROSCO run with the same
//! flags and its own EKF ([`Variant::baseline`]); every built-in one against the
//! built-in controller alone.

use super::feed::{FeedForwardForm, Signal};

/// Where a ROSCO variant takes its wind speed estimate from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoscoWind {
    /// Its own EKF (`WE_Mode = 2`).
    OwnEkf,
    /// `WE_Mode = 0` on the hub-height anemometer wind (record 27 as measured).
    HubAnemometer,
    /// `WE_Mode = 0` with the towerwse estimate in record 27 (through ROSCO's
    /// `F_WECornerFreq / 10` filter).
    EstimateThroughWe0,
    /// The towerwse estimate (this signal) as `WE_Vw` itself (record 27 pre-inverted).
    Estimate(Signal),
}

/// The feed-forward of a built-in variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedForwardDesign {
    /// The signal it starts from.
    pub signal: Signal,
    /// Position or rate form.
    pub form: FeedForwardForm,
    /// Fast corner [rad/s]; `None`: the study's `--ff-corner` (the coherence bandwidth).
    pub fast_corner_rad_s: Option<f64>,
}

/// How a variant is set up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setup {
    /// The DISCON library with these input-file flags and this wind.
    Rosco {
        /// `(field, value)` pairs set in the copy of the input file.
        flags: &'static [(&'static str, &'static str)],
        /// The wind estimate.
        wind: RoscoWind,
    },
    /// The built-in controller, with a feed-forward or not.
    Builtin(Option<FeedForwardDesign>),
}

macro_rules! variants {
    ($( $v:ident = $name:literal, $label:literal, $base:ident, $setup:expr; )*) => {
        /// A way a case runs.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Variant { $( #[doc = $label] $v, )* }

        impl Variant {
            /// All variants, in the report's order.
            pub const ALL: &'static [Variant] = &[$(Variant::$v,)*];

            /// The short name (command line, file names, CSV).
            pub fn name(self) -> &'static str {
                match self { $(Variant::$v => $name,)* }
            }

            /// A label for tables.
            pub fn label(self) -> &'static str {
                match self { $(Variant::$v => $label,)* }
            }

            /// The run it is compared against.
            pub fn baseline(self) -> Variant {
                match self { $(Variant::$v => Variant::$base,)* }
            }

            /// How it is set up.
            pub fn setup(self) -> Setup {
                match self { $(Variant::$v => $setup,)* }
            }
        }
    };
}

const NONE: &[(&str, &str)] = &[];
const PS_OFF: &[(&str, &str)] = &[("PS_Mode", "0")];
const KOMEGA2: &[(&str, &str)] = &[("VS_ControlMode", "1")];
const SS_OFF: &[(&str, &str)] = &[("SS_Mode", "0")];

variants! {
    RoscoEkf = "rosco-ekf", "ROSCO, own EKF (WE_Mode 2)", RoscoEkf,
        Setup::Rosco { flags: NONE, wind: RoscoWind::OwnEkf };
    RoscoHubWe0 = "rosco-we0-hub", "ROSCO, WE_Mode 0 on the hub anemometer", RoscoEkf,
        Setup::Rosco { flags: NONE, wind: RoscoWind::HubAnemometer };
    RoscoWe0Towerwse = "rosco-we0-towerwse", "ROSCO, WE_Mode 0 fed the estimate", RoscoEkf,
        Setup::Rosco { flags: NONE, wind: RoscoWind::EstimateThroughWe0 };
    RoscoTowerwse = "rosco-towerwse", "ROSCO, estimate as WE_Vw", RoscoEkf,
        Setup::Rosco { flags: NONE, wind: RoscoWind::Estimate(Signal::Raw) };
    RoscoTowerwseNotched = "rosco-towerwse-notched", "ROSCO, tower-notched estimate as WE_Vw", RoscoEkf,
        Setup::Rosco { flags: NONE, wind: RoscoWind::Estimate(Signal::Notched) };
    RoscoEkfPsOff = "rosco-ekf-ps-off", "ROSCO, own EKF, peak shaving off", RoscoEkfPsOff,
        Setup::Rosco { flags: PS_OFF, wind: RoscoWind::OwnEkf };
    RoscoTowerwsePsOff = "rosco-towerwse-ps-off", "ROSCO, estimate as WE_Vw, peak shaving off (TSR path only)", RoscoEkfPsOff,
        Setup::Rosco { flags: PS_OFF, wind: RoscoWind::Estimate(Signal::Raw) };
    RoscoEkfKOmega2 = "rosco-ekf-komega2", "ROSCO, own EKF, k omega^2 torque", RoscoEkfKOmega2,
        Setup::Rosco { flags: KOMEGA2, wind: RoscoWind::OwnEkf };
    RoscoTowerwseKOmega2 = "rosco-towerwse-komega2", "ROSCO, estimate as WE_Vw, k omega^2 torque (peak shaving path only)", RoscoEkfKOmega2,
        Setup::Rosco { flags: KOMEGA2, wind: RoscoWind::Estimate(Signal::Raw) };
    RoscoEkfSsOff = "rosco-ekf-ss-off", "ROSCO, own EKF, set-point smoothing off", RoscoEkfSsOff,
        Setup::Rosco { flags: SS_OFF, wind: RoscoWind::OwnEkf };
    RoscoTowerwseSsOff = "rosco-towerwse-ss-off", "ROSCO, estimate as WE_Vw, set-point smoothing off", RoscoEkfSsOff,
        Setup::Rosco { flags: SS_OFF, wind: RoscoWind::Estimate(Signal::Raw) };
    Builtin = "builtin", "built-in controller", Builtin,
        Setup::Builtin(None);
    BuiltinFf = "builtin-ff", "built-in + feed-forward (position form, raw estimate)", Builtin,
        Setup::Builtin(Some(FeedForwardDesign { signal: Signal::Raw, form: FeedForwardForm::Position, fast_corner_rad_s: Some(1.0) }));
    BuiltinFfNotched = "builtin-ff-notched", "built-in + feed-forward (position form, tower-notched estimate)", Builtin,
        Setup::Builtin(Some(FeedForwardDesign { signal: Signal::Notched, form: FeedForwardForm::Position, fast_corner_rad_s: Some(1.0) }));
    BuiltinFfLidar = "builtin-ff-lidar", "built-in + feed-forward (LiDAR-style: notched, coherence bandwidth, rate form)", Builtin,
        Setup::Builtin(Some(FeedForwardDesign { signal: Signal::Notched, form: FeedForwardForm::Rate, fast_corner_rad_s: None }));
}

impl Variant {
    /// The variant named `name`.
    pub fn from_name(name: &str) -> Option<Variant> {
        Variant::ALL.iter().copied().find(|v| v.name() == name)
    }

    /// The default selection of `towerwse study`.
    pub const DEFAULT: &'static [Variant] = &[
        Variant::RoscoEkf,
        Variant::RoscoWe0Towerwse,
        Variant::RoscoTowerwse,
        Variant::RoscoTowerwseNotched,
        Variant::Builtin,
        Variant::BuiltinFf,
        Variant::BuiltinFfNotched,
        Variant::BuiltinFfLidar,
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_csv_safe_and_baselines_are_their_own_baselines() {
        let mut seen = std::collections::BTreeSet::new();
        for &v in Variant::ALL {
            assert!(seen.insert(v.name()), "{}", v.name());
            assert!(
                v.name()
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'),
                "{}",
                v.name()
            );
            assert_eq!(Variant::from_name(v.name()), Some(v));
            let b = v.baseline();
            assert_eq!(b.baseline(), b, "{}", v.name());
            // A ROSCO variant is compared with ROSCO on the same flags and its own EKF.
            match (v.setup(), b.setup()) {
                (Setup::Rosco { flags, .. }, Setup::Rosco { flags: bf, wind }) => {
                    assert_eq!(flags, bf, "{}", v.name());
                    assert_eq!(wind, RoscoWind::OwnEkf);
                }
                (Setup::Builtin(_), Setup::Builtin(None)) => {}
                _ => panic!("{}: baseline of another controller", v.name()),
            }
        }
        assert_eq!(Variant::from_name("nope"), None);
    }
}
