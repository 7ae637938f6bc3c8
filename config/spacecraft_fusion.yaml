# Parameters of the sun_sensor_fusion node: one body-frame sun vector from the
# spacecraft's sun sensors. Keyed /**/ so it loads in any namespace.
#
# The spacecraft of launch/spacecraft.launch.py: six CSS faces in the body axes,
# the quadrant looking along +X, the array along +Y. Each sensor's namespace is
# where its node publishes sun_vector and status; its mounting is the rotation
# of its sensor frame in the body frame (URDF roll, pitch, yaw, deg), as the
# sensor node's own mounting.rpy_deg. Fit a mounting relative to another sensor
# from overlapping samples with calibration.relative_mounting (it writes
# <name>.mounting.rpy_deg and <name>.mounting.sigma_deg here).
/**/sun_sensor_fusion:
  ros__parameters:
    sensors: [css, quadrant, array]
    trigger: [css]              # fuse and publish at each CSS sample
    frame_id: base_link
    time_tolerance_s: 0.02      # without imu: a sample further from the stamp is left out
    gate_probability: 1.0e-4    # false-alarm rate of one sensor's consistency test
    rejoin_samples: 3
    css:
      namespace: /css
      mounting:
        rpy_deg: [0.0, 0.0, 0.0]
    quadrant:
      namespace: /quadrant
      mounting:
        rpy_deg: [0.0, 90.0, 0.0]
    array:
      namespace: /array
      mounting:
        rpy_deg: [-90.0, 0.0, 0.0]
