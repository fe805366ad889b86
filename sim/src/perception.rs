//! Joint perception from relative motion (docs/experiments.md §5.3, geometric mode).
//!
//! For an attached pair (A, B) with pose trajectories `T_A(t)`, `T_B(t)`:
//! `rel_t = T_A(t)⁻¹ T_B(t)` (B in A's frame) and `M_t = rel_t · rel_0⁻¹`, the
//! motion of B expressed in A's frame. θ_t = rotation angle of `M_t`,
//! d_t = displacement of B's origin in A's frame.
//!
//! * **static** (below the sensing threshold): max θ < 3° and max d < 2 cm;
//! * **prismatic**: max θ < 0.5° (noise level) and the displacements are
//!   collinear (perpendicular RMS residual < 5 mm); axis = principal direction;
//! * max θ in [0.5°, 3°) with d ≥ 2 cm is **ambiguous** — a small rotation
//!   about a distant axis looks like a translation (docs/experiments.md §5.3; docs/lab-notes.md §8.1);
//! * **revolute**: max θ ≥ 3°, rotation axes of all samples with θ_t > θ_max/2
//!   within 10° of their mean u, zero pitch (|M_t.translation · u| < 1 cm),
//!   axis point c from the least-squares fit `(I − R_t) c = p_t − (p_t·u) u`
//!   with RMS residual < 5 mm;
//! * anything else is **ambiguous** (no belief change).
//!
//! A joint is *detected* (revealed) when a prismatic motion travels ≥ 5 cm or a
//! revolute motion turns ≥ 45° (the paper's thresholds).

use nalgebra::{Isometry3, Matrix3, Point3, SymmetricEigen, Vector3};

use crate::world::{ConnId, Detection, JointKind, World};

/// Thresholds of the classifier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerceptionConfig {
    /// Rotations below this are noise (rad, default 0.5°).
    pub rot_noise: f64,
    /// Rotations at or above this are definite (rad, default 3°); also the
    /// rotational sensing threshold.
    pub rot_definite: f64,
    /// Translational sensing threshold (m, default 2 cm).
    pub sensing_dist: f64,
    /// Detection threshold for revolute joints (rad, default 45°).
    pub detect_angle: f64,
    /// Detection threshold for prismatic joints (m, default 5 cm).
    pub detect_dist: f64,
    /// Largest translation along the rotation axis for a revolute joint (m, 1 cm).
    pub max_pitch: f64,
    /// Largest RMS residual of the line / axis fits (m, 5 mm).
    pub max_residual: f64,
    /// Largest spread of the per-sample rotation axes (rad, 10°).
    pub axis_tolerance: f64,
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            rot_noise: 0.5 * deg,
            rot_definite: 3.0 * deg,
            sensing_dist: 0.02,
            detect_angle: 45.0 * deg,
            detect_dist: 0.05,
            max_pitch: 0.01,
            max_residual: 0.005,
            axis_tolerance: 10.0 * deg,
        }
    }
}

/// Classified relative motion of one pair; vectors in A's frame at t = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Below the sensing thresholds.
    Static,
    /// Pure translation along `axis`.
    Prismatic {
        /// Unit axis.
        axis: Vector3<f64>,
        /// Largest displacement along the axis (m).
        travel: f64,
    },
    /// Pure rotation about the line (`point`, `axis`).
    Revolute {
        /// Unit axis.
        axis: Vector3<f64>,
        /// A point on the axis.
        point: Point3<f64>,
        /// Largest rotation angle (rad).
        angle: f64,
    },
    /// Moved, but fits neither model (or rotation in the ambiguous band).
    Ambiguous {
        /// Largest rotation angle (rad).
        angle: f64,
        /// Largest displacement (m).
        dist: f64,
    },
}

impl Motion {
    /// The joint type revealed by this motion under the detection thresholds.
    pub fn detected(&self, cfg: &PerceptionConfig) -> Option<JointKind> {
        match *self {
            Motion::Prismatic { travel, .. } if travel >= cfg.detect_dist => {
                Some(JointKind::Prismatic)
            }
            Motion::Revolute { angle, .. } if angle >= cfg.detect_angle => {
                Some(JointKind::Revolute)
            }
            _ => None,
        }
    }

