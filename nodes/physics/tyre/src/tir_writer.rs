//! Writes [`MfCoefficients`] as a .tir file (all keys, SI units, LF line endings).
use crate::params::MfCoefficients;

/// Section of each key when writing; keys not listed go to `[MF_COEFFICIENTS]`... we keep the
/// standard TNO section names by key prefix.
fn section_of(key: &str) -> &'static str {
    match key {
        "FILE_VERSION" => "MDI_HEADER",
        "FITTYP" | "LONGVL" | "VXLOW" | "ROAD_INCREMENT" | "ROAD_DIRECTION" | "USER_SUB_ID"
        | "N_TIRE_STATES" | "USE_MODE" | "HMAX_LOCAL" | "TIME_SWITCH_INTEG" | "SWITCH_INTEG" => {
            "MODEL"
        }
        "UNLOADED_RADIUS" | "WIDTH" | "ASPECT_RATIO" | "RIM_RADIUS" | "RIM_WIDTH" => "DIMENSION",
        "INFLPRES" | "NOMPRES" => "OPERATING_CONDITIONS",
        "MASS1" | "IXX" | "IYY" | "BELT_MASS" | "BELT_IXX" | "BELT_IYY" | "GRAVITY" => "INERTIA",
        "PRESMIN" | "PRESMAX" => "INFLATION_PRESSURE_RANGE",
        "FZMIN" | "FZMAX" => "VERTICAL_FORCE_RANGE",
        "KPUMIN" | "KPUMAX" => "LONG_SLIP_RANGE",
        "ALPMIN" | "ALPMAX" => "SLIP_ANGLE_RANGE",
        "CAMMIN" | "CAMMAX" => "INCLINATION_ANGLE_RANGE",
        k if k.starts_with("Q_R") || k.starts_with("ELLIPS") => "CONTACT_PATCH",
        k if k.starts_with("Q_")
            || k.starts_with("BOTTOM")
            || k.starts_with("MC_")
            || k == "FNOMIN"
            || k == "VERTICAL_STIFFNESS"
            || k == "VERTICAL_DAMPING"
            || k == "BREFF"
            || k == "DREFF"
            || k == "FREFF"
            || k == "PFZ1"
            || k.starts_with("ENV_") =>
        {
            "VERTICAL"
        }
        k if k.ends_with("_STIFFNESS")
            || k.starts_with("FREQ_")
            || k.starts_with("DAMP_")
            || k.starts_with("PCF")
            || k == "PCMZ1" =>
        {
            "STRUCTURAL"
        }
        k if k.starts_with('L') => "SCALING_COEFFICIENTS",
        k if k.starts_with("QSX") || k == "PPMX1" => "OVERTURNING_COEFFICIENTS",
        k if k.starts_with("QSY") => "ROLLING_COEFFICIENTS",
        k if k.contains('P')
            && (k.ends_with("P1")
                || k.ends_with("P2")
                || k.ends_with("P3")
                || k.ends_with("P4"))
            && (k.starts_with("PDXP")
                || k.starts_with("PKYP")
                || k.starts_with("PDYP")
                || k.starts_with("PHYP")
                || k.starts_with("PECP")
                || k.starts_with("QDTP")
                || k.starts_with("QCRP")
                || k.starts_with("QBRP")
                || k.starts_with("QDRP")) =>
        {
            "TURNSLIP_COEFFICIENTS"
        }
        k if k.starts_with('Q') || k.starts_with("SSZ") || k.starts_with("PPZ") => {
            "ALIGNING_COEFFICIENTS"
        }
        k if k.contains('X') => "LONGITUDINAL_COEFFICIENTS",
        _ => "LATERAL_COEFFICIENTS",
    }
}

/// Render a complete .tir text. `header` is written first as `$`-comment lines.
pub fn to_tir_text(p: &MfCoefficients, header: &str) -> String {
    let mut out = String::new();
    for l in header.lines() {
        out.push_str("$ ");
        out.push_str(l);
        out.push('\n');
    }
    out.push_str("[MDI_HEADER]\nFILE_TYPE = 'tir'\nFILE_FORMAT = 'ASCII'\n");
    out.push_str("[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\nANGLE = 'radians'\nMASS = 'kg'\nTIME = 'second'\n");
    let mut sections: Vec<&'static str> = Vec::new();
    for k in MfCoefficients::KEYS {
        let s = section_of(k);
        if !sections.contains(&s) {
            sections.push(s);
        }
    }
    for s in sections {
        out.push_str(&format!("[{s}]\n"));
        for k in MfCoefficients::KEYS.iter().filter(|k| section_of(k) == s) {
            let v = p.get(k).unwrap_or_default();
            let name = if *k == "MASS1" { "MASS" } else { k };
            out.push_str(&format!("{name:<26} = {v:e}\n"));
        }
    }
    out
}
