# A YuMi-like pair of 7-DOF arms over a table, both in the IR's table frame (x along the
# straight rope, y away from the robot, z up; metres).
# From ABB's public product specification of the IRB 14000 (YuMi): the joint order
# 1, 2, 7, 3, 4, 5, 6; the working ranges (axis 1 +-168.5, 2 -143.5..+43.5, 7 +-168.5,
# 3 -123.5..+80, 4 +-290, 5 -88..+138, 6 +-229 deg); the maximum joint speeds (180 deg/s for
# axes 1, 2, 7, 3; 400 deg/s for 4, 5, 6); the reach (559 mm, taken here as shoulder to
# wrist centre). Not ABB's: the link geometry below (an S-R-S chain of our own with that
# reach), the joint accelerations and jerks, the gripper, the mounting, and the rope-handling
# tool limits (ABB gives 1.5 m/s and 11 m/s^2 as the TCP maxima; we stay well below).
name: yumi-like-dual-arm
backend: dual-arm
description: two 7-DOF arms (YuMi-like joint ranges and speeds), parallel grippers pointing down
kinematics:
  # one arm's chain, shared by both: origin of each joint in the previous joint's frame
  # at zero (m), rotation axis in the joint's own frame. At zero the arm points along +y.
  chain:
    - {joint: j1, xyz: [0, 0, 0], axis: [0, 0, 1]}        # arm rotation (vertical)
    - {joint: j2, xyz: [0, 0, 0], axis: [1, 0, 0]}        # arm bend (negative: down)
    - {joint: j7, xyz: [0, 0.10, 0], axis: [0, 1, 0]}     # upper-arm rotation
    - {joint: j3, xyz: [0, 0.18, 0], axis: [1, 0, 0]}     # elbow bend
    - {joint: j4, xyz: [0, 0.10, 0], axis: [0, 1, 0]}     # forearm (wrist) rotation
    - {joint: j5, xyz: [0, 0.18, 0], axis: [-1, 0, 0]}    # wrist bend (positive: down)
    - {joint: j6, xyz: [0, 0.04, 0], axis: [0, 1, 0]}     # flange rotation
  tool: {xyz: [0, 0.13, 0], rpy: [-90, 0, 0]}             # jaw tips; tool z out of the jaws
  # the IK's redundancy resolution pulls towards home, joint by joint with these weights: the
  # wrist bend most, so the arm keeps its wrist bent, away from the j4 = j6 singularity
  posture_weights: [1, 1, 1, 1, 1, 6, 1]
  arms:
    left:
      base: {xyz: [-0.20, -0.25, 0.50], rpy: [0, 0, 0]}   # the shoulder (J1 axis) in the table frame
      home: [66, 3, -37, -100, 99, 37, -38]                # deg, chain order; elbow out, wrist bent
    right:
      base: {xyz: [0.20, -0.25, 0.50], rpy: [0, 0, 0]}
      home: [-66, 3, 37, -100, -99, 37, 38]
  # capsules wrapping each arm: from a joint's origin (or base / tool) to the next, radius (m)
  capsules:
    - {from: j2, to: j3, radius: 0.045}
    - {from: j3, to: j5, radius: 0.040}
    - {from: j5, to: tool, radius: 0.030}
  clearance: 0.010        # the arms' capsules never come closer than this (m)
  travel_height: 0.12     # tool height for free moves between grasps (m above the table)
  # where the robot stands: auto moves both shoulders together on the table (IR frame) so the
  # work's centre (the box round every grip and carried path) lies at work_centre from the point
  # between them, in the middle of both arms' reach; [dx, dy] (m) moves them by that instead,
  # [0, 0] keeps them where arms.*.base puts them. The program records the offset used.
  placement: auto
  work_centre: [0.0, 0.25]   # m: x across, y away from the robot
joints:
  - {name: left_j1, type: revolute, unit: deg, position: [-168.5, 168.5], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: left_j2, type: revolute, unit: deg, position: [-143.5, 43.5], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: left_j7, type: revolute, unit: deg, position: [-168.5, 168.5], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: left_j3, type: revolute, unit: deg, position: [-123.5, 80], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: left_j4, type: revolute, unit: deg, position: [-290, 290], velocity: 400, acceleration: 1600, jerk: 16000}
  - {name: left_j5, type: revolute, unit: deg, position: [-88, 138], velocity: 400, acceleration: 1600, jerk: 16000}
  - {name: left_j6, type: revolute, unit: deg, position: [-229, 229], velocity: 400, acceleration: 1600, jerk: 16000}
  - {name: right_j1, type: revolute, unit: deg, position: [-168.5, 168.5], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: right_j2, type: revolute, unit: deg, position: [-143.5, 43.5], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: right_j7, type: revolute, unit: deg, position: [-168.5, 168.5], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: right_j3, type: revolute, unit: deg, position: [-123.5, 80], velocity: 180, acceleration: 720, jerk: 7200}
  - {name: right_j4, type: revolute, unit: deg, position: [-290, 290], velocity: 400, acceleration: 1600, jerk: 16000}
  - {name: right_j5, type: revolute, unit: deg, position: [-88, 138], velocity: 400, acceleration: 1600, jerk: 16000}
  - {name: right_j6, type: revolute, unit: deg, position: [-229, 229], velocity: 400, acceleration: 1600, jerk: 16000}
cartesian:              # of each jaw tip along its path (rope handling)
  velocity: 0.5         # m/s
  acceleration: 2.5     # m/s^2
  jerk: 25.0            # m/s^3
gripper: {name: gripper, close_time: 0.2, open_time: 0.15}
table: {z: 0.0, clearance: 0.002}
sample_period: 0.01