    /// Whether the motion exceeded the sensing threshold.
    pub fn moved(&self) -> bool {
        !matches!(self, Motion::Static)
    }
}

fn angle_axis(m: &Isometry3<f64>) -> (f64, Vector3<f64>) {
    match m.rotation.axis_angle() {
        Some((ax, ang)) => (ang, ax.into_inner()),
        None => (0.0, Vector3::z()),
    }
}

/// Classifies the motion of B relative to A. Both trajectories must have the
/// same length (samples at the same times); shorter input gives `Static`.
pub fn classify(
    traj_a: &[Isometry3<f64>],
    traj_b: &[Isometry3<f64>],
    cfg: &PerceptionConfig,
) -> Motion {
    let n = traj_a.len().min(traj_b.len());
    if n < 2 {
        return Motion::Static;
    }
    let rel: Vec<Isometry3<f64>> = (0..n).map(|t| traj_a[t].inv_mul(&traj_b[t])).collect();
    let rel0_inv = rel[0].inverse();
    let ms: Vec<Isometry3<f64>> = rel.iter().map(|r| r * rel0_inv).collect();
    let disp: Vec<Vector3<f64>> = rel
        .iter()
        .map(|r| r.translation.vector - rel[0].translation.vector)
        .collect();
    let angles: Vec<(f64, Vector3<f64>)> = ms.iter().map(angle_axis).collect();
    let max_angle = angles.iter().map(|a| a.0).fold(0.0, f64::max);
    let max_dist = disp.iter().map(|d| d.norm()).fold(0.0, f64::max);

    if max_angle < cfg.rot_definite && max_dist < cfg.sensing_dist {
        return Motion::Static;
    }
    let ambiguous = Motion::Ambiguous {
        angle: max_angle,
        dist: max_dist,
    };
    if max_angle < cfg.rot_noise {
        return fit_line(&disp, cfg).unwrap_or(ambiguous);
    }
    if max_angle < cfg.rot_definite {
        return ambiguous;
    }
    fit_axis(&ms, &angles, max_angle, cfg).unwrap_or(ambiguous)
}

fn fit_line(disp: &[Vector3<f64>], cfg: &PerceptionConfig) -> Option<Motion> {
    let n = disp.len() as f64;
    let mean = disp.iter().sum::<Vector3<f64>>() / n;
    let mut cov = Matrix3::zeros();
    for d in disp {
        let c = d - mean;
        cov += c * c.transpose();
    }
    let eig = SymmetricEigen::new(cov / n);
    let (imax, _) =
        eig.eigenvalues.iter().enumerate().fold(
            (0, f64::MIN),
            |b, (i, v)| if *v > b.1 { (i, *v) } else { b },
        );
    let mut axis: Vector3<f64> = eig.eigenvectors.column(imax).into_owned();
    // Orient along the largest displacement.
    let far = disp
        .iter()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .copied()
        .unwrap_or_else(Vector3::zeros);
    if far.dot(&axis) < 0.0 {
        axis = -axis;
    }
    let resid2: f64 = disp
        .iter()
        .map(|d| {
            let c = d - mean;
            (c - axis * c.dot(&axis)).norm_squared()
        })
        .sum::<f64>()
        / n;
    if resid2.sqrt() > cfg.max_residual {
        return None;
    }
    let travel = disp.iter().map(|d| d.dot(&axis).abs()).fold(0.0, f64::max);
    Some(Motion::Prismatic { axis, travel })
}

