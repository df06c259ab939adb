//! ServoDyn and the controller inputs it points to.
//!
//! Supported: torque `VSContrl = 1` (simple variable-speed law in ServoDyn) or `5` (Bladed
//! DLL: ROSCO's `DISCON.IN` named by `DLL_InFile`, relative to the ServoDyn file); pitch
//! `PCMode = 3` (`PitchCntrl_ACH.f90`, reading `pitch.ipt` beside the `.fst`, as OpenFAST
//! does) or `5` (ROSCO `DISCON.IN`).
//!
//! Unit conversions: `pitch.ipt` works in rotor rpm and degrees; a gain G [deg/rpm] on
//! rotor-speed error is `G π/180 · 30/(π N) = G/(6N)` [rad/(rad/s)] on generator-speed
//! error. ROSCO's gains are negative (error = reference − speed); they are negated here.

use std::f64::consts::PI;
use std::path::Path;

use super::text::{display_dir, join_display, parse_f64, DeckFile};
use crate::aero::error::AeroError;
use crate::aero::turbine::{PitchController, TorqueController};

/// What the importer takes from ServoDyn and the controller files.
#[derive(Debug, Clone)]
pub struct ServoData {
    /// `GenEff` / 100 [1].
    pub generator_efficiency: f64,
    /// Torque controller.
    pub torque: TorqueController,
    /// Pitch controller.
    pub pitch: PitchController,
    /// Rated electrical power [W].
    pub rated_power_w: f64,
    /// Minimum rotor speed [rad/s].
    pub min_rotor_speed_rad_s: f64,
    /// Fine pitch [rad].
    pub fine_pitch_rad: f64,
    /// Notes for the provenance.
    pub notes: Vec<String>,
}

const RPM: f64 = PI / 30.0;

/// Number of points used to tabulate the `pitch.ipt` power-law gain schedule.
const ACH_SCHEDULE_POINTS: usize = 30;

