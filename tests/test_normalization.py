"""Observation normalization inside the policy: its statistics, where they are kept, and that they are used."""

import numpy as np
import torch
from gymnasium.spaces import Box

from gaitlab import policies, runs
from gaitlab.config import compose
from gaitlab.normalization import CLIP, ObservationNormalizer
from gaitlab.train import train
from tests.helpers import TINY


def test_statistics_merged_batch_by_batch_equal_those_of_all_observations():
    rng = np.random.default_rng(0)
    batches = [rng.normal(loc=3.0, scale=[0.1, 5.0, 50.0], size=(n, 3)) for n in (7, 300, 1)]
    normalizer = ObservationNormalizer(Box(-np.inf, np.inf, (3,)))
    for batch in batches:
        normalizer.update(batch)
    everything = np.concatenate(batches)
    assert normalizer.count.item() == len(everything)
    np.testing.assert_allclose(normalizer.mean.numpy(), everything.mean(0), rtol=1e-10)
    np.testing.assert_allclose(normalizer.var.numpy(), everything.var(0), rtol=1e-10)
    normalized = normalizer(torch.as_tensor(everything, dtype=torch.float32)).numpy()
    np.testing.assert_allclose(normalized.mean(0), 0.0, atol=1e-4)
    np.testing.assert_allclose(normalized.std(0), 1.0, atol=1e-3)


def test_normalized_values_are_clipped_and_identity_before_any_statistics():
    normalizer = ObservationNormalizer(Box(-np.inf, np.inf, (2,)))
    raw = torch.tensor([[0.5, -2.0]])
    assert torch.allclose(normalizer(raw), raw)  # no statistics yet: mean 0, variance 1
    normalizer.update(np.array([[0.0, 0.0], [1.0, 1.0]]))  # mean 0.5, std 0.5
    assert normalizer(torch.tensor([[100.0, -100.0]])).tolist() == [[CLIP, -CLIP]]


def test_a_run_keeps_its_statistics_in_every_model_file_and_the_loaded_policy_applies_them(tmp_path):
    run = train(compose([*TINY, "ppo.normalize_observations=true", "train.total_timesteps=2048",
                         "train.checkpoint_every=1024", f"run.root={tmp_path}", "run.name=norm"]))
    policy = policies.load(run.root)[0]
    normalizer = policy.features_extractor
    assert isinstance(normalizer, ObservationNormalizer)
    # Eight rollouts of 64 steps x 4 envs, the last one merged when training ended.
    assert normalizer.count.item() == 8 * 256
    checkpoint = policies.load(runs.checkpoints(run)[-1][1])[0].features_extractor
    assert torch.equal(checkpoint.mean, normalizer.mean)
    # predict on raw observations equals the nets applied to the normalized ones
    obs = np.random.default_rng(1).normal(size=(5, 43)).astype(np.float32) * 3
    actions, _ = policy.predict(obs, deterministic=True)
    with torch.no_grad():
        features = torch.clamp((torch.as_tensor(obs, dtype=torch.float64) - normalizer.mean)
                               / torch.sqrt(normalizer.var + 1e-8), -CLIP, CLIP).float()
        latent = policy.mlp_extractor.forward_actor(features)
        expected = policy.action_net(latent).numpy()
    np.testing.assert_allclose(actions, np.clip(expected, policy.action_space.low, policy.action_space.high), atol=1e-5)


def test_without_the_option_there_is_no_normalizer(trained_run):
    assert not isinstance(policies.load(trained_run)[0].features_extractor, ObservationNormalizer)
