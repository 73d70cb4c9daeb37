//! Cartesian segment geometry: poses along LIN and CIRC segments as functions of `u` in [0, 1].

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::PlanError;

/// A Cartesian segment from a start pose, evaluable at any `u` in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CartesianPath {
    /// Straight line, SLERP.
    Line {
        /// Start pose.
        start: Isometry3<f64>,
        /// End pose.
        end: Isometry3<f64>,
    },
    /// Circular arc, SLERP from start to end orientation.
    Arc {
        /// Start pose (its position is on the circle).
        start: Isometry3<f64>,
        /// End pose.
        end: Isometry3<f64>,
        /// Circle centre.
        centre: Vector3<f64>,
        /// Unit vector from the centre to the start position.
        e1: Vector3<f64>,
        /// Unit vector in the circle's plane, perpendicular to `e1`, towards the motion.
        e2: Vector3<f64>,
        /// Radius (m).
        radius: f64,
        /// Swept angle from start to end through the via point (rad, in (0, 2 pi)).
        sweep: f64,
    },
}

/// Points closer than this to one line cannot define a circle (m).
const COLLINEAR_TOLERANCE: f64 = 1e-9;

/// A turn within this of a half turn (rad) is refused. The slerp turns the short way round; at a
/// half turn there is none, and near one the way is the sign of a quaternion dot product of
/// about half the distance to it. A segment starts at the forward kinematics of where the
/// previous one ended, a few 1e-16 off that target, so a half turn given exactly (quaternions
/// [0, 1, 0, 0] then [0, 0, 1, 0], say) would turn whichever way rounding picked. The margin is
/// far above that noise and far below any distance from a half turn a user would mean.
pub const HALF_TURN_MARGIN: f64 = 1e-9;

/// Refuses a move whose orientation turns by a half turn, whose direction nothing decides.
fn check_turn(start: &Isometry3<f64>, end: &Isometry3<f64>) -> Result<(), PlanError> {
    let turn = start.rotation.angle_to(&end.rotation);
    if std::f64::consts::PI - turn < HALF_TURN_MARGIN {
        return Err(PlanError::Definition(format!(
            "the tool turns by {:.7} degrees from the segment's start to its end, within \
             {HALF_TURN_MARGIN:e} rad of a half turn, which could go either way round; add a \
             waypoint part-way through the turn to choose its direction",
            turn.to_degrees()
        )));
    }
    Ok(())
}

impl CartesianPath {
    /// A straight line; fails on a half turn of the orientation ([`HALF_TURN_MARGIN`]).
    pub fn line(start: Isometry3<f64>, end: Isometry3<f64>) -> Result<CartesianPath, PlanError> {
        check_turn(&start, &end)?;
        Ok(CartesianPath::Line { start, end })
    }

    /// The arc from `start` through `via` to `end` (positions); fails on collinear points and on
    /// a half turn of the orientation ([`HALF_TURN_MARGIN`]).
    pub fn arc(
        start: Isometry3<f64>,
        via: &Isometry3<f64>,
        end: Isometry3<f64>,
    ) -> Result<CartesianPath, PlanError> {
        check_turn(&start, &end)?;
        let a = start.translation.vector;
        let b = via.translation.vector;
        let c = end.translation.vector;
        let (ab, ac) = (b - a, c - a);
        let normal = ab.cross(&ac);
        let n2 = normal.norm_squared();
        if n2.sqrt() <= COLLINEAR_TOLERANCE * ab.norm().max(ac.norm()).max(1.0) {
            return Err(PlanError::Definition(
                "circ: start, via and end positions are collinear (or coincide), so they define \
                 no circle"
                    .into(),
            ));
        }
        // Circumcentre of the triangle (a, b, c).
        let offset = (ab.norm_squared() * ac.cross(&normal)
            + ac.norm_squared() * normal.cross(&ab))
            / (2.0 * n2);
        let centre = a + offset;
        let radius = offset.norm();
        let e1 = (a - centre) / radius;
        let axis = normal / n2.sqrt();
        let e2 = axis.cross(&e1);
        let angle_of = |p: Vector3<f64>| {
            let d = p - centre;
            let angle = d.dot(&e2).atan2(d.dot(&e1));
            if angle < 0.0 {
                angle + std::f64::consts::TAU
            } else {
                angle
            }
        };
        // The normal a->b x a->c orients the circle so that b comes before c.
        let sweep = angle_of(c);
        Ok(CartesianPath::Arc {
            start,
            end,
            centre,
            e1,
            e2,
            radius,
            sweep,
        })
    }

