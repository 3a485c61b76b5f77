# A UR5e calibration of the size real arms carry (axis tilts of a few milliradians, offsets
# of a fraction of a millimetre), in the layout Universal Robots' ROS 2 driver writes.
kinematics:
  shoulder:
    x: 0
    y: 0
    z: 0.1624826
    roll: 0
    pitch: 0
    yaw: -3.1e-07
  upper_arm:
    x: 0.000112
    y: 0
    z: 0
    roll: 1.5712315
    pitch: 0
    yaw: 1.2e-06
  forearm:
    x: -0.4251703
    y: 0
    z: 0
    roll: 0.0014443
    pitch: -0.0004261
    yaw: 4.6e-06
  wrist_1:
    x: -0.3926466
    y: -0.000403
    z: 0.1331063
    roll: 0.0030279
    pitch: -0.0011857
    yaw: -2.6e-06
  wrist_2:
    x: -7.1e-06
    y: -0.0996036
    z: -3.2e-07
    roll: 1.5707995
    pitch: 0
    yaw: 1.3e-06
  wrist_3:
    x: 1.37e-05
    y: 0.0995848
    z: 9.52e-05
    roll: 1.5717525
    pitch: 3.141592653589793
    yaw: 3.1415925
  hash: calib_0000000000000000001
