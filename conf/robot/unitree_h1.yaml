# Unitree H1 (51 kg; 5 joints per leg like Cassie, plus a torso joint and 8 arm joints that are held at
# the standing pose), MuJoCo Menagerie's unitree_h1 scene, whose actuators are torque motors (hips
# 200, knees 300, ankles 40 N m). Gains: Playground's (h1 joystick: kp 800 legs, 400 torso and arms, kd
# from its damping ratio, 18-46; ../shared/notes/robots-and-randomization.md, A1b and A2).
name: unitree_h1
mjcf: null
menagerie_model: unitree_h1
menagerie_entry: scene
base_body: pelvis
feet: [left_ankle_link, right_ankle_link]
foot_height_at: sole           # h_foot: the lowest point of the foot's colliding geoms (docs/robots.md, "Where the foot height is measured")
foot_height_offset: 0.0
foot_height_ramp: null         # [start, end] samples: training imitates from the origin to the sole (docs/robots.md)
motors: [left_hip_yaw, left_hip_roll, left_hip_pitch, left_knee, left_ankle,
         right_hip_yaw, right_hip_roll, right_hip_pitch, right_knee, right_ankle]
kp: [800.0, 800.0, 800.0, 800.0, 800.0, 800.0, 800.0, 800.0, 800.0, 800.0]
kd: [20.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0]
nominal_targets: [0.0, 0.0, -0.4, 0.8, -0.4, 0.0, 0.0, -0.4, 0.8, -0.4]   # the `home` keyframe
torque_limits: null         # the motors' ctrlrange
action_limit: 0.5           # rad, Playground's action scale
held_kp: 400.0              # torso and arms
held_kd: 20.0
observed_joints: [left_hip_yaw, left_hip_roll, left_hip_pitch, left_knee, left_ankle,
                  right_hip_yaw, right_hip_roll, right_hip_pitch, right_knee, right_ankle]
spring_joints: []
hip_pitch_joints: [left_hip_pitch, right_hip_pitch]
home_base: [0.0, 0.0, 0.98, 1.0, 0.0, 0.0, 0.0]
home_joints:
  left_hip_pitch: [-0.4]
  left_knee: [0.8]
  left_ankle: [-0.4]
  right_hip_pitch: [-0.4]
  right_knee: [0.8]
  right_ankle: [-0.4]
# Cassie's heights (0.6, 1.2 and 1.03 m around its 1.006 m standing base) in proportion to 0.98 m.
min_base_height: 0.58
max_base_height: 1.17
nominal_base_height: 1.0
leg_scale: 0.880            # hip-pitch height 0.806 m (at `home`) over Cassie's 0.916 m
