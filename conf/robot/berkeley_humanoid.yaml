# Berkeley Humanoid (legs only, 12 joints, 16 kg), MuJoCo Menagerie's berkeley_humanoid scene. Gains:
# MuJoCo Playground's (berkeley_humanoid_mjx_feetonly.xml: kp 35, ankle roll 1; joint damping 1.5 and
# 0.1 as kd here), since Menagerie's own kp (knee and ankle 1) cannot hold it up
# (../shared/notes/robots-and-randomization.md, A1b). Names: L{L,R}_ + hip rotation HR, hip
# ab/adduction HAA, hip flexion HFE, knee KFE, ankle flexion FFE, ankle ab/adduction FAA.
name: berkeley_humanoid
mjcf: null
menagerie_model: berkeley_humanoid
menagerie_entry: scene
base_body: torso
feet: [ll_faa, lr_faa]
foot_height_at: sole           # h_foot: the lowest point of the foot's sole box (docs/robots.md, "Where the foot height is measured")
foot_height_offset: 0.0
foot_height_ramp: null         # [start, end] samples: training imitates from the origin to the sole (docs/robots.md)
motors: [LL_HR, LL_HAA, LL_HFE, LL_KFE, LL_FFE, LL_FAA, LR_HR, LR_HAA, LR_HFE, LR_KFE, LR_FFE, LR_FAA]
kp: [35.0, 35.0, 35.0, 35.0, 35.0, 1.0, 35.0, 35.0, 35.0, 35.0, 35.0, 1.0]   # N m / rad
kd: [1.5, 1.5, 1.5, 1.5, 1.5, 0.1, 1.5, 1.5, 1.5, 1.5, 1.5, 0.1]             # N m s / rad
# The `home` keyframe's joint angles: PD target = this + action.
nominal_targets: [-0.071, 0.103, -0.463, 0.983, -0.35, 0.126, 0.071, -0.103, -0.463, 0.983, -0.35, -0.126]
torque_limits: null         # the joints' actuatorfrcrange: 20, 20, 30, 30, 20, 5 N m
action_limit: 0.5           # rad, Playground's action scale
observed_joints: [LL_HR, LL_HAA, LL_HFE, LL_KFE, LL_FFE, LL_FAA, LR_HR, LR_HAA, LR_HFE, LR_KFE, LR_FFE, LR_FAA]
spring_joints: []           # none: r_R (eq. 7) is its constant 0.1
hip_pitch_joints: [LL_HFE, LR_HFE]
home_base: [0.0, 0.0, 0.515, 1.0, 0.0, 0.0, 0.0]
home_joints:
  LL_HR: [-0.071]
  LL_HAA: [0.103]
  LL_HFE: [-0.463]
  LL_KFE: [0.983]
  LL_FFE: [-0.35]
  LL_FAA: [0.126]
  LR_HR: [0.071]
  LR_HAA: [-0.103]
  LR_HFE: [-0.463]
  LR_KFE: [0.983]
  LR_FFE: [-0.35]
  LR_FAA: [-0.126]
# Cassie's heights (0.6, 1.2 and 1.03 m around its 1.006 m standing base) in proportion to 0.515 m.
min_base_height: 0.31
max_base_height: 0.61
nominal_base_height: 0.527
leg_scale: 0.4477           # hip-pitch height 0.410 m (at `home`) over Cassie's 0.916 m
