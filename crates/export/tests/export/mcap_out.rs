use std::collections::BTreeMap;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde_json::Value;
use urkin_export::{
    FRAME_TRANSFORMS_SCHEMA, FRAME_TRANSFORMS_SCHEMA_NAME, Format, JOINT_STATES_SCHEMA,
    JOINT_STATES_SCHEMA_NAME, JOINT_STATES_TOPIC, METADATA_NAME, TF_FRAMES, TF_TOPIC,
};

use crate::common;

/// An MCAP file's bytes with the model and trajectory written into it.
type Written = (
    Vec<u8>,
    urkin_kinematics::RobotModel,
    urkin_planner::trajectory::Trajectory,
);

fn written() -> Written {
    written_for(common::model())
}

fn written_for(model: urkin_kinematics::RobotModel) -> Written {
    let trajectory = common::trajectory(&model);
    let (_dir, path) = common::write_in_temp_dir(&model, &trajectory, Format::Mcap, "traj.mcap");
    (std::fs::read(&path).unwrap(), model, trajectory)
}

fn time_ns(v: &Value) -> u64 {
    let sec = v["sec"].as_u64().unwrap();
    let nsec = v["nsec"].as_u64().unwrap();
    assert!(nsec < 1_000_000_000);
    sec * 1_000_000_000 + nsec
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn assert_ulp(got: f64, want: f64) {
    assert!(
        (got - want).abs() <= f64::EPSILON * want.abs(),
        "{got} vs {want}"
    );
}

fn pose_of(transform: &Value) -> Isometry3<f64> {
    let t = &transform["translation"];
    let r = &transform["rotation"];
    Isometry3::from_parts(
        Translation3::new(number(&t["x"]), number(&t["y"]), number(&t["z"])),
        UnitQuaternion::new_normalize(Quaternion::new(
            number(&r["w"]),
            number(&r["x"]),
            number(&r["y"]),
            number(&r["z"]),
        )),
    )
}

#[test]
fn mcap_channels_schemas_and_summary() {
    let (bytes, _, trajectory) = written();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("summary section");
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 2 * common::SAMPLES as u64);
    assert_eq!(stats.channel_count, 2);
    assert_eq!(stats.schema_count, 2);
    assert_eq!(stats.metadata_count, 1);
    // The chunks are zstd-compressed; the repetitive JSON messages shrink to about a sixth (136 of
    // 824 kB here).
    assert!(!summary.chunk_indexes.is_empty());
    let (compressed, uncompressed) = summary.chunk_indexes.iter().fold((0, 0), |(c, u), index| {
        assert_eq!(index.compression, "zstd");
        (c + index.compressed_size, u + index.uncompressed_size)
    });
    assert!(
        5 * compressed < uncompressed,
        "{compressed} of {uncompressed}"
    );
    assert_eq!(stats.message_start_time, 0);
    assert_eq!(
        stats.message_end_time,
        (trajectory.duration() * 1e9).round() as u64
    );

    let mut topics: BTreeMap<String, (String, String, String, Vec<u8>)> = BTreeMap::new();
    for channel in summary.channels.values() {
        let schema = channel.schema.as_ref().expect("channel has a schema");
        topics.insert(
            channel.topic.clone(),
            (
                channel.message_encoding.clone(),
                schema.name.clone(),
                schema.encoding.clone(),
                schema.data.to_vec(),
            ),
        );
        assert_eq!(
            stats.channel_message_counts[&channel.id],
            common::SAMPLES as u64
        );
    }
    let joints = &topics[JOINT_STATES_TOPIC];
    assert_eq!(joints.0, "json");
    assert_eq!(joints.1, JOINT_STATES_SCHEMA_NAME);
    assert_eq!(joints.1, "foxglove.JointStates");
    assert_eq!(joints.2, "jsonschema");
    assert_eq!(joints.3, JOINT_STATES_SCHEMA.as_bytes());
    let tf = &topics[TF_TOPIC];
    assert_eq!(tf.0, "json");
    assert_eq!(tf.1, FRAME_TRANSFORMS_SCHEMA_NAME);
    assert_eq!(tf.1, "foxglove.FrameTransforms");
    assert_eq!(tf.2, "jsonschema");
    assert_eq!(tf.3, FRAME_TRANSFORMS_SCHEMA.as_bytes());
    for schema in [JOINT_STATES_SCHEMA, FRAME_TRANSFORMS_SCHEMA] {
        let parsed: Value = serde_json::from_str(schema).unwrap();
        assert_eq!(parsed["type"], "object");
    }
}

/// The joint states are the samples and the TF chain composes to their TCP poses, also for a
/// Techman arm, whose DH frames turn by its mapped angles.
#[test]
fn mcap_messages_match_the_samples() {
    check_messages(written());
    check_messages(written_for(
        urkin_kinematics::RobotModel::preset("tm12").unwrap(),
    ));
    check_messages(written_for(calibrated_ur10e()));
}

