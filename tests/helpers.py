"""What several test modules share (fixtures stay in conftest.py)."""

# Small and quick, same algorithm: used wherever a test trains. No evaluations during training
# unless a test asks for them.
TINY = ["ppo=tiny", "train.n_envs=4", "train.eval_episodes=0", "train.torch_threads=1", "train.eval_every=0"]