/// Read ServoDyn (`sd_path`), with `fst_dir` / `fst_display_dir` locating `pitch.ipt`.
pub fn read(
    sd_path: &Path,
    display: String,
    fst_dir: &Path,
    gearbox_ratio: f64,
    files: &mut Vec<String>,
) -> Result<ServoData, AeroError> {
    let sd = DeckFile::read(sd_path, display)?;
    files.push(sd.display.clone());
    let gen_eff = sd.f64("GenEff")? / 100.0;
    let pc_mode = sd.i64("PCMode")?;
    let vs_mode = sd.i64("VSContrl")?;
    let mut discon: Option<DeckFile> = None;
    if pc_mode == 5 || vs_mode == 5 {
        let name = sd.string("DLL_InFile")?;
        let d = DeckFile::read(
            &sd_path.parent().unwrap_or(Path::new(".")).join(&name),
            join_display(&display_dir(&sd.display), &name),
        )?;
        files.push(d.display.clone());
        discon = Some(d);
    }
    let mut notes = Vec::new();

    let (torque, rated_power_w, min_rotor_speed_rad_s) = match (vs_mode, &discon) {
        (1, _) => {
            let rt_sp = sd.f64("VS_RtGnSp")? * RPM;
            let rt_tq = sd.f64("VS_RtTq")?;
            let k = sd.f64("VS_Rgn2K")? / (RPM * RPM);
            notes.push(
                "torque: ServoDyn simple variable-speed law (VSContrl 1): VS_Rgn2K [N m/rpm^2] converted to N m s^2; \
                 constant torque VS_RtTq above VS_RtGnSp; no minimum speed; rated power = VS_RtTq VS_RtGnSp GenEff"
                    .to_string(),
            );
            (
                TorqueController {
                    optimal_gain_n_m_s2: k,
                    rated_generator_torque_n_m: rt_tq,
                    max_generator_torque_n_m: rt_tq,
                    max_torque_rate_n_m_s: None,
                    rated_generator_speed_rad_s: rt_sp,
                    constant_power_above_rated: false,
                    source: format!("{}: VSContrl 1, VS_RtGnSp, VS_RtTq, VS_Rgn2K", sd.display),
                },
                rt_tq * rt_sp * gen_eff,
                0.0,
            )
        }
        (5, Some(d)) => {
            let mode = d.discon_f64("VS_ControlMode")?;
            notes.push(format!(
                "torque: ROSCO VS_ControlMode {mode} in the OpenFAST runs; optimal_gain_n_m_s2 is ROSCO's VS_Rgn2K \
                 (the k w^2 law equivalent to its TSR tracking in steady state)"
            ));
            let rate = d.discon_f64("VS_MaxRat")?;
            (
                TorqueController {
                    optimal_gain_n_m_s2: d.discon_f64("VS_Rgn2K")?,
                    rated_generator_torque_n_m: d.discon_f64("VS_RtTq")?,
                    max_generator_torque_n_m: d.discon_f64("VS_MaxTq")?,
                    max_torque_rate_n_m_s: (rate > 0.0).then_some(rate),
                    rated_generator_speed_rad_s: d.discon_f64("VS_RefSpd")?,
                    constant_power_above_rated: rosco_constant_power(d, mode)?,
                    source: format!(
                        "{}: VS_Rgn2K, VS_RtTq, VS_MaxTq, VS_MaxRat, VS_RefSpd, VS_ConstPower",
                        d.display
                    ),
                },
                d.discon_f64("VS_RtPwr")?,
                d.discon_f64("VS_MinOMSpd")? / gearbox_ratio,
            )
        }
        _ => {
            return Err(AeroError::Unsupported {
                file: sd.path.clone(),
                field: "VSContrl".into(),
                value: vs_mode.to_string(),
                reason: "only 1 (simple VS) and 5 (DLL with ROSCO DISCON.IN) are imported".into(),
            })
        }
    };

    let (pitch, fine_pitch_rad) = match (pc_mode, &discon) {
        (3, _) => {
            let p = fst_dir.join("pitch.ipt");
            let disp = "pitch.ipt".to_string();
            read_pitch_ipt(&p, disp, gearbox_ratio, files, &mut notes)?
        }
        (5, Some(d)) => read_rosco_pitch(d, &mut notes)?,
        _ => {
            return Err(AeroError::Unsupported {
                file: sd.path.clone(),
                field: "PCMode".into(),
                value: pc_mode.to_string(),
                reason: "only 3 (PitchCntrl_ACH with pitch.ipt) and 5 (DLL with ROSCO DISCON.IN) are imported".into(),
            })
        }
    };
    Ok(ServoData {
        generator_efficiency: gen_eff,
        torque,
        pitch,
        rated_power_w,
        min_rotor_speed_rad_s,
        fine_pitch_rad,
        notes,
    })
}

/// Constant power above rated: ROSCO 2.9 on say so in `VS_ConstPower` (1); before, the
/// above-rated law was part of `VS_ControlMode` (ROSCO 2.0-2.8: 0 constant torque, 1
/// constant power, 2 TSR tracking with constant torque, 3 TSR tracking with constant power).
fn rosco_constant_power(d: &DeckFile, vs_mode: f64) -> Result<bool, AeroError> {
    match d.discon_f64("VS_ConstPower") {
        Ok(v) => Ok(v == 1.0),
        Err(AeroError::MissingField { .. }) => Ok(vs_mode == 1.0 || vs_mode == 3.0),
        Err(e) => Err(e),
    }
}

