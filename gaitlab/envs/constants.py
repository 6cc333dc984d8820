"""Names in a Cassie MJCF (shared by MuJoCo Menagerie's agility_cassie and cassie-mujoco-sim)."""

PELVIS_BODY = "cassie-pelvis"
FOOT_BODIES = ("left-foot", "right-foot")
SIDES = ("left", "right")

# The 7 observed joints per leg, in observation order (Sec. III-A).
LEG_JOINTS = ("hip-roll", "hip-yaw", "hip-pitch", "knee", "shin", "tarsus", "foot")
OBSERVED_JOINTS = tuple(f"{side}-{joint}" for side in SIDES for joint in LEG_JOINTS)
SHIN_JOINTS = ("left-shin", "right-shin")

# The 5 actuated joints per leg, in action order.
LEG_MOTORS = ("hip-roll", "hip-yaw", "hip-pitch", "knee", "foot")
MOTORS = tuple(f"{side}-{motor}" for side in SIDES for motor in LEG_MOTORS)

# Standing pose at reset: root [x, y, z, qw, qx, qy, qz], then joint positions by name (MuJoCo
# Menagerie's "home" keyframe). Ball joints (the achilles rods) take quaternions. The root layout
# fits both a free joint and cassie-mujoco-sim's three slides plus a ball.
HOME_ROOT = (0.0, 0.0, 1.0059301, 1.0, 0.0, 0.0, 0.0)
HOME_JOINTS = {
    "left-hip-roll": (0.00449956,),
    "left-hip-yaw": (0.0,),
    "left-hip-pitch": (0.497301,),
    "left-achilles-rod": (0.97861, -0.0164104, 0.0177766, -0.204298),
    "left-knee": (-1.1997,),
    "left-shin": (0.0,),
    "left-tarsus": (1.42671,),
    "left-heel-spring": (-2.25907e-06,),
    "left-foot-crank": (-1.52439,),
    "left-plantar-rod": (1.50645,),
    "left-foot": (-1.59681,),
    "right-hip-roll": (-0.00449956,),
    "right-hip-yaw": (0.0,),
    "right-hip-pitch": (0.497301,),
    "right-achilles-rod": (0.97874, 0.0038687, -0.0151572, -0.204509),
    "right-knee": (-1.1997,),
    "right-shin": (0.0,),
    "right-tarsus": (1.42671,),
    "right-heel-spring": (0.0,),
    "right-foot-crank": (-1.52439,),
    "right-plantar-rod": (1.50645,),
    "right-foot": (-1.59681,),
}
