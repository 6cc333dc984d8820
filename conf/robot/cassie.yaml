# Agility Cassie. mjcf: null loads MuJoCo Menagerie's agility_cassie scene (downloaded and cached
# on first use; MENAGERIE_ROOT points at a local Menagerie checkout instead). Any Cassie MJCF with
# the same joint and actuator names works, e.g. the paper's cassie-mujoco-sim model.
name: cassie
mjcf: null
menagerie_model: agility_cassie
menagerie_entry: scene
base_body: cassie-pelvis
feet: [left-foot, right-foot]
foot_height_at: origin      # h_foot at the foot body's origin, as the authors' code (the humanoids': sole)
foot_height_offset: 0.055   # m, foot origin to mid-foot (authors' code: sqrt(0.01762^2 + 0.05219^2))
foot_height_ramp: null      # origin: no ramp (a humanoid's, from the origin to the sole: docs/robots.md)
# The 5 actuated joints per leg, in action order (Sec. III-A); gains and targets on the output side.
motors: [left-hip-roll, left-hip-yaw, left-hip-pitch, left-knee, left-foot,
         right-hip-roll, right-hip-yaw, right-hip-pitch, right-knee, right-foot]
kp: [100.0, 100.0, 88.0, 96.0, 50.0, 100.0, 100.0, 88.0, 96.0, 50.0]   # N m / rad
kd: [10.0, 10.0, 8.0, 9.6, 5.0, 10.0, 10.0, 8.0, 9.6, 5.0]             # N m s / rad
nominal_targets: [0.0045, 0.0, 0.4973, -1.1997, -1.5968, 0.0045, 0.0, 0.4973, -1.1997, -1.5968]  # rad, added to the action
torque_limits: null         # the motors' ctrlrange in the MJCF
action_limit: 1.0           # rad, |action| bound
# The 7 observed joints per leg, in observation order (Sec. III-A).
observed_joints: [left-hip-roll, left-hip-yaw, left-hip-pitch, left-knee, left-shin, left-tarsus, left-foot,
                  right-hip-roll, right-hip-yaw, right-hip-pitch, right-knee, right-shin, right-tarsus, right-foot]
spring_joints: [left-shin, right-shin]    # r_R (eq. 7)
hip_pitch_joints: [left-hip-pitch, right-hip-pitch]
# Standing pose at reset (MuJoCo Menagerie's "home" keyframe, written out so that cassie-mujoco-sim,
# which has none, starts from it too). The base layout fits both a free joint and cassie-mujoco-sim's
# three slides plus a ball; the achilles rods are ball joints (quaternions).
home_base: [0.0, 0.0, 1.0059301, 1.0, 0.0, 0.0, 0.0]
home_joints:
  left-hip-roll: [0.00449956]
  left-hip-yaw: [0.0]
  left-hip-pitch: [0.497301]
  left-achilles-rod: [0.97861, -0.0164104, 0.0177766, -0.204298]
  left-knee: [-1.1997]
  left-shin: [0.0]
  left-tarsus: [1.42671]
  left-heel-spring: [-2.25907e-06]
  left-foot-crank: [-1.52439]
  left-plantar-rod: [1.50645]
  left-foot: [-1.59681]
  right-hip-roll: [-0.00449956]
  right-hip-yaw: [0.0]
  right-hip-pitch: [0.497301]
  right-achilles-rod: [0.97874, 0.0038687, -0.0151572, -0.204509]
  right-knee: [-1.1997]
  right-shin: [0.0]
  right-tarsus: [1.42671]
  right-heel-spring: [0.0]
  right-foot-crank: [-1.52439]
  right-plantar-rod: [1.50645]
  right-foot: [-1.59681]
min_base_height: 0.6        # m, termination (eq. 8)
max_base_height: 1.2        # m, termination (eq. 8)
nominal_base_height: 1.03   # m, z of the commanded path (authors' code)
leg_scale: 1.0              # hip-pitch height 0.916 m: the paper's styles and commands as they are