    fn orientation(start: &Isometry3<f64>, end: &Isometry3<f64>, u: f64) -> UnitQuaternion<f64> {
        let q = start
            .rotation
            .try_slerp(&end.rotation, u, 1e-12)
            .unwrap_or(start.rotation);
        // Between nearly equal orientations the slerp comes back up to about 1e-9 off unit
        // length (measured: 1 - 1.08e-9 over a 0.19 mrad turn), which the solvers refuse.
        UnitQuaternion::new_normalize(q.into_inner())
    }

    /// The pose at `u` in [0, 1].
    pub fn pose(&self, u: f64) -> Isometry3<f64> {
        let (CartesianPath::Line { start, end } | CartesianPath::Arc { start, end, .. }) = self;
        Isometry3::from_parts(
            Translation3::from(self.position(u)),
            Self::orientation(start, end, u),
        )
    }

    /// The TCP position at `u` in [0, 1].
    pub fn position(&self, u: f64) -> Vector3<f64> {
        match self {
            CartesianPath::Line { start, end } => {
                start.translation.vector.lerp(&end.translation.vector, u)
            }
            CartesianPath::Arc {
                end,
                centre,
                e1,
                e2,
                radius,
                sweep,
                ..
            } => {
                if u >= 1.0 {
                    return end.translation.vector;
                }
                let (s, c) = (u * sweep).sin_cos();
                centre + (c * e1 + s * e2) * *radius
            }
        }
    }

