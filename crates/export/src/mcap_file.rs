//! MCAP recordings with Foxglove's well-known JSON schemas, so Foxglove plots the joints and
//! animates the arm's frames without any user-side schema setup.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;

use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use nalgebra::{Isometry3, Matrix4, Rotation3, UnitQuaternion};
use serde::Serialize;
use urkin_kinematics::dh_transform;

use crate::ExportInput;
use crate::error::ExportError;

/// Topic of the joint states, one `foxglove.JointStates` message per sample.
pub const JOINT_STATES_TOPIC: &str = "/joint_states";
/// Topic of the frame transforms, one `foxglove.FrameTransforms` message per sample.
pub const TF_TOPIC: &str = "/tf";
/// Schema name Foxglove recognises for joint states.
pub const JOINT_STATES_SCHEMA_NAME: &str = "foxglove.JointStates";
/// Schema name Foxglove recognises for transform batches.
pub const FRAME_TRANSFORMS_SCHEMA_NAME: &str = "foxglove.FrameTransforms";
/// Name of the metadata record holding the robot, strategy, limits and plan report.
pub const METADATA_NAME: &str = "urkin";

/// The transform tree on `/tf`, root first. Each `/tf` message holds the eight transforms
/// between consecutive names, each relative to its parent: `world -> base` is the model's base
/// frame, `base -> link1 .. link5 -> link6` are the DH joint transforms (DH frame 0 is `base`,
/// frame 6 the flange `link6`), and `link6 -> tcp` is the model's tool frame.
pub const TF_FRAMES: [&str; 9] = [
    "world", "base", "link1", "link2", "link3", "link4", "link5", "link6", "tcp",
];

/// JSON Schema (`jsonschema` encoding) of the `/joint_states` messages, following the field
/// layout of Foxglove's `foxglove.JointStates` (effort omitted: the planner has no dynamics).
pub const JOINT_STATES_SCHEMA: &str = r#"{
  "title": "foxglove.JointStates",
  "description": "The state of a set of joints at one instant",
  "type": "object",
  "properties": {
    "timestamp": {
      "type": "object",
      "title": "time",
      "description": "Time of the joint states",
      "properties": {
        "sec": { "type": "integer", "minimum": 0 },
        "nsec": { "type": "integer", "minimum": 0, "maximum": 999999999 }
      },
      "required": ["sec", "nsec"]
    },
    "joints": {
      "type": "array",
      "description": "Joint states, base to flange",
      "items": {
        "type": "object",
        "title": "foxglove.JointState",
        "properties": {
          "name": { "type": "string", "description": "Joint name" },
          "position": { "type": "number", "description": "Joint position (rad)" },
          "velocity": { "type": "number", "description": "Joint velocity (rad/s)" },
          "acceleration": { "type": "number", "description": "Joint acceleration (rad/s^2)" }
        },
        "required": ["name"]
      }
    }
  },
  "required": ["timestamp", "joints"]
}"#;

/// JSON Schema (`jsonschema` encoding) of the `/tf` messages, following the field layout of
/// Foxglove's `foxglove.FrameTransforms`.
pub const FRAME_TRANSFORMS_SCHEMA: &str = r#"{
  "title": "foxglove.FrameTransforms",
  "description": "A set of transforms between reference frames",
  "type": "object",
  "properties": {
    "transforms": {
      "type": "array",
      "items": {
        "type": "object",
        "title": "foxglove.FrameTransform",
        "description": "Transform from the parent frame to the child frame",
        "properties": {
          "timestamp": {
            "type": "object",
            "title": "time",
            "properties": {
              "sec": { "type": "integer", "minimum": 0 },
              "nsec": { "type": "integer", "minimum": 0, "maximum": 999999999 }
            },
            "required": ["sec", "nsec"]
          },
          "parent_frame_id": { "type": "string" },
          "child_frame_id": { "type": "string" },
          "translation": {
            "type": "object",
            "title": "foxglove.Vector3",
            "description": "Position of the child frame's origin in the parent frame (m)",
            "properties": {
              "x": { "type": "number" },
              "y": { "type": "number" },
              "z": { "type": "number" }
            },
            "required": ["x", "y", "z"]
          },
          "rotation": {
            "type": "object",
            "title": "foxglove.Quaternion",
            "description": "Orientation of the child frame in the parent frame",
            "properties": {
              "x": { "type": "number" },
              "y": { "type": "number" },
              "z": { "type": "number" },
              "w": { "type": "number" }
            },
            "required": ["x", "y", "z", "w"]
          }
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
      }
    }
  },
  "required": ["transforms"]
}"#;

