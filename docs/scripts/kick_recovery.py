"""How far a kick carries a policy from its commanded path, and how soon its velocity is back.

    python docs/scripts/kick_recovery.py RUN SIZE

On the nominal model, deterministic, reset seed 0: after 4 s of walking the pelvis's horizontal
velocity changes by SIZE m/s (gaitlab.robustness.kick) forward, to the left, backwards and to the
right of the walking direction. Per direction it prints the distance to the path at the kick and 1
and 2 s after it, whether and when the robot fell within 4 s (eq. 9's tracking termination is off), and how
long until its velocity over a whole gait period is within 0.1 m/s of the command again (the walking
criterion's bound; over a period, because a gait sways within one).
"""

import math
import sys

import numpy as np

from gaitlab import config, policies
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.robustness import PROTOCOL_OVERRIDES, kick

SETTLE, WATCH, BACK = 4.0, 4.0, 0.1  # s, s, m/s


def trace(env: SineGaitEnv, policy, angle: float, size: float) -> np.ndarray:
    """Rows of (time since the kick, distance to the commanded path, pelvis vx, vy)."""
    obs, _ = env.reset(seed=0)
    walking = math.degrees(math.atan2(env.command[1], env.command[0]))
    push, kicked, rows = kick(size, walking + angle), None, []
    while kicked is None or env.time < kicked + WATCH - 1e-9:
        if kicked is None and env.time >= SETTLE - 1e-9:
            kicked = env.time
        if kicked is not None:
            push(env, env.time - kicked)
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, _, _ = env.step(action)
        path = env.command * env.time  # the commanded path from the start (nothing re-anchors it here)
        velocity = env.pelvis_velocity()[:2]
        if kicked is not None:
            rows.append((env.time - kicked, np.linalg.norm(env.pelvis_position()[:2] - path), *velocity))
        if terminated:
            break
    return np.array(rows)


def back_after(rows: np.ndarray, command: np.ndarray, period: float) -> float | None:
    """The start of the first whole gait period after the kick whose mean velocity is within BACK of
    the command (None: none before the end or a fall)."""
    steps = int(np.flatnonzero(rows[:, 0] >= period - 1e-9)[0]) + 1 if rows[-1, 0] >= period - 1e-9 else None
    for start in range(len(rows) - steps + 1 if steps else 0):
        if np.linalg.norm(rows[start:start + steps, 2:4].mean(axis=0) - command) < BACK:
            return float(rows[start, 0])
    return None


def main(run: str, size: float) -> None:
    cfg = config.load(f"{run}/config.yaml", PROTOCOL_OVERRIDES, allow_groups=True)
    policy, source = policies.load(run, cfg.train.device)
    print(f"{source.path}: kicks of {size} m/s after {SETTLE:.0f} s of walking")
    env = SineGaitEnv(cfg)
    for angle, name in ((0, "forward"), (90, "left"), (180, "backwards"), (270, "right")):
        rows = trace(env, policy, angle, size)
        at = {s: rows[np.argmin(abs(rows[:, 0] - s)), 1] for s in (0.0, 1.0, 2.0)}
        fell = f"fell at +{rows[-1, 0]:.2f} s" if rows[-1, 0] < WATCH - 1e-6 else "stayed up"
        back = back_after(rows, env.command, env.style.period)
        print(f"{name:>9}: {at[0.0]:.2f} m off the path at the kick, {at[1.0]:.2f} m at +1 s, {at[2.0]:.2f} m at +2 s; {fell}; velocity back "
              + (f"after {back:.2f} s" if back is not None else "never"))
    env.close()


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]))