/// A UR10e whose joint origins are off by up to a millimetre and a milliradian, as a factory
/// calibration leaves them: its frames are the chain's, not the DH table's.
fn calibrated_ur10e() -> urkin_kinematics::RobotModel {
    use nalgebra::Vector3;
    let nominal = urkin_kinematics::RobotModel::preset("ur10e").unwrap();
    let exact = urkin_kinematics::JointChain::of_dh(nominal.dh(), nominal.joint_map());
    let origins = std::array::from_fn(|i| {
        let k = i as f64 + 1.0;
        exact.origins()[i]
            * Isometry3::new(
                Vector3::new(3e-4 * k.sin(), -2e-4 * k.cos(), 1e-4 * k),
                Vector3::new(4e-4 * k.cos(), 3e-4 * k.sin(), -2e-4),
            )
    });
    let chain =
        urkin_kinematics::JointChain::new(origins, *exact.flange_offset(), *exact.signs()).unwrap();
    nominal.with_calibration(chain, None).unwrap()
}

fn check_messages((bytes, model, trajectory): Written) {
    let mut joint_k = 0;
    let mut tf_k = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let json: Value = serde_json::from_slice(&message.data).unwrap();
        let topic = message.channel.topic.as_str();
        let k = if topic == JOINT_STATES_TOPIC {
            joint_k
        } else {
            tf_k
        };
        let sample = &trajectory.samples[k];
        let ns = (sample.t * 1e9).round() as u64;
        assert_eq!(message.log_time, ns, "{topic} {k}");
        assert_eq!(message.publish_time, ns, "{topic} {k}");
        assert_eq!(message.sequence as usize, k);
        match topic {
            JOINT_STATES_TOPIC => {
                let obj = json.as_object().unwrap();
                assert_eq!(
                    obj.keys().collect::<Vec<_>>(),
                    ["joints", "timestamp"],
                    "{json}"
                );
                assert_eq!(time_ns(&json["timestamp"]), ns);
                let joints = json["joints"].as_array().unwrap();
                assert_eq!(joints.len(), 6);
                for (j, joint) in joints.iter().enumerate() {
                    assert_eq!(joint["name"], model.joint_names()[j].as_str());
                    // serde_json prints the shortest round-trip form; its default parser may
                    // be one ulp off (exact parsing needs its `float_roundtrip` feature).
                    assert_ulp(number(&joint["position"]), sample.q[j]);
                    assert_ulp(number(&joint["velocity"]), sample.qd[j]);
                    assert_ulp(number(&joint["acceleration"]), sample.qdd[j]);
                }
                joint_k += 1;
            }
            TF_TOPIC => {
                let transforms = json["transforms"].as_array().unwrap();
                assert_eq!(transforms.len(), TF_FRAMES.len() - 1);
                let mut world_to_frame = Isometry3::identity();
                for (i, tr) in transforms.iter().enumerate() {
                    assert_eq!(tr["parent_frame_id"], TF_FRAMES[i]);
                    assert_eq!(tr["child_frame_id"], TF_FRAMES[i + 1]);
                    assert_eq!(time_ns(&tr["timestamp"]), ns);
                    let r = &tr["rotation"];
                    let norm = [&r["x"], &r["y"], &r["z"], &r["w"]]
                        .iter()
                        .map(|v| number(v).powi(2))
                        .sum::<f64>();
                    assert!((norm - 1.0).abs() < 1e-14, "unit quaternion {i}");
                    world_to_frame *= pose_of(tr);
                }
                let dp = (world_to_frame.translation.vector - sample.tcp.translation.vector)
                    .abs()
                    .max();
                let dr = (world_to_frame.rotation.to_rotation_matrix().matrix()
                    - sample.tcp.rotation.to_rotation_matrix().matrix())
                .abs()
                .max();
                assert!(dp < 1e-12, "sample {k}: TCP position off by {dp}");
                assert!(dr < 1e-12, "sample {k}: TCP rotation off by {dr}");
                tf_k += 1;
            }
            other => panic!("unexpected topic {other}"),
        }
    }
    assert_eq!(joint_k, common::SAMPLES);
    assert_eq!(tf_k, common::SAMPLES);
}

#[test]
fn mcap_metadata_holds_limits_and_report() {
    let (bytes, model, trajectory) = written();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.metadata_indexes.len(), 1);
    let index = &summary.metadata_indexes[0];
    assert_eq!(index.name, METADATA_NAME);
    let metadata = mcap::read::metadata(&bytes, index).unwrap();
    assert_eq!(metadata.name, "urkin");
    let m = &metadata.metadata;
    assert_eq!(m["robot"], "ur5e");
    assert_eq!(m["strategy"], "alg2");
    let json = |key: &str| -> Value { serde_json::from_str(&m[key]).unwrap() };
    assert_eq!(json("plan_report"), common::report());
    assert_eq!(json("period"), serde_json::json!(common::PERIOD));
    assert_eq!(json("duration"), serde_json::json!(trajectory.duration()));
    assert_eq!(
        json("velocity_limits"),
        serde_json::json!(model.limits().max_velocity)
    );
    assert_eq!(
        json("acceleration_limits"),
        serde_json::json!(common::ACCEL)
    );
    assert_eq!(json("joint_names"), serde_json::json!(model.joint_names()));
    assert_eq!(json("frames"), serde_json::json!(TF_FRAMES));
    assert_eq!(m["samples"], common::SAMPLES.to_string());
}

#[test]
fn mcap_output_is_deterministic() {
    let (a, _, _) = written();
    let (b, _, _) = written();
    assert_eq!(a, b);
}
