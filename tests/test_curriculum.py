"""The style curriculum: training episodes move from the paper's style to the asked one."""

import math

import numpy as np
import pytest

from gaitlab import curriculum, reference
from gaitlab.config import compose, style_option
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.errors import ConfigError
from gaitlab.train import train
from tests.helpers import TINY

PAPER = style_option("paper")


@pytest.mark.parametrize("samples, expected", [(0, 0.0), (1000, 0.0), (1500, 0.5), (2000, 1.0), (9000, 1.0)])
def test_the_curriculum_holds_then_moves_linearly_then_holds(samples, expected):
    assert curriculum.fraction(samples, 1000, 2000) == expected


def test_each_fixed_style_key_moves_from_the_paper_style_to_the_asked_one():
    asked = compose(["style.clearance=0.22", "style.double_support_ratio=0.35", "style.period=0.96"]).style
    halfway = curriculum.style_at(1500, PAPER, asked, 1000, 2000)
    assert halfway.clearance == pytest.approx((0.12 + 0.22) / 2)
    assert halfway.double_support_ratio == pytest.approx((0.2 + 0.35) / 2)
    assert halfway.period == pytest.approx((0.84 + 0.96) / 2)
    assert curriculum.style_at(2000, PAPER, asked, 1000, 2000) == asked
    assert curriculum.style_at(0, PAPER, PAPER, 1000, 2000) == PAPER  # the paper's style: nothing moves


def test_a_ranged_key_is_left_to_its_draws():
    asked = compose(["style=range"]).style
    assert curriculum.style_at(1500, PAPER, asked, 1000, 2000) == asked


def test_following_a_style_switches_the_reference_at_once_without_a_jump_in_phase(cfg, model):
    env = SineGaitEnv(compose(["sim=paper", "style=clearance_0.20"]), model=model)
    env.reset(seed=0)
    for _ in range(7):
        env.step(np.zeros(10))
    phase = env.phase
    env.follow_style(curriculum.style_at(1500, PAPER, env.config.style, 1000, 2000))
    assert env.style.clearance == pytest.approx(0.16) and env.phase == pytest.approx(phase)
    _, _, _, _, info = env.step(np.zeros(10))
    assert np.allclose(info["h_ref"], reference.foot_height_targets(env.phase, env.style))
    env.reset(seed=1)  # later episodes draw from the followed style, not the config's
    assert env.style.clearance == pytest.approx(0.16)


def test_training_moves_the_envs_style_each_rollout_and_evaluates_the_asked_one(tmp_path, monkeypatch):
    followed = []
    original = SineGaitEnv.follow_style
    monkeypatch.setattr(SineGaitEnv, "follow_style",
                        lambda self, style: (followed.append(style.clearance), original(self, style)))
    run = train(compose([*TINY, "style=clearance_0.20", "ppo.style_curriculum=[1024,2048]",
                         "train.total_timesteps=3072", "train.n_envs=4", f"run.root={tmp_path}", "run.name=c"]))
    per_update = sorted(set(round(c, 6) for c in followed))
    # TINY's rollout is 4 envs x 64 steps = 256 samples: 0.12 until 1024, then 0.08/4 more per rollout to 0.20
    assert per_update == pytest.approx([0.12 + 0.08 * k / 4 for k in range(5)])
    assert math.isclose(followed[-1], 0.2)
    assert run.config.is_file()


def test_the_curriculum_needs_an_order_and_the_paper_algorithm_has_none():
    with pytest.raises(ConfigError, match="ppo.style_curriculum=\\[2000, 1000\\]: must be \\[start, end\\]"):
        compose(["ppo.style_curriculum=[2000,1000]"])
    assert compose(["ppo=paper"]).ppo.style_curriculum is None


def test_a_paper_style_run_is_the_same_experiment_with_the_curriculum_or_without():
    from gaitlab.config import experiment

    assert experiment(compose([])) == experiment(compose(["ppo.style_curriculum=null"]))
    assert experiment(compose(["style=range"])) == experiment(compose(["style=range", "ppo.style_curriculum=null"]))
    assert experiment(compose(["style=clearance_0.20"])) != experiment(compose(["style=clearance_0.20",
                                                                                "ppo.style_curriculum=null"]))
