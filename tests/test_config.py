"""Composition, overrides and validation: every bad input is one line naming the key and what is allowed."""

import pytest

from gaitlab.config import compose, from_container, group_options, load, save, to_container
from gaitlab.errors import ConfigError
from gaitlab.schema import GROUPS


def test_the_defaults_are_the_papers_task_with_gaitlabs_recipe():
    cfg = compose([])
    assert (cfg.style.clearance, cfg.style.double_support_ratio, cfg.style.period) == (0.12, 0.2, 0.84)
    assert (cfg.command.vx, cfg.command.vy) == (0.6, 0.0)
    assert (cfg.ablation.imitation_weight, cfg.ablation.performance_weight) == (0.5, 0.5)
    assert cfg.ablation.normalize_imitation
    assert (cfg.ppo.name, cfg.sim.name) == ("stable", "fast")
    assert (cfg.ppo.n_steps, cfg.ppo.batch_size, cfg.ppo.n_epochs, cfg.train.n_envs) == (256, 1024, 5, 16)
    assert cfg.ppo.normalize_observations and cfg.ppo.target_kl == 0.03
    # The std's ceiling and the learning rate halve together every 1 M samples; the std starts at 1.
    assert (cfg.ppo.std_half_life, cfg.ppo.learning_rate_half_life, cfg.ppo.std_floor) == (1_000_000, 1_000_000, 0.1)
    assert cfg.ppo.desired_kl is None and cfg.ppo.policy_kwargs.log_std_init == 0
    assert cfg.train.total_timesteps == 5_000_000 and cfg.train.eval_every > 0


def test_ppo_paper_sim_paper_is_the_papers_algorithm(tmp_path):
    cfg = compose(["ppo=paper", "sim=paper"])
    assert (cfg.ppo.n_steps, cfg.ppo.batch_size, cfg.ppo.n_epochs, cfg.train.n_envs) == (256, 128, 10, 16)
    assert (cfg.ppo.learning_rate, cfg.ppo.clip_range, cfg.ppo.ent_coef) == (3e-4, 0.2, 0.0)
    assert cfg.ppo.target_kl is None and cfg.ppo.desired_kl is None and not cfg.ppo.normalize_observations
    assert cfg.ppo.std_half_life is None and cfg.ppo.std_floor is None and cfg.ppo.learning_rate_half_life is None
    assert list(cfg.ppo.policy_kwargs.net_arch.pi) == [512, 512] == list(cfg.ppo.policy_kwargs.net_arch.vf)
    assert cfg.ppo.policy_kwargs.log_std_init == 0.0
    assert (cfg.sim.timestep, cfg.sim.substeps) == (0.0005, 60)


def test_every_group_option_composes():
    for group in GROUPS:
        for option in group_options(group):
            cfg = compose([f"{group}={option}"])
            assert getattr(cfg, group).name == option


def test_a_group_option_on_a_saved_config_is_the_option_as_composed(tmp_path):
    """What a branch (resume=CHECKPOINT GROUP=OPTION) and an evaluation with a group option apply,
    also for an option built on another with a defaults list (ppo=conditioned on stable). (Not robot:
    a run's robot is not changed by an override.)"""
    save(compose([]), tmp_path / "config.yaml")
    for group in set(GROUPS) - {"robot"}:
        for option in group_options(group):
            loaded = load(tmp_path / "config.yaml", [f"{group}={option}"], allow_groups=True)
            assert getattr(loaded, group) == getattr(compose([f"{group}={option}"]), group), (group, option)


@pytest.mark.parametrize("group, option, expected", [
    ("style", "clearance_0.20", {"clearance": 0.20, "double_support_ratio": 0.2, "period": 0.84}),
    ("style", "double_support_0.3", {"clearance": 0.12, "double_support_ratio": 0.3, "period": 0.84}),
    ("style", "period_0.72", {"clearance": 0.12, "double_support_ratio": 0.2, "period": 0.72}),
    ("command", "lateral", {"vx": 0.0, "vy": 0.3}),
    ("command", "diagonal_back", {"vx": -0.4, "vy": -0.2}),
    ("ablation", "no_imitation", {"imitation_weight": 0.0, "performance_weight": 1.0}),
    ("ablation", "unnormalized", {"normalize_imitation": False}),
])
def test_group_options_hold_the_papers_values(group, option, expected):
    section = getattr(compose([f"{group}={option}"]), group)
    for key, value in expected.items():
        assert getattr(section, key) == value


