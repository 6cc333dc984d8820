# Agility Cassie. mjcf: null loads MuJoCo Menagerie's agility_cassie scene (downloaded and cached
# on first use; MENAGERIE_ROOT points at a local Menagerie checkout instead). Any Cassie MJCF with
# the same joint and actuator names works, e.g. the paper's cassie-mujoco-sim model.
name: cassie
mjcf: null
menagerie_model: agility_cassie
menagerie_entry: scene
foot_height_offset: 0.055   # m, foot origin to mid-foot (authors' code: sqrt(0.01762^2 + 0.05219^2))
# Per leg: hip roll, hip yaw, hip pitch, knee, foot (output side, joint space).
kp: [100.0, 100.0, 88.0, 96.0, 50.0]     # N m / rad
kd: [10.0, 10.0, 8.0, 9.6, 5.0]          # N m s / rad
nominal_targets: [0.0045, 0.0, 0.4973, -1.1997, -1.5968]   # rad, added to the action
action_limit: 1.0                                          # rad, |action| bound
