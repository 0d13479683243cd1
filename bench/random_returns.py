"""The uniform-random policy's return on each task, the 0 of analysis/reference_scores.csv.

`python -m bench.random_returns` prints the mean over 50 episodes per task (seeds 0-49, actions
drawn uniformly in [-1, 1] by a NumPy generator seeded 0), to be copied into that file.
"""
from __future__ import annotations

import numpy as np

from mave.envs import make_env

TASKS = ["Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5"]


def random_return(env_id: str, episodes: int = 50) -> float:
    env = make_env(env_id)
    rng = np.random.default_rng(0)
    returns = []
    for ep in range(episodes):
        env.reset(seed=ep)
        total, done = 0.0, False
        while not done:
            _, r, terminated, truncated, _ = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
            total += float(r)
            done = terminated or truncated
        returns.append(total)
    env.close()
    return float(np.mean(returns))


if __name__ == "__main__":
    for task in TASKS:
        print(f"{task},{random_return(task):.1f}")
