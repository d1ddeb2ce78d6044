"""A forked child (multiprocessing, AsyncVectorEnv) after the parent used its rayon pool
gets a pool of its own instead of deadlocking on the parent's."""

from __future__ import annotations

import multiprocessing

import gymnasium as gym
import kestrel_rl
import numpy as np

TIMEOUT_S = 60  # a deadlock shows as a timeout, not a hung test run


def batch(task):
    params = np.tile(task.initial, (4, 1))
    return params, np.arange(4, dtype=np.uint64)


def evaluate_in_child(task):
    return task.evaluate(*batch(task), threads=2)


def test_a_forked_pool_worker_evaluates_after_the_parent_did(hover_toml):
    task = kestrel_rl.HoverTask.from_config(hover_toml, overrides={"env.episode_steps": 50})
    in_parent = task.evaluate(*batch(task), threads=2)
    with multiprocessing.get_context("fork").Pool(2) as pool:
        results = [pool.apply_async(evaluate_in_child, (task,)) for _ in range(2)]
        for r in results:
            np.testing.assert_array_equal(r.get(timeout=TIMEOUT_S), in_parent)


def test_async_vector_env_children_forked_after_the_parent_used_its_pool():
    vec = kestrel_rl.envs.QuadrupedWalkVecEnv(2, episode_s=0.2, threads=2)
    vec.reset(seed=0)
    vec.step(np.zeros((2, 12), np.float32))  # the parent's pool now has live threads

    def make():
        # In the child: its own vector env stepped on its own pool, then the env itself.
        inner = kestrel_rl.envs.QuadrupedWalkVecEnv(2, episode_s=0.2, threads=2)
        inner.reset(seed=0)
        inner.step(np.zeros((2, 12), np.float32))
        return gym.make("kestrel/QuadrupedWalk-v0", episode_s=0.2)

    envs = gym.vector.AsyncVectorEnv([make, make], context="fork")
    try:
        envs.reset_async(seed=0)
        observations, _ = envs.reset_wait(timeout=TIMEOUT_S)
        assert observations.shape == (2, 34)
        for _ in range(3):
            envs.step_async(envs.action_space.sample())
            envs.step_wait(timeout=TIMEOUT_S)
    finally:
        envs.close(terminate=True)