#[derive(Serialize, Clone, Copy)]
struct Time {
    sec: u64,
    nsec: u32,
}

impl Time {
    fn from_nanos(ns: u64) -> Self {
        Time {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Serialize)]
struct JointState<'a> {
    name: &'a str,
    position: f64,
    velocity: f64,
    acceleration: f64,
}

#[derive(Serialize)]
struct JointStates<'a> {
    timestamp: Time,
    joints: Vec<JointState<'a>>,
}

#[derive(Serialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Serialize)]
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'a str,
    child_frame_id: &'a str,
    translation: Vector3,
    rotation: Quaternion,
}

#[derive(Serialize)]
struct FrameTransforms<'a> {
    transforms: Vec<FrameTransform<'a>>,
}

/// Trajectory time (s) as MCAP nanoseconds; validation keeps `t` non-negative and in range.
pub(crate) fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

fn isometry_of_matrix(m: &Matrix4<f64>) -> Isometry3<f64> {
    let rotation = Rotation3::from_matrix_unchecked(m.fixed_view::<3, 3>(0, 0).into_owned());
    Isometry3::from_parts(
        m.fixed_view::<3, 1>(0, 3).into_owned().into(),
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

fn frame_transform<'a>(
    timestamp: Time,
    parent: &'a str,
    child: &'a str,
    pose: &Isometry3<f64>,
) -> FrameTransform<'a> {
    let p = pose.translation.vector;
    let r = pose.rotation;
    FrameTransform {
        timestamp,
        parent_frame_id: parent,
        child_frame_id: child,
        translation: Vector3 {
            x: p.x,
            y: p.y,
            z: p.z,
        },
        rotation: Quaternion {
            x: r.i,
            y: r.j,
            z: r.k,
            w: r.w,
        },
    }
}

fn json_text(value: &impl Serialize) -> Result<String, ExportError> {
    Ok(serde_json::to_string(value)?)
}

fn metadata(input: &ExportInput) -> Result<BTreeMap<String, String>, ExportError> {
    let model = input.model;
    let trajectory = input.trajectory;
    let mut m = BTreeMap::new();
    let mut put = |key: &str, value: String| {
        m.insert(key.to_owned(), value);
    };
    put(
        "generator",
        format!("urkin-export {}", env!("CARGO_PKG_VERSION")),
    );
    put("robot", model.name().to_owned());
    put("strategy", input.strategy.to_owned());
    put("joint_names", json_text(model.joint_names())?);
    put("velocity_limits", json_text(&model.limits().max_velocity)?);
    put(
        "acceleration_limits",
        json_text(&input.acceleration_limits)?,
    );
    put("period", json_text(&trajectory.period)?);
    put("duration", json_text(&trajectory.duration())?);
    put("samples", trajectory.samples.len().to_string());
    put("frames", json_text(&TF_FRAMES)?);
    put(
        "units",
        "time s, length m, angle rad, velocity limits rad/s, acceleration limits rad/s^2".into(),
    );
    put("plan_report", json_text(input.report)?);
    Ok(m)
}

