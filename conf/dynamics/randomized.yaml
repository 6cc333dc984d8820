# Domain randomization and pushes for a policy meant for hardware. Each range is drawn per episode;
# sources (file and line): ../shared/notes/robots-and-randomization.md, Part B.
name: randomized
friction: [0.4, 1.0]        # Playground berkeley_humanoid/randomize.py l. 27-31 (legged_gym [0.5, 1.25])
mass_scale: [0.9, 1.1]      # Playground randomize.py (roadrunner x0.75-1.25; apex x0.5-1.5)
payload: [-1.0, 1.0]        # kg on the base, Playground randomize.py (legged_gym +-1)
com_offset: 0.01            # m per axis, roadrunner dynamics_randomization.json l. 51-77
damping_scale: [0.5, 2.0]   # apex x0.3-5.0, roadrunner x0.5-3.5; T1's ankles x0.5-2.0
gain_scale: [0.9, 1.1]      # Playground t1/randomize.py l. 70-76
encoder_offset: 0.01        # rad, apex cassie.py l. 652-654 (roadrunner 0.05)
latency: [0, 15]            # physics substeps: up to one control step (30 ms at sim=fast), the report's 1-step test; roadrunner 4-7 cycles at 2 kHz
observation_noise: 1.0      # legged_gym's level 1 (legged_robot_config.py l. 166-175)
push_interval: [5.0, 10.0]  # s, Playground joystick.py l. 88-92
push_velocity: [0.1, 2.0]   # m/s added to the pelvis, Playground joystick.py l. 88-92 (up to 2.0); legged_gym 1.0
push_force: null            # N: a held force instead of a kick (apex's test); null: kicks
push_duration: 0.2          # s
push_recovery: 1.0          # s after each push that the commanded path (eq. 9) follows the pelvis, then goes on from
                            # there: a kick moved the robot, and walking back is not asked (what a kick does to the
                            # path happens within about a second, docs/robustness.md); null: the path goes on regardless
ramp: null                  # samples [start, end]: nominal draws until start, the ranges above from end, linear
                            # between (e.g. learn to walk first); null: the full ranges from the first sample
