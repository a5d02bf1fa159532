//! Typed Magic Formula coefficients, one `f64` field per TNO .tir key.
//!
//! Field names are the .tir key names verbatim (e.g. `PDY1`) so that the equations in
//! [`crate::mf`] read like the Pacejka book and the MF-Tyre manual. Defaults are the values
//! MFeval 4.0's `readTIR.m` assigns before reading a file; a key absent from the file keeps
//! that default and is listed in [`crate::Tyre::defaulted_keys`]. SI units throughout
//! (m, N, rad, Pa, s, kg) — the parser rejects files whose `[UNITS]` section says otherwise.
#![allow(non_snake_case)]

macro_rules! mf_params {
    ($($name:ident = $default:expr),* $(,)?) => {
        /// All numeric parameters of a TNO .tir file (MF 5.2 / 6.1 / 6.2 and MF-Swift extras).
        /// Units are those of the .tir format in SI (`[UNITS]` meter/newton/radians/kg/second).
        #[derive(Debug, Clone, PartialEq)]
        pub struct MfCoefficients { $(#[doc = concat!("`", stringify!($name), "` (readTIR default ", stringify!($default), ")")] pub $name: f64,)* }

        impl Default for MfCoefficients {
            fn default() -> Self { Self { $($name: $default,)* } }
        }

        impl MfCoefficients {
            /// Every numeric key this struct knows, in declaration order.
            pub const KEYS: &'static [&'static str] = &[$(stringify!($name),)*];

            /// Set a coefficient by its .tir key. Returns `false` for an unknown key.
            pub fn set(&mut self, key: &str, value: f64) -> bool {
                match key { $(stringify!($name) => { self.$name = value; true })* _ => false }
            }

            /// Read a coefficient by its .tir key.
            pub fn get(&self, key: &str) -> Option<f64> {
                match key { $(stringify!($name) => Some(self.$name),)* _ => None }
            }
        }
    };
}

mf_params! {
    FILE_VERSION = 3.0, FITTYP = 0.0, LONGVL = 16.7, VXLOW = 1.0, ROAD_INCREMENT = 0.01,
    ROAD_DIRECTION = 1.0, USER_SUB_ID = 815.0, N_TIRE_STATES = 4.0, USE_MODE = 124.0,
    HMAX_LOCAL = 2.5E-4, TIME_SWITCH_INTEG = 0.1, SWITCH_INTEG = 0.0,
    UNLOADED_RADIUS = 0.3135, WIDTH = 0.205, ASPECT_RATIO = 0.6, RIM_RADIUS = 0.1905,
    RIM_WIDTH = 0.152, INFLPRES = 220000.0, NOMPRES = 220000.0,
    MASS1 = 9.3, IXX = 0.391, IYY = 0.736, BELT_MASS = 7.0, BELT_IXX = 0.34, BELT_IYY = 0.6,
    GRAVITY = -9.81,
    FNOMIN = 4000.0, VERTICAL_STIFFNESS = 200000.0, VERTICAL_DAMPING = 50.0, MC_CONTOUR_A = 0.5,
    MC_CONTOUR_B = 0.5, BREFF = 8.4, DREFF = 0.27, FREFF = 0.07, Q_RE0 = 1.0, Q_V1 = 0.0,
    Q_V2 = 0.0, Q_FZ2 = 1.0E-4, Q_FCX = 0.0, Q_FCY = 0.0, Q_CAM = 0.0, PFZ1 = 0.0,
    BOTTOM_OFFST = 0.01, BOTTOM_STIFF = 2000000.0,
    Q_FCY2 = 0.0, Q_CAM1 = 0.0, Q_CAM2 = 0.0, Q_CAM3 = 0.0, Q_FYS1 = 0.0, Q_FYS2 = 0.0,
    Q_FYS3 = 0.0, ENV_C1 = 0.0, ENV_C2 = 0.0,
    LONGITUDINAL_STIFFNESS = 300000.0, LATERAL_STIFFNESS = 100000.0, YAW_STIFFNESS = 5000.0,
    FREQ_LONG = 80.0, FREQ_LAT = 40.0, FREQ_YAW = 50.0, FREQ_WINDUP = 70.0, DAMP_LONG = 0.04,
    DAMP_LAT = 0.04, DAMP_YAW = 0.04, DAMP_WINDUP = 0.04, DAMP_RESIDUAL = 0.0020,
    DAMP_VLOW = 0.0010, Q_BVX = 0.0, Q_BVT = 0.0, PCFX1 = 0.0, PCFX2 = 0.0, PCFX3 = 0.0,
    PCFY1 = 0.0, PCFY2 = 0.0, PCFY3 = 0.0, PCMZ1 = 0.0,
    Q_RA1 = 0.5, Q_RA2 = 1.0, Q_RB1 = 1.0, Q_RB2 = -1.0, ELLIPS_SHIFT = 0.8, ELLIPS_LENGTH = 1.0,
    ELLIPS_HEIGHT = 1.0, ELLIPS_ORDER = 1.8, ELLIPS_MAX_STEP = 0.025, ELLIPS_NWIDTH = 10.0,
    ELLIPS_NLENGTH = 10.0,
    PRESMIN = 10000.0, PRESMAX = 1000000.0, FZMIN = 100.0, FZMAX = 10000.0, KPUMIN = -1.5,
    KPUMAX = 1.5, ALPMIN = -1.5, ALPMAX = 1.5, CAMMIN = -0.175, CAMMAX = 0.175,
    LFZO = 1.0, LCX = 1.0, LMUX = 1.0, LEX = 1.0, LKX = 1.0, LHX = 1.0, LVX = 1.0, LCY = 1.0,
    LMUY = 1.0, LEY = 1.0, LKY = 1.0, LHY = 1.0, LVY = 1.0, LTR = 1.0, LRES = 1.0, LXAL = 1.0,
    LYKA = 1.0, LVYKA = 1.0, LS = 1.0, LKYC = 1.0, LKZC = 1.0, LVMX = 1.0, LMX = 1.0, LMY = 1.0,
    LMP = 1.0, LSGKP = 1.0, LSGAL = 1.0,
    PCX1 = 1.65, PDX1 = 1.3, PDX2 = -0.15, PDX3 = 0.0, PEX1 = 0.0, PEX2 = 0.0, PEX3 = 0.0,
    PEX4 = 0.0, PKX1 = 20.0, PKX2 = 0.0, PKX3 = 0.0, PHX1 = 0.0, PHX2 = 0.0, PVX1 = 0.0,
    PVX2 = 0.0, PPX1 = 0.0, PPX2 = 0.0, PPX3 = 0.0, PPX4 = 0.0, RBX1 = 20.0, RBX2 = 15.0,
    RBX3 = 0.0, RCX1 = 1.0, REX1 = 0.0, REX2 = 0.0, RHX1 = 0.0,
    QSX1 = 0.0, QSX2 = 0.0, QSX3 = 0.0, QSX4 = 5.0, QSX5 = 1.0, QSX6 = 10.0, QSX7 = 0.0,
    QSX8 = 0.0, QSX9 = 0.4, QSX10 = 0.0, QSX11 = 5.0, QSX12 = 0.0, QSX13 = 0.0, QSX14 = 0.0,
    PPMX1 = 0.0,
    PCY1 = 1.3, PDY1 = 1.1, PDY2 = -0.15, PDY3 = 0.0, PEY1 = 0.0, PEY2 = 0.0, PEY3 = 0.0,
    PEY4 = 0.0, PEY5 = 0.0, PKY1 = -20.0, PKY2 = 1.0, PKY3 = 0.0, PKY4 = 2.0, PKY5 = 0.0,
    PKY6 = -1.0, PKY7 = 0.0, PHY1 = 0.0, PHY2 = 0.0, PHY3 = 0.0, PVY1 = 0.0, PVY2 = 0.0,
    PVY3 = 0.0, PVY4 = 0.0, PPY1 = 0.0, PPY2 = 0.0, PPY3 = 0.0, PPY4 = 0.0, PPY5 = 0.0,
    RBY1 = 10.0, RBY2 = 10.0, RBY3 = 0.0, RBY4 = 0.0, RCY1 = 1.0, REY1 = 0.0, REY2 = 0.0,
    RHY1 = 0.0, RHY2 = 0.0, RVY1 = 0.0, RVY2 = 0.0, RVY3 = 0.0, RVY4 = 20.0, RVY5 = 2.0,
    RVY6 = 10.0,
    QSY1 = 0.01, QSY2 = 0.0, QSY3 = 4.0E-4, QSY4 = 4.0E-5, QSY5 = 0.0, QSY6 = 0.0, QSY7 = 0.85,
    QSY8 = -0.4,
    QBZ1 = 10.0, QBZ2 = 0.0, QBZ3 = 0.0, QBZ4 = 0.0, QBZ5 = 0.0, QBZ9 = 10.0, QBZ10 = 0.0,
    QCZ1 = 1.1, QDZ1 = 0.12, QDZ2 = 0.0, QDZ3 = 0.0, QDZ4 = 0.0, QDZ6 = 0.0, QDZ7 = 0.0,
    QDZ8 = -0.05, QDZ9 = 0.0, QDZ10 = 0.0, QDZ11 = 0.0, QEZ1 = 0.0, QEZ2 = 0.0, QEZ3 = 0.0,
    QEZ4 = 0.0, QEZ5 = 0.0, QHZ1 = 0.0, QHZ2 = 0.0, QHZ3 = 0.0, QHZ4 = 0.0, PPZ1 = 0.0,
    PPZ2 = 0.0, SSZ1 = 0.0, SSZ2 = 0.0, SSZ3 = 0.0, SSZ4 = 0.0,
    PDXP1 = 0.4, PDXP2 = 0.0, PDXP3 = 0.0, PKYP1 = 1.0, PDYP1 = 0.4, PDYP2 = 0.0, PDYP3 = 0.0,
    PDYP4 = 0.0, PHYP1 = 1.0, PHYP2 = 0.15, PHYP3 = 0.0, PHYP4 = -4.0, PECP1 = 0.5, PECP2 = 0.0,
    QDTP1 = 10.0, QCRP1 = 0.2, QCRP2 = 0.1, QBRP1 = 0.1, QDRP1 = 1.0,
    Q_A1 = 0.0, Q_A2 = 0.0, PTX1 = 0.0, PTX2 = 0.0, PTX3 = 0.0, PTY1 = 0.0, PTY2 = 0.0,
}