/// ROSCO's collective pitch PI from `DISCON.IN`.
fn read_rosco_pitch(
    d: &DeckFile,
    notes: &mut Vec<String>,
) -> Result<(PitchController, f64), AeroError> {
    let mode = d.discon_f64("PC_ControlMode")?;
    if mode != 1.0 {
        return Err(AeroError::Unsupported {
            file: d.path.clone(),
            field: "PC_ControlMode".into(),
            value: mode.to_string(),
            reason: "only 1 (active PI pitch control) is imported".into(),
        });
    }
    let angles = d.discon_f64s("PC_GS_angles")?;
    let n = angles.len();
    let neg = |key: &str| -> Result<Vec<f64>, AeroError> {
        let v = d.discon_f64s(key)?;
        if v.len() != n {
            return Err(d.bad(
                key,
                &v.len().to_string(),
                &format!("has {} values, PC_GS_angles has {n}", v.len()),
            ));
        }
        Ok(v.iter().map(|&x| if x == 0.0 { 0.0 } else { -x }).collect())
    };
    let lpf = if d.discon_f64("F_LPFType")? == 1.0 {
        Some(d.discon_f64("F_LPFCornerFreq")?)
    } else {
        notes.push(
            "pitch: ROSCO F_LPFType is not 1 (second-order speed filter): not represented".into(),
        );
        None
    };
    notes.push(
        "pitch: ROSCO gains negated to the positive convention (error = speed - reference); ROSCO's peak shaving \
         (PS_Mode), setpoint smoothing (SS_Mode) and derivative filter PC_GS_TF are not represented"
            .into(),
    );
    let rate = d.discon_f64("PC_MaxRat")?;
    Ok((
        PitchController {
            reference_generator_speed_rad_s: d.discon_f64("PC_RefSpd")?,
            schedule_pitch_rad: angles,
            schedule_kp_s: neg("PC_GS_KP")?,
            schedule_ki: neg("PC_GS_KI")?,
            schedule_kd_s2: neg("PC_GS_KD")?,
            pd_filter_time_constant_s: 0.0,
            anti_windup_rad_s_per_rad: None,
            speed_filter_corner_rad_s: lpf,
            min_pitch_rad: d.discon_f64("PC_MinPit")?,
            max_pitch_rad: d.discon_f64("PC_MaxPit")?,
            max_pitch_rate_rad_s: (rate > 0.0).then_some(rate),
            sample_time_s: None,
            source: format!(
                "{}: PC_GS_angles, PC_GS_KP/KI/KD (negated), PC_RefSpd, PC_MinPit, PC_MaxPit, PC_MaxRat, F_LPFCornerFreq",
                d.display
            ),
        },
        d.discon_f64("PC_FinePit")?,
    ))
}

/// A transfer function of `pitch.ipt`: numerator and denominator, ascending powers of s.
type Tf = (usize, Vec<f64>, Vec<f64>);