fn fit_axis(
    ms: &[Isometry3<f64>],
    angles: &[(f64, Vector3<f64>)],
    max_angle: f64,
    cfg: &PerceptionConfig,
) -> Option<Motion> {
    let (_, ref_axis) = angles.iter().copied().max_by(|a, b| a.0.total_cmp(&b.0))?;
    let mut sum = Vector3::zeros();
    let mut used = Vec::new();
    for (i, (ang, ax)) in angles.iter().enumerate() {
        if *ang > max_angle / 2.0 {
            let ax = if ax.dot(&ref_axis) < 0.0 { -ax } else { *ax };
            sum += ax;
            used.push((i, ax));
        }
    }
    let u = sum.try_normalize(1e-12)?;
    if used
        .iter()
        .any(|(_, ax)| ax.dot(&u).clamp(-1.0, 1.0).acos() > cfg.axis_tolerance)
    {
        return None;
    }
    // Zero pitch: translation along the axis is invariant to the axis position.
    if ms
        .iter()
        .any(|m| m.translation.vector.dot(&u).abs() > cfg.max_pitch)
    {
        return None;
    }
    // Least-squares axis point: (I − R) c = p − (p·u) u, regularised along u.
    let mut lhs = u * u.transpose();
    let mut rhs = Vector3::zeros();
    let rows: Vec<(Matrix3<f64>, Vector3<f64>)> = ms
        .iter()
        .map(|m| {
            let a = Matrix3::identity() - m.rotation.to_rotation_matrix().into_inner();
            let p = m.translation.vector;
            (a, p - u * p.dot(&u))
        })
        .collect();
    for (a, b) in &rows {
        lhs += a.transpose() * a;
        rhs += a.transpose() * b;
    }
    let c = lhs.try_inverse()? * rhs;
    let resid2 = rows
        .iter()
        .map(|(a, b)| (a * c - b).norm_squared())
        .sum::<f64>()
        / rows.len() as f64;
    if resid2.sqrt() > cfg.max_residual {
        return None;
    }
    Some(Motion::Revolute {
        axis: u,
        point: Point3::from(c),
        angle: max_angle,
    })
}

/// What perception reports after an action.
#[derive(Clone, Debug, PartialEq)]
pub struct Perception {
    /// Per connection (indexed by `ConnId`), the classified motion.
    pub motions: Vec<Motion>,
}

impl Perception {
    /// Connections whose motion revealed a joint, with the perceived type.
    pub fn detections(&self, cfg: &PerceptionConfig) -> Vec<Detection> {
        self.motions
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                m.detected(cfg).map(|kind| Detection {
                    conn: ConnId(i as u32),
                    kind,
                })
            })
            .collect()
    }

    /// Connections that moved above the sensing threshold.
    pub fn moved(&self) -> Vec<ConnId> {
        self.motions
            .iter()
            .enumerate()
            .filter(|(_, m)| m.moved())
            .map(|(i, _)| ConnId(i as u32))
            .collect()
    }
}

