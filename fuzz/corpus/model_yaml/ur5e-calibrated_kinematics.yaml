# A synthetic factory calibration of a UR5e in the layout `ur_calibration` writes (ROS driver:
# ros2 launch ur_calibration calibration_correction.launch.py robot_ip:=<ip> target_filename:=<file>.yaml).
# Its numbers are made up, of the size real calibrations have: millimetre offsets, milliradian
# tilts, and one rotation written as its equivalent near (pi, pi, pi). urkin loads it as a
# calibrated model; `urkin calibration experiments/models/ur5e-calibrated_kinematics.yaml` shows
# how far it is from the nominal UR5e.
kinematics:
  shoulder:
    x: 0
    y: 0
    z: 0.162721
    roll: 0
    pitch: 0
    yaw: 1.2e-05
  upper_arm:
    x: 0.000113
    y: 0
    z: 0
    roll: 1.570466
    pitch: 0
    yaw: 4.4e-05
  forearm:
    x: -0.425392
    y: 0
    z: 0
    roll: 0.000912
    pitch: 0.000367
    yaw: 5.1e-05
  wrist_1:
    x: -0.391833
    y: -0.000642
    z: 0.133620
    roll: 3.141120
    pitch: 3.141349
    yaw: 3.141589
  wrist_2:
    x: 3.6e-05
    y: -0.099623
    z: 0.000121
    roll: 1.570110
    pitch: 0
    yaw: -8.3e-05
  wrist_3:
    x: 0
    y: 0.099707
    z: 9.4e-05
    roll: 1.571421
    pitch: 3.141592653589793
    yaw: 3.141578
  hash: calib_5093416402618331042