/// Windward's `pitch.ipt` for `PitchCntrl_ACH.f90`.
fn read_pitch_ipt(
    path: &Path,
    display: String,
    n_gb: f64,
    files: &mut Vec<String>,
    notes: &mut Vec<String>,
) -> Result<(PitchController, f64), AeroError> {
    let f = DeckFile::read(path, display)?;
    files.push(f.display.clone());
    // Non-blank lines after the description.
    let lines: Vec<(usize, &str)> = f
        .lines
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, l)| (i, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let mut it = lines.into_iter();
    let mut next = |what: &str| it.next().ok_or_else(|| f.missing(what));
    let first_num = |line: &str, what: &str| -> Result<f64, AeroError> {
        line.split_whitespace()
            .next()
            .and_then(parse_f64)
            .ok_or_else(|| f.bad(what, line, "not a number"))
    };
    let rgn = first_num(next("CntrlRgn")?.1, "CntrlRgn")?;
    if rgn != 3.0 {
        return Err(AeroError::Unsupported {
            file: f.path.clone(),
            field: "CntrlRgn".into(),
            value: rgn.to_string(),
            reason: "only 3 (rotor-speed control) is imported".into(),
        });
    }
    let ncnst = first_num(next("NCSNT")?.1, "NCSNT")? as usize;
    if ncnst < 10 {
        return Err(f.bad(
            "NCSNT",
            &ncnst.to_string(),
            "PitchCntrl_ACH uses CNST(1..10)",
        ));
    }
    let mut cnst = Vec::with_capacity(ncnst);
    for k in 1..=ncnst {
        let what = format!("CNST({k})");
        cnst.push(first_num(next(&what)?.1, &what)?);
    }
    let mut tfs: Vec<Tf> = Vec::new();
    for k in 1..=4 {
        let what = format!("transfer function {k}");
        let order = first_num(next(&format!("{what} order"))?.1, &what)? as usize;
        let mut coef = |part: &str| -> Result<Vec<f64>, AeroError> {
            let w = format!("{what} {part}");
            let (_, l) = next(&w)?;
            let v: Vec<f64> = l
                .split_whitespace()
                .take(order + 1)
                .filter_map(parse_f64)
                .collect();
            if v.len() != order + 1 {
                return Err(f.bad(&w, l, &format!("expected {} coefficients", order + 1)));
            }
            Ok(v)
        };
        let num = coef("numerator")?;
        let den = coef("denominator")?;
        tfs.push((order, num, den));
    }
    let bad_tf = |k: usize, reason: &str| AeroError::Unsupported {
        file: f.path.clone(),
        field: format!("transfer function {k}"),
        value: format!("{:?}", tfs[k - 1]),
        reason: reason.to_string(),
    };
    // TF1: pure integrator k/s.
    let (o1, n1, d1) = &tfs[0];
    if !(*o1 == 1 && n1[1] == 0.0 && d1[0] == 0.0 && d1[1] != 0.0) {
        return Err(bad_tf(1, "expected an integrator (b0 + 0 s)/(0 + a1 s)"));
    }
    let ki_deg_rpm = n1[0] / d1[1];
    // TF2: (b0 + b1 s)/(a0 + a1 s), lead-lag PD.
    let (o2, n2, d2) = &tfs[1];
    if !(*o2 == 1 && d2[0] != 0.0) {
        return Err(bad_tf(
            2,
            "expected first order (b0 + b1 s)/(a0 + a1 s) with a0 != 0",
        ));
    }
    let (kp_deg_rpm, kd_deg_rpm_s, tau) = (n2[0] / d2[0], n2[1] / d2[0], d2[1] / d2[0]);
    if tfs[2].0 != 0 || tfs[3].0 != 0 {
        return Err(bad_tf(
            3,
            "tower-acceleration feedback (TF3) and actuator (TF4) must be off (order 0)",
        ));
    }
    // U1 = GS * CNST(1) * (CNST(2) - rpm): the sign of the gain on (rpm - set point) is -CNST(1).
    let sign = -cnst[0];
    let conv = sign / (6.0 * n_gb);
    let (gs1, gs2, a, p) = (cnst[6], cnst[7], cnst[8], cnst[9]);
    if !(gs1 > 0.0 && gs2 > gs1) {
        return Err(f.bad(
            "CNST(7..8)",
            &format!("{gs1} {gs2}"),
            "need 0 < GSPit1 < GSPit2",
        ));
    }
    let ratio = gs2 / gs1;
    let pitch: Vec<f64> = (0..ACH_SCHEDULE_POINTS)
        .map(|i| gs1 * ratio.powf(i as f64 / (ACH_SCHEDULE_POINTS - 1) as f64))
        .collect();
    let gs: Vec<f64> = pitch.iter().map(|x| a * x.powf(p)).collect();
    notes.push(format!(
        "pitch: PitchCntrl_ACH (pitch.ipt): gain schedule GS = {a} theta^{p} (theta clipped to [{gs1}, {gs2}] rad) \
         tabulated at {ACH_SCHEDULE_POINTS} geometric points; KI = {ki_deg_rpm} deg/(rpm s), KP = {kp_deg_rpm} deg/rpm, \
         KD = {kd_deg_rpm_s} deg s/rpm, lag {tau} s on P+D, converted by 1/(6 GBRatio); anti-windup CNST(3) = {} \
         -> {} rad/s per rad; gain ramp over the first 5 s after TPCOn not represented; no pitch-rate limit in this controller",
        cnst[2],
        cnst[2] * 6.0 * n_gb
    ));
    Ok((
        PitchController {
            reference_generator_speed_rad_s: cnst[1] * RPM * n_gb,
            schedule_kp_s: gs.iter().map(|g| g * kp_deg_rpm * conv).collect(),
            schedule_ki: gs.iter().map(|g| g * ki_deg_rpm * conv).collect(),
            schedule_kd_s2: gs.iter().map(|g| g * kd_deg_rpm_s * conv).collect(),
            schedule_pitch_rad: pitch,
            pd_filter_time_constant_s: tau,
            anti_windup_rad_s_per_rad: Some(cnst[2] * 6.0 * n_gb),
            speed_filter_corner_rad_s: None,
            min_pitch_rad: cnst[3] * PI / 180.0,
            max_pitch_rad: cnst[4] * PI / 180.0,
            max_pitch_rate_rad_s: None,
            sample_time_s: Some(cnst[5]),
            source: format!("{}: CNST(1..10), TF1 (integral), TF2 (PD)", f.display),
        },
        cnst[3] * PI / 180.0,
    ))
}