/// Classifies every attached pair of `world` from per-part pose trajectories
/// (`trajectories[part][t]`).
pub fn perceive(
    world: &World,
    trajectories: &[Vec<Isometry3<f64>>],
    cfg: &PerceptionConfig,
) -> Perception {
    let motions = world
        .connections()
        .iter()
        .map(
            |c| match (trajectories.get(c.a.index()), trajectories.get(c.b.index())) {
                (Some(ta), Some(tb)) => classify(ta, tb, cfg),
                _ => Motion::Static,
            },
        )
        .collect();
    Perception { motions }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn iso(t: Vector3<f64>, axis: Vector3<f64>, ang: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_scaled_axis(axis * ang),
        )
    }

    fn fixed(n: usize) -> Vec<Isometry3<f64>> {
        vec![Isometry3::identity(); n]
    }

    #[test]
    fn slide_is_prismatic_and_detected_past_5cm() {
        let cfg = PerceptionConfig::default();
        let b: Vec<_> = (0..20)
            .map(|t| {
                iso(
                    Vector3::new(0.3 + 0.004 * t as f64, 0.0, 0.0),
                    Vector3::z(),
                    0.0,
                )
            })
            .collect();
        let m = classify(&fixed(20), &b, &cfg);
        let Motion::Prismatic { axis, travel } = m else {
            panic!("{m:?}")
        };
        assert!((axis - Vector3::x()).norm() < 1e-6);
        assert!((travel - 0.076).abs() < 1e-9);
        assert_eq!(m.detected(&cfg), Some(JointKind::Prismatic));
        // 3 cm: moved, classified, but not revealed.
        let short: Vec<_> = b[..9].to_vec();
        let m = classify(&fixed(9), &short, &cfg);
        assert!(matches!(m, Motion::Prismatic { .. }));
        assert_eq!(m.detected(&cfg), None);
    }

    #[test]
    fn hinge_is_revolute_with_axis_and_point() {
        let cfg = PerceptionConfig::default();
        // B rotates about the vertical line through (0.1, 0.2, 0) in A's frame.
        let c = Vector3::new(0.1, 0.2, 0.0);
        let b0 = Vector3::new(0.3, 0.2, 0.05);
        let b: Vec<_> = (0..30)
            .map(|t| {
                let ang = t as f64 * 0.05;
                let r = UnitQuaternion::from_scaled_axis(Vector3::z() * ang);
                Isometry3::from_parts(Translation3::from(c + r * (b0 - c)), r)
            })
            .collect();
        let m = classify(&fixed(30), &b, &cfg);
        let Motion::Revolute { axis, point, angle } = m else {
            panic!("{m:?}")
        };
        assert!(axis.cross(&Vector3::z()).norm() < 1e-6);
        // The point lies on the hinge line.
        let off = point.coords - c;
        assert!((off - axis * off.dot(&axis)).norm() < 1e-6, "{point:?}");
        assert!((angle - 1.45).abs() < 1e-9);
        assert_eq!(m.detected(&cfg), Some(JointKind::Revolute));
    }

    #[test]
    fn small_rotation_about_distant_axis_is_not_prismatic() {
        let cfg = PerceptionConfig::default();
        // 2° about an axis 1 m away moves B's origin by 3.5 cm.
        let c = Vector3::new(-1.0, 0.0, 0.0);
        let b: Vec<_> = (0..10)
            .map(|t| {
                let r = UnitQuaternion::from_scaled_axis(
                    Vector3::z() * (t as f64 * 0.2f64.to_radians()),
                );
                Isometry3::from_parts(Translation3::from(c + r * (-c)), r)
            })
            .collect();
        let m = classify(&fixed(10), &b, &cfg);
        assert!(matches!(m, Motion::Ambiguous { .. }), "{m:?}");
        assert_eq!(m.detected(&cfg), None);
    }

    #[test]
    fn screw_motion_is_rejected_and_jitter_is_static() {
        let cfg = PerceptionConfig::default();
        let b: Vec<_> = (0..20)
            .map(|t| {
                iso(
                    Vector3::new(0.0, 0.0, 0.005 * t as f64),
                    Vector3::z(),
                    0.06 * t as f64,
                )
            })
            .collect();
        assert!(matches!(
            classify(&fixed(20), &b, &cfg),
            Motion::Ambiguous { .. }
        ));
        let jitter: Vec<_> = (0..20)
            .map(|t| {
                iso(
                    Vector3::new(0.003 * (t % 2) as f64, 0.0, 0.0),
                    Vector3::x(),
                    0.01 * (t % 3) as f64,
                )
            })
            .collect();
        assert_eq!(classify(&fixed(20), &jitter, &cfg), Motion::Static);
    }

    #[test]
    fn relative_motion_ignores_common_motion() {
        let cfg = PerceptionConfig::default();
        // Both parts swing together about a far hinge: no relative motion.
        let traj: Vec<_> = (0..20)
            .map(|t| iso(Vector3::new(0.5, 0.0, 0.0), Vector3::z(), 0.08 * t as f64))
            .collect();
        let a: Vec<_> = traj
            .iter()
            .map(|p| p * iso(Vector3::new(0.1, 0.0, 0.0), Vector3::z(), 0.0))
            .collect();
        let b: Vec<_> = traj
            .iter()
            .map(|p| p * iso(Vector3::new(0.2, 0.0, 0.1), Vector3::y(), 0.3))
            .collect();
        assert_eq!(classify(&a, &b, &cfg), Motion::Static);
    }
}
