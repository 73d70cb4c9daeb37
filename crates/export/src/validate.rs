//! Input checks run before any file is touched, so a bad trajectory never produces a file.

use crate::error::ExportError;
use crate::{ExportInput, Format};

/// Relative tolerance on the spacing of samples for URScript replay. The planner places ticks at
/// `k * period`, so real spacings differ from the period by rounding only (~1e-16 s).
const SPACING_TOLERANCE: f64 = 1e-6;

/// The largest time (s) whose nanosecond count fits a u64, with margin for rounding.
const MAX_TIME: f64 = 1.8e10;

pub(crate) fn validate(input: &ExportInput, format: Format) -> Result<(), ExportError> {
    let trajectory = input.trajectory;
    let period = trajectory.period;
    if !(period.is_finite() && period > 0.0) {
        return Err(ExportError::InvalidPeriod { period });
    }
    if trajectory.samples.is_empty() {
        return Err(ExportError::EmptyTrajectory);
    }
    crate::check_format(input.model, format)?;
    for (joint, &value) in input.acceleration_limits.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(ExportError::InvalidAccelerationLimit {
                joint: joint + 1,
                value,
            });
        }
    }

    let mut previous: Option<f64> = None;
    for (k, s) in trajectory.samples.iter().enumerate() {
        let finite = |field: String, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ExportError::NonFinite {
                    sample: k,
                    field,
                    value,
                })
            }
        };
        finite("t".into(), s.t)?;
        for j in 0..6 {
            finite(format!("q{}", j + 1), s.q[j])?;
            finite(format!("qd{}", j + 1), s.qd[j])?;
            finite(format!("qdd{}", j + 1), s.qdd[j])?;
        }
        let p = s.tcp.translation.vector;
        for (name, v) in [("tcp.x", p.x), ("tcp.y", p.y), ("tcp.z", p.z)] {
            finite(name.into(), v)?;
        }
        let r = s.tcp.rotation;
        for (name, v) in [
            ("tcp.qw", r.w),
            ("tcp.qx", r.i),
            ("tcp.qy", r.j),
            ("tcp.qz", r.k),
        ] {
            finite(name.into(), v)?;
        }
        if s.t < 0.0 {
            return Err(ExportError::NegativeTime { sample: k, t: s.t });
        }
        if s.t > MAX_TIME {
            return Err(ExportError::TimeTooLarge { sample: k, t: s.t });
        }
        if u32::try_from(s.slot).is_err() {
            return Err(ExportError::SlotOutOfRange {
                sample: k,
                slot: s.slot,
            });
        }
        if let Some(prev) = previous {
            if s.t <= prev {
                return Err(ExportError::TimeNotIncreasing {
                    sample: k,
                    previous: prev,
                    t: s.t,
                });
            }
            let dt = s.t - prev;
            if format == Format::UrScript && (dt - period).abs() > SPACING_TOLERANCE * period {
                return Err(ExportError::NonUniformSpacing {
                    sample: k,
                    dt,
                    period,
                });
            }
        }
        previous = Some(s.t);
    }
    Ok(())
}
