# Booster T1 (31.6 kg; 6 joints per leg, plus a waist, a head of 2 and arms of 4 joints each that are
# held at the standing pose), MuJoCo Menagerie's booster_t1 scene. Gains: MuJoCo Playground's (T1
# joystick: kp 30 hips and knees, 10 ankles, joint damping 3 as kd here; the held joints at the waist's
# 50 and 3, the arms' and head's 20 and 2 rounded up to one value), its action scale 1.0, since
# Menagerie's own (kp 75, kv 5 everywhere) is not what a walking T1 policy was trained with
# (../shared/notes/robots-and-randomization.md, A1b and A2). Torque limits: the joints' actuatorfrcrange
# (hip pitch 45, roll and yaw 30, knee 60, ankle pitch 20, roll 15 N m).
name: booster_t1
mjcf: null
menagerie_model: booster_t1
menagerie_entry: scene
base_body: Trunk
feet: [left_foot_link, right_foot_link]
foot_height_at: sole           # h_foot: the lowest point of the foot's colliding geoms (docs/robots.md, "Where the foot height is measured")
foot_height_offset: 0.0
foot_height_ramp: null         # [start, end] samples: training imitates from the origin to the sole (docs/robots.md)
motors: [Left_Hip_Pitch, Left_Hip_Roll, Left_Hip_Yaw, Left_Knee_Pitch, Left_Ankle_Pitch, Left_Ankle_Roll,
         Right_Hip_Pitch, Right_Hip_Roll, Right_Hip_Yaw, Right_Knee_Pitch, Right_Ankle_Pitch, Right_Ankle_Roll]
kp: [30.0, 30.0, 30.0, 30.0, 10.0, 10.0, 30.0, 30.0, 30.0, 30.0, 10.0, 10.0]   # N m / rad
kd: [3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0]               # N m s / rad
# The `home` keyframe's joint angles: PD target = this + action.
nominal_targets: [-0.2, 0.0, 0.0, 0.4, -0.2, 0.0, -0.2, 0.0, 0.0, 0.4, -0.2, 0.0]
torque_limits: null         # the joints' actuatorfrcrange
action_limit: 1.0           # rad, Playground's action scale
held_kp: 50.0               # waist, head and arms
held_kd: 3.0
observed_joints: [Left_Hip_Pitch, Left_Hip_Roll, Left_Hip_Yaw, Left_Knee_Pitch, Left_Ankle_Pitch, Left_Ankle_Roll,
                  Right_Hip_Pitch, Right_Hip_Roll, Right_Hip_Yaw, Right_Knee_Pitch, Right_Ankle_Pitch, Right_Ankle_Roll]
spring_joints: []           # none: r_R (eq. 7) is its constant 0.1
hip_pitch_joints: [Left_Hip_Pitch, Right_Hip_Pitch]
home_base: [0.0, 0.0, 0.665, 1.0, 0.0, 0.0, 0.0]
home_joints:                # the `home` keyframe (the arms down at the sides)
  Left_Shoulder_Roll: [-1.4]
  Left_Elbow_Yaw: [-0.4]
  Right_Shoulder_Roll: [1.4]
  Right_Elbow_Yaw: [0.4]
  Left_Hip_Pitch: [-0.2]
  Left_Knee_Pitch: [0.4]
  Left_Ankle_Pitch: [-0.2]
  Right_Hip_Pitch: [-0.2]
  Right_Knee_Pitch: [0.4]
  Right_Ankle_Pitch: [-0.2]
# Cassie's heights (0.6, 1.2 and 1.03 m around its 1.006 m standing base) in proportion to 0.665 m.
min_base_height: 0.40
max_base_height: 0.79
nominal_base_height: 0.681
leg_scale: 0.600            # hip-pitch height 0.5495 m (at `home`) over Cassie's 0.916 m
