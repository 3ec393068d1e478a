"""Rendering: rgb_array frames show the scene and change as the AUH moves; RecordVideo writes a video."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

from .conftest import CALM, RECOVERY


def test_rgb_array_frames_are_images_that_follow_the_vehicle():
    env = gym.make(CALM, render_mode="rgb_array")
    env.reset(seed=0, options={"start_m": [0.0, -15.0, -2.0], "yaw_deg": 0.0})
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3 and min(first.shape[:2]) >= 300
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10  # a drawn picture, not a blank canvas
    for _ in range(40):
        env.step(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], np.float32))
    later = env.render()
    assert later.shape == first.shape and np.mean(np.any(later != first, axis=2)) > 0.001
    env.close()


def test_record_video_writes_an_mp4(tmp_path):
    folder = tmp_path / "videos"  # a folder that does not exist yet (RecordVideo warns on an existing one)
    env = RecordVideo(gym.make(RECOVERY, render_mode="rgb_array"), str(folder), episode_trigger=lambda i: True,
                      disable_logger=True)
    env.reset(seed=0)
    for _ in range(15):
        env.step(env.action_space.sample())
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_human_mode_draws_without_returning_a_frame():
    env = gym.make(CALM, render_mode="human")  # MPLBACKEND=Agg in the tests: no window opens
    env.reset(seed=0)
    env.step(np.zeros(7, np.float32))
    assert env.render() is None
    env.close()


def test_render_without_a_mode_warns_and_returns_nothing():
    env = gym.make(CALM)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