def test_fields_are_overridable_and_typed():
    cfg = compose(["style.clearance=0.16", "command.vx=0.3", "train.seed=4", "task.truncate_target=true"])
    assert cfg.style.clearance == 0.16 and cfg.command.vx == 0.3 and cfg.train.seed == 4
    assert cfg.task.truncate_target is True


@pytest.mark.parametrize("override, fragment", [
    ("style=fancy", "style=fancy: unknown option; style has: clearance_0.12"),
    ("styel=paper", "styel=paper: unknown key; the config has: style, command"),
    ("style.clerance=0.1", "style.clerance=0.1: unknown key; style has: name, clearance"),
    ("style.clearance=-0.1", "style.clearance=-0.1: must be > 0"),
    ("style.double_support_ratio=1.0", "style.double_support_ratio=1.0: must be in [0, 1)"),
    ("style.clearance=5.0", "style.clearance=5.0: must be below the robot's hip (0.916 m: robot.leg_scale x Cassie's"),
    ("robot.leg_scale=-1", "robot.leg_scale=-1: must be a number > 0 (the robot's hip-pitch height over Cassie's)"),
    ("robot.leg_scale=abc", "robot.leg_scale=abc: must be a number > 0"),
    ("robot.action_limit=-1", "robot.action_limit=-1.0: must be > 0 (rad"),
    ("robot.kp=[1,1,1,1,-1,1,1,1,1,1]", "robot.kp=[1.0, 1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0]: must be >= 0"),
    ("robot.nominal_base_height=0.05", "robot.nominal_base_height=0.05: must be between robot.min_base_height"),
    ("ppo.learning_rate=0", "ppo.learning_rate=0.0: must be > 0"),
    ("style.name=clearance_0.20", "style.name=clearance_0.20: the name of the option style=clearance_0.20, whose "
                                  "clearance is 0.2, not 0.12; give this style a name of its own"),
    ("train.total_timesteps=5e6", "train.total_timesteps=5000000.0: must be an integer (write 5000000)"),
    ("train.seed=abc", "train.seed=abc: must be an integer"),
    ("train.seed=-2.0", "train.seed=-2.0: must be an integer (write -2)"),
    ("train.tensorboard=maybe", "train.tensorboard=maybe: must be true or false"),
    ("style.name=range", "style.name=range: the name of the option style=range, whose clearance is [0.08, 0.22]"),
    ("style.period=0", "style.period=0.0: must be > 0"),
    ("style.period=0.05", "at least two control steps"),
    ("command.vx=nan", "command.vx=nan: must be a finite number"),
    ("command.vx=fast", "command.vx"),
    ("command.vx=100", "command.vx=100.0: must be within +-4 m/s (Cassie's top speed"),
    ("command.vy=[-5,0.3]", "command.vy=[-5.0, 0.3]: must be within +-4 m/s"),
    ("ppo.gamma=2", "ppo.gamma=2.0: must be in (0, 1]"),
    ("ppo.gae_lambda=-0.5", "ppo.gae_lambda=-0.5: must be in [0, 1]"),
    ("task.stepping_pose=-0.1", "task.stepping_pose=-0.1: must be in [0, 0.4] rad"),
    ("task.max_velocity_scale=0", "task.max_velocity_scale=0.0: must be a positive speed"),
    ("train.total_timesteps=0", "train.total_timesteps=0: must be a positive integer"),
    ("train.n_envs=-2", "train.n_envs=-2"),
    ("train.n_envs=0", "train.n_envs=0: must be a positive integer"),  # before any rule that divides by it
    ("ppo.n_steps=0", "ppo.n_steps=0: must be a positive integer"),
    ("train.seed=-1", "train.seed=-1: must be an integer in [0, 2**32 - 1]"),
    ("train.seed=4294967296", "train.seed=4294967296: must be an integer in [0, 2**32 - 1]"),
    ("run.name=a/b", "run.name=a/b: must be a folder name inside run.root"),
    ("run.name=..", "run.name=..: must be a folder name inside run.root"),
    ("robot.mjcf=/no/such/cassie.xml", "robot.mjcf=/no/such/cassie.xml: must be an existing MJCF file"),
    ("sim.timestep=0.0007", "sim.control_period=0.03: must be a whole number"),
    ("nonsense", "overrides look like key=value"),
    ("ablation=normalization", "ablation=normalization: unknown option; ablation has: no_imitation, none, unnormalized "
                               "(ablation=normalization is a study: gaitlab sweep ablation=normalization)"),
    ("dynamics.friction=0.5", "dynamics.friction: must be a list, written [a, b, ...]"),
    ("robot.foot_height_at=null", "robot.foot_height_at=null: must be given (this key has no null)"),
])
def test_bad_input_is_one_line_naming_the_key(override, fragment):
    with pytest.raises(ConfigError) as error:
        compose([override])
    message = str(error.value)
    assert fragment in message
    assert "\n" not in message


