//! `hardpoints.toml`: the Appendix C pickup points in the TABLE frame (mm, X forward from the axle's
//! wheel centre, right-hand corner with negative Y, Z up from the table datum). Conversion to vehicle
//! axes is done only in `crate::frames`.

use crate::units::SourceFile;
use crate::LoadError;
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// What a pickup point is. Names as in `hardpoints.toml` (`snake_case`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointRole {
    LowerWishboneFrontInner,
    LowerWishboneRearInner,
    UpperWishboneFrontInner,
    UpperWishboneRearInner,
    /// Front: tie-rod inner end at the rack; rear: toe (track/straight) link inner end.
    TieRodInner,
    UpperWishboneOuter,
    LowerWishboneOuter,
    /// Front: tie-rod outer end on the steering arm; rear: toe link outer end.
    TieRodOuter,
    ContactPoint,
    WheelCentre,
    /// Pushrod end on the upright.
    PushrodOuter,
    /// Pushrod end on the rocker.
    RockerPushrod,
    RockerPivot,
    /// A second point on the rocker's rotation axis.
    RockerAxisPoint,
    /// Damper end on the rocker (front: damper only, the spring is a torsion spring on the rocker axis).
    RockerDamper,
    DamperChassis,
    /// Coil-over (spring + damper) end on the rocker (rear).
    RockerCoilover,
    CoiloverChassis,
    /// Kept as in the table, not used.
    Unassigned,
}

const LINKAGE_ROLES: [PointRole; 16] = [
    PointRole::LowerWishboneFrontInner,
    PointRole::LowerWishboneRearInner,
    PointRole::UpperWishboneFrontInner,
    PointRole::UpperWishboneRearInner,
    PointRole::TieRodInner,
    PointRole::UpperWishboneOuter,
    PointRole::LowerWishboneOuter,
    PointRole::TieRodOuter,
    PointRole::ContactPoint,
    PointRole::WheelCentre,
    PointRole::PushrodOuter,
    PointRole::RockerPushrod,
    PointRole::RockerPivot,
    PointRole::RockerAxisPoint,
    PointRole::RockerDamper,
    PointRole::DamperChassis,
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    x: f64,
    y: f64,
    z: f64,
    role: PointRole,
    source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFrame {
    unit: Spanned<String>,
    #[allow(dead_code)]
    x: String,
    #[allow(dead_code)]
    y: String,
    #[allow(dead_code)]
    z: String,
    #[allow(dead_code)]
    source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    frame: RawFrame,
    front: BTreeMap<String, Spanned<RawPoint>>,
    rear: BTreeMap<String, Spanned<RawPoint>>,
}

/// One table row, in the table frame (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct TablePoint {
    /// Table name, e.g. `P10`, `P17_ext40`.
    pub name: String,
    pub x_mm: f64,
    pub y_mm: f64,
    pub z_mm: f64,
    pub role: PointRole,
    pub source: String,
}

/// Whether the axle's strut (the translational element on the rocker) is a damper alone or a coil-over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrutKind {
    /// Damper only; the spring is a torsion spring about the rocker axis (F312 front).
    Damper,
    /// Spring and damper on one axis (F312 rear).
    Coilover,
}

/// All points of one axle (the table's right-hand corner).
#[derive(Debug, Clone, PartialEq)]
pub struct AxleHardpoints {
    pub points: Vec<TablePoint>,
    pub strut: StrutKind,
}

impl AxleHardpoints {
    /// The point with a role; roles other than `Unassigned` are unique and the linkage roles are
    /// guaranteed present after loading. Strut roles: `RockerDamper`/`DamperChassis` also find the
    /// coil-over points on a coil-over axle.
    pub fn get(&self, role: PointRole) -> &TablePoint {
        let role = match (self.strut, role) {
            (StrutKind::Coilover, PointRole::RockerDamper) => PointRole::RockerCoilover,
            (StrutKind::Coilover, PointRole::DamperChassis) => PointRole::CoiloverChassis,
            _ => role,
        };
        self.points
            .iter()
            .find(|p| p.role == role)
            .expect("linkage roles validated at load")
    }

    /// The point with a table name, e.g. `P9`.
    pub fn by_name(&self, name: &str) -> Option<&TablePoint> {
        self.points.iter().find(|p| p.name == name)
    }
}

/// Front and rear tables.
#[derive(Debug, Clone, PartialEq)]
pub struct Hardpoints {
    pub front: AxleHardpoints,
    pub rear: AxleHardpoints,
}

fn load_axle(
    file: &SourceFile,
    axle: &str,
    raw: &BTreeMap<String, Spanned<RawPoint>>,
) -> Result<AxleHardpoints, LoadError> {
    let mut points = Vec::with_capacity(raw.len());
    for (name, sp) in raw {
        let p = sp.get_ref();
        let key = format!("{axle}.{name}");
        let span = Some(sp.span());
        if ![p.x, p.y, p.z]
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 3000.0)
        {
            return Err(file.error(
                &key,
                span,
                "coordinates must be finite and within +-3000 mm",
            ));
        }
        if p.y > 0.0 {
            return Err(file.error(&key, span, format!("y = {} mm > 0: the table gives the right-hand corner (y <= 0 mm); the left side is mirrored", p.y)));
        }
        if p.source.trim().is_empty() {
            return Err(file.error(&key, span, "empty source"));
        }
        if p.role != PointRole::Unassigned {
            if let Some(other) = points.iter().find(|q: &&TablePoint| q.role == p.role) {
                return Err(file.error(
                    &key,
                    span,
                    format!("role {:?} already given to {}", p.role, other.name),
                ));
            }
        }
        points.push(TablePoint {
            name: name.clone(),
            x_mm: p.x,
            y_mm: p.y,
            z_mm: p.z,
            role: p.role,
            source: p.source.clone(),
        });
    }
    let has = |r: PointRole| points.iter().any(|p| p.role == r);
    let strut = if has(PointRole::RockerCoilover) || has(PointRole::CoiloverChassis) {
        StrutKind::Coilover
    } else {
        StrutKind::Damper
    };
    for role in LINKAGE_ROLES {
        let role = match (strut, role) {
            (StrutKind::Coilover, PointRole::RockerDamper) => PointRole::RockerCoilover,
            (StrutKind::Coilover, PointRole::DamperChassis) => PointRole::CoiloverChassis,
            _ => role,
        };
        if !has(role) {
            return Err(file.error(
                axle,
                None,
                format!("no point has role {role:?}; the kinematics needs it"),
            ));
        }
    }
    let a = AxleHardpoints { points, strut };
    let (cp, wc) = (
        a.get(PointRole::ContactPoint),
        a.get(PointRole::WheelCentre),
    );
    if cp.z_mm >= wc.z_mm - 100.0 {
        return Err(file.error(
            &format!("{axle}.{}", cp.name),
            None,
            "contact point must lie at least 100 mm below the wheel centre",
        ));
    }
    if wc.x_mm != 0.0 {
        return Err(file.error(
            &format!("{axle}.{}", wc.name),
            None,
            "the table's X is measured from the wheel centre, so the wheel centre must have x = 0",
        ));
    }
    Ok(a)
}

impl Hardpoints {
    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        if raw.frame.unit.get_ref() != "mm" {
            return Err(file.error(
                "frame.unit",
                Some(raw.frame.unit.span()),
                "the table frame unit must be \"mm\"",
            ));
        }
        Ok(Self {
            front: load_axle(file, "front", &raw.front)?,
            rear: load_axle(file, "rear", &raw.rear)?,
        })
    }
}