pub(crate) fn write_mcap(file: &mut File, input: &ExportInput) -> Result<(), ExportError> {
    let model = input.model;
    let dh = model.dh();
    let options = WriteOptions::new()
        .profile("")
        .library(format!(
            "urkin-export {} ({})",
            env!("CARGO_PKG_VERSION"),
            mcap::LIBRARY_IDENTIFIER
        ))
        // zstd chunks: the JSON messages repeat their keys and frame names every tick, and every
        // MCAP reader (Foxglove, the mcap libraries) decompresses zstd. One thread, so a file's
        // bytes do not depend on the machine's core count.
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0);
    let mut writer = Writer::with_options(BufWriter::new(file), options)?;

    let joint_schema = writer.add_schema(
        JOINT_STATES_SCHEMA_NAME,
        "jsonschema",
        JOINT_STATES_SCHEMA.as_bytes(),
    )?;
    let tf_schema = writer.add_schema(
        FRAME_TRANSFORMS_SCHEMA_NAME,
        "jsonschema",
        FRAME_TRANSFORMS_SCHEMA.as_bytes(),
    )?;
    let no_metadata = BTreeMap::new();
    let joint_channel =
        writer.add_channel(joint_schema, JOINT_STATES_TOPIC, "json", &no_metadata)?;
    let tf_channel = writer.add_channel(tf_schema, TF_TOPIC, "json", &no_metadata)?;

    let names = model.joint_names();
    let mut buffer = Vec::new();
    for (k, s) in input.trajectory.samples.iter().enumerate() {
        let ns = nanos(s.t);
        let timestamp = Time::from_nanos(ns);
        let sequence = u32::try_from(k).unwrap_or(u32::MAX);

        let joints = JointStates {
            timestamp,
            joints: (0..6)
                .map(|j| JointState {
                    name: &names[j],
                    position: s.q[j],
                    velocity: s.qd[j],
                    acceleration: s.qdd[j],
                })
                .collect(),
        };
        buffer.clear();
        serde_json::to_writer(&mut buffer, &joints)?;
        writer.write_to_known_channel(
            &MessageHeader {
                channel_id: joint_channel,
                sequence,
                log_time: ns,
                publish_time: ns,
            },
            &buffer,
        )?;

        // Each DH transform is already relative to the previous frame (T_{i-1}^-1 T_i); using it
        // directly avoids the rounding of inverting the accumulated base-frame products.
        let mut transforms = Vec::with_capacity(TF_FRAMES.len() - 1);
        transforms.push(frame_transform(
            timestamp,
            TF_FRAMES[0],
            TF_FRAMES[1],
            model.base(),
        ));
        // The TF frames are the DH frames, so they turn by the DH angles; a calibrated arm's are
        // its chain's joint frames.
        let dh_angles = model.dh_angles(&s.q);
        let chain_links = model.calibration().map(|c| c.chain().relative_links(&s.q));
        for i in 0..6 {
            let link = match &chain_links {
                Some(links) => links[i],
                None => isometry_of_matrix(&dh_transform(dh, i, dh_angles[i])),
            };
            transforms.push(frame_transform(
                timestamp,
                TF_FRAMES[i + 1],
                TF_FRAMES[i + 2],
                &link,
            ));
        }
        transforms.push(frame_transform(
            timestamp,
            TF_FRAMES[7],
            TF_FRAMES[8],
            model.tool(),
        ));
        buffer.clear();
        serde_json::to_writer(&mut buffer, &FrameTransforms { transforms })?;
        writer.write_to_known_channel(
            &MessageHeader {
                channel_id: tf_channel,
                sequence,
                log_time: ns,
                publish_time: ns,
            },
            &buffer,
        )?;
    }

    writer.write_metadata(&Metadata {
        name: METADATA_NAME.to_owned(),
        metadata: metadata(input)?,
    })?;
    writer.finish()?;
    let buffered = writer.into_inner();
    buffered
        .into_inner()
        .map_err(|e| ExportError::Mcap(mcap::McapError::Io(e.into_error())))?;
    Ok(())
}