    /// How far `pose` lies from the path between `u0` and `u1`: the distance (m) of its
    /// position from the path's point at the parameter where it projects onto that piece's chord
    /// (clamped to the piece), and the smallest angle (rad) between its orientation and the
    /// commanded orientations of the piece's poses whose positions lie within `tolerance` of its
    /// own ([`CartesianPath::angle_over`] that window; the angle at the projection when none
    /// does). The distance is exact on a line; on an arc it is the distance to a point of the
    /// piece next to the nearest one, so it never understates (pieces are a sampling step long,
    /// far shorter than the radius).
    ///
    /// The window matters where the tool turns much faster than it moves: an along-track offset
    /// that the position allows would otherwise count as an angle (0.1 rad per mm on a move
    /// turning 1.26 rad over 13 mm), and where it does not move at all, the position tells
    /// nothing about where along the turn a sample is.
    pub fn deviation_over(
        &self,
        u0: f64,
        u1: f64,
        pose: &Isometry3<f64>,
        tolerance: f64,
    ) -> (f64, f64) {
        let p = &pose.translation.vector;
        let a = self.position(u0);
        let chord = self.position(u1) - a;
        let length = chord.norm();
        // How far along the chord the sample projects (m), before clamping to the piece.
        let along = if length > 0.0 {
            (p - a).dot(&chord) / length
        } else {
            0.0
        };
        let f = if length > 0.0 {
            (along / length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let u = u0 + f * (u1 - u0);
        let distance = (self.position(u) - p).norm();
        let path_length = self.length();
        let (from, to) = if distance > tolerance {
            (u, u)
        } else if length > 0.0 && path_length > 0.0 {
            // The poses within `tolerance`: along the track, around the foot of the
            // perpendicular, as far as the perpendicular distance leaves room. Metres per unit
            // of `u` from the path's length: exact on a line, on the strict side on an arc.
            let across = (p - a - chord * (along / length)).norm();
            let reach = (tolerance * tolerance - across * across).max(0.0).sqrt();
            let centre = u0 + along / path_length;
            let half = reach / path_length;
            let (from, to) = ((centre - half).max(u0), (centre + half).min(u1));
            if from <= to { (from, to) } else { (u, u) }
        } else {
            (u0, u1)
        };
        (distance, self.angle_over(from, to, &pose.rotation))
    }

    /// The smallest angle (rad) between `rotation` and the orientations the path passes through
    /// between `u0` and `u1`. The orientation turns along one geodesic (the slerp from the
    /// start's to the end's), so this is the angle to the nearest point of that arc of the unit
    /// quaternions' great circle, in closed form. It is measured apart from the position: on a
    /// move that turns the tool without moving it, the position tells nothing about where along
    /// the turn a sample is.
    pub fn angle_over(&self, u0: f64, u1: f64, rotation: &UnitQuaternion<f64>) -> f64 {
        let (CartesianPath::Line { start, end } | CartesianPath::Arc { start, end, .. }) = self;
        let from = Self::orientation(start, end, u0);
        let a = from.coords;
        let mut b = Self::orientation(start, end, u1).coords;
        if a.dot(&b) < 0.0 {
            b = -b;
        }
        // (a, e): an orthonormal basis of the plane of the great circle through a and b.
        let across = b - a * a.dot(&b);
        let norm = across.norm();
        // Below this the piece does not turn (half its angle, in the quaternions' coordinates),
        // and `across` is rounding noise, no direction.
        if norm <= 1e-12 {
            return from.angle_to(rotation);
        }
        // A second pass removes what rounding left of a in the first.
        let across = across - a * a.dot(&across);
        let e = across.normalize();
        // Half the piece's turn, in (0, pi/2]; from `norm`, which rounding cannot make negative
        // (`b . e` can be, for turns of 1e-11 to 1e-8 rad).
        let sweep = norm.atan2(a.dot(&b));
        // q and -q are the same rotation; each is nearest to its own point of the arc.
        [rotation.coords, -rotation.coords]
            .iter()
            .map(|q| {
                let phi = q.dot(&e).atan2(q.dot(&a)).max(0.0).min(sweep);
                let nearest = UnitQuaternion::new_normalize(Quaternion::from_vector(
                    a * phi.cos() + e * phi.sin(),
                ));
                nearest.angle_to(rotation)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Length of the TCP path (m) and rotation from start to end (rad).
    pub fn extent(&self) -> (f64, f64) {
        let (start, end) = match self {
            CartesianPath::Line { start, end } | CartesianPath::Arc { start, end, .. } => {
                (start, end)
            }
        };
        (self.length(), start.rotation.angle_to(&end.rotation))
    }

    /// Length of the TCP path (m).
    fn length(&self) -> f64 {
        match self {
            CartesianPath::Line { start, end } => {
                (end.translation.vector - start.translation.vector).norm()
            }
            CartesianPath::Arc { radius, sweep, .. } => radius * sweep,
        }
    }

    /// Number of equal steps in `u` so that no step exceeds the given TCP translation and rotation.
    pub fn steps(&self, max_linear_step: f64, max_angular_step: f64) -> usize {
        let (length, angle) = self.extent();
        let n = (length / max_linear_step)
            .ceil()
            .max((angle / max_angular_step).ceil());
        (n as usize).max(1)
    }

    /// The unit normal of an arc's plane (for tests and reports); `None` for a line.
    pub fn arc_axis(&self) -> Option<Unit<Vector3<f64>>> {
        match self {
            CartesianPath::Line { .. } => None,
            CartesianPath::Arc { e1, e2, .. } => Some(Unit::new_normalize(e1.cross(e2))),
        }
    }
}