def test_a_robot_is_asked_for_speeds_at_its_scale():
    with pytest.raises(ConfigError, match=r"command.vx=3.0: must be within \+-2.68 m/s"):
        compose(["robot=berkeley_humanoid", "command.vx=3"])  # 4 m/s x sqrt(0.4477)


def test_a_minibatch_larger_than_a_rollout_is_refused_before_training():
    from gaitlab.train import check_can_train

    with pytest.raises(ConfigError, match=r"ppo.batch_size=100000: must be at most one rollout .* = 4096 samples"):
        check_can_train(compose(["ppo.batch_size=100000"]))


def test_saved_config_loads_back_identically(cfg, tmp_path):
    save(cfg, tmp_path / "config.yaml")
    assert load(tmp_path / "config.yaml") == cfg
    assert load(tmp_path / "config.yaml", ["train.total_timesteps=5"]).train.total_timesteps == 5


def test_loading_a_corrupt_config_is_one_line(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("style: [unclosed\n")
    with pytest.raises(ConfigError, match="config.yaml: not a readable gaitlab config"):
        load(path)
    save(compose([]), path)
    path.write_text(path.read_text().replace("  name: paper\n", "", 1))  # torn: a key missing
    with pytest.raises(ConfigError, match=r"config.yaml: incomplete: no value for style.name \(a file cut short\?\)$"):
        load(path)
    path.write_text(path.read_text()[:300])  # cut short: every key after it missing, the first three named
    with pytest.raises(ConfigError, match=r"config.yaml: incomplete: no value for [a-z_.]+, [a-z_.]+, [a-z_.]+ and \d+ more"):
        load(path)
    path.write_text("")  # emptied
    with pytest.raises(ConfigError, match="config.yaml: empty; not a gaitlab config"):
        load(path)
    save(compose([]), path)
    with pytest.raises(ConfigError, match=r"^style.period=0.0: must be > 0"):  # an override's fault is the override's
        load(path, ["style.period=0"])


def test_setting_one_way_of_setting_the_rate_replaces_the_other():
    kl = compose(["ppo.desired_kl=0.01"])  # the recipe halves the rate; the KL rule takes over
    assert kl.ppo.desired_kl == 0.01 and kl.ppo.learning_rate_half_life is None
    saved = to_container(compose([]))
    branched = from_container(saved, ["ppo.desired_kl=0.01"])  # as a branch from a recipe run
    assert branched.ppo.learning_rate_half_life is None
    with pytest.raises(ConfigError, match="^ppo.learning_rate_half_life=1000 and ppo.desired_kl=0.01 both set the "
                                          "learning rate; set one of them to null$"):
        compose(["ppo.desired_kl=0.01", "ppo.learning_rate_half_life=1000"])
