"""The Gymnasium environments: registration, API checkers, determinism, vector = single, long rollouts, ends."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from auh_gym import ENV_IDS, core, rewards
from auh_gym.envs.recovery import AUHRecoveryEnv, AUHRecoveryVectorEnv

from .conftest import CALM, KEEP, RECOVERY, privileged_pd


def _rollout(env: gym.Env, seed: int, actions: np.ndarray, options: dict | None = None) -> list:
    """(obs, reward, terminated, truncated) of every step; a finished episode is reset (no seed) and goes on."""
    obs, _ = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, False, False)]
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            obs, _ = env.reset()
            out.append((obs, 0.0, False, False))  # what the vector env returns on its autoreset step
    return out


# ------------------------------------------------------------------------------------------ registration
@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_ids_are_registered_and_make_vec_uses_the_native_vector_env(env_id):
    spec = gym.spec(env_id)
    assert spec.entry_point == "auh_gym.envs.recovery:AUHRecoveryEnv"
    env = gym.make(env_id)
    assert isinstance(env.unwrapped, AUHRecoveryEnv)
    vec = gym.make_vec(env_id, num_envs=3)
    assert isinstance(vec.unwrapped, AUHRecoveryVectorEnv)
    assert vec.observation_space.shape == (3, *env.observation_space.shape)
    assert vec.action_space.shape == (3, 7) and env.action_space.shape == (7,)
    assert env.action_space.low.min() == -1.0 and env.action_space.high.max() == 1.0
    env.close()
    vec.close()


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_gymnasium_env_checker_passes_without_warnings(env_id):
    env = gym.make(env_id, render_mode="rgb_array").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_stable_baselines3_env_checker_passes_without_warnings(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)
    env.close()


def test_thruster_mode_and_privileged_observations_change_the_spaces():
    env = gym.make(RECOVERY, overrides={"action_mode": "thrusters", "privileged": True})
    assert env.action_space.shape == (9,)
    assert env.observation_space.shape == (core.N_BASE_OBS + 9 + core.N_PRIV_OBS,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


# ------------------------------------------------------------------------------------------ determinism
def test_same_seed_and_actions_give_the_same_observations_and_different_seeds_differ():
    env = gym.make(RECOVERY)
    acts = np.random.default_rng(0).uniform(-1, 1, (60, 7)).astype(np.float32)
    a, b, c = _rollout(env, 11, acts), _rollout(env, 11, acts), _rollout(env, 12, acts)
    assert len(a) == len(b)
    for (oa, ra, *_), (ob, rb, *_) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb
    assert not np.allclose(a[0][0], c[0][0])
    assert not np.allclose(np.array([o for o, *_ in a]), np.array([o for o, *_ in c[: len(a)]]))


@pytest.mark.parametrize(("n", "kernel"), [(1, "step_serial"), (4, "step_parallel")])
def test_the_compiled_entry_steps_as_numbas_dispatcher_does(n, kernel):
    """The engine calls its kernel's compiled entry directly (core.compiled_entry); numba's dispatcher, which types
    every argument, must give the same trajectory to the bit, also for strided float32 actions."""
    from auh_gym import kernel as K

    vecs = [gym.make_vec(RECOVERY, num_envs=n) for _ in range(2)]
    eng = vecs[1].engine
    eng._step = getattr(K, kernel)  # the dispatcher itself, bound to the engine's own arguments
    eng._bound = (eng.model, eng.state, eng.arrays, eng.obs, eng.terms, eng.codes)
    wide = np.random.default_rng(4).uniform(-1, 1, (40, n, 14)).astype(np.float32)
    outs = []
    for v in vecs:
        obs, _ = v.reset(seed=21)
        rows = [obs]
        for a in wide:
            rows.append(v.step(a[:, ::2])[0])  # every other column: a non-contiguous view
        outs.append(np.array(rows))
        v.close()
    assert outs[0].shape == (41, n, vecs[0].single_observation_space.shape[0])
    np.testing.assert_array_equal(outs[0], outs[1])
    assert np.abs(outs[0][-1] - outs[0][0]).max() > 0.0  # the envs moved


def test_reset_draws_every_part_of_the_scenario_inside_its_range_and_options_fix_it():
    env = gym.make(RECOVERY)
    cfg = env.unwrapped.cfg
    seen = [env.reset(seed=s)[1]["scenario"] for s in range(40)]
    for key, (lo, hi) in (("hs_m", cfg.sea.hs_m), ("tp_s", cfg.sea.tp_s), ("current_speed_m_s", cfg.current.speed_m_s),
                          ("sensor_quality", cfg.sensors.quality)):
        vals = np.array([sc[key] for sc in seen])
        assert vals.min() >= lo and vals.max() <= hi and vals.std() > 0.1 * (hi - lo)
    assert {sc["heading_deg"] for sc in seen} == set(cfg.sea.headings_deg)
    for key, rel in (("mass_scale", cfg.model.mass_rel), ("inertia_scale", cfg.model.inertia_rel),
                     ("damping_scale", cfg.model.damping_rel)):
        vals = np.array([sc[key] for sc in seen])
        assert np.all(np.abs(vals - 1.0) <= rel) and vals.std() > 0.1 * rel
    starts = np.array([sc["start_m"] for sc in seen])
    dist = np.hypot(starts[:, 0] - cfg.station_m[0], starts[:, 1] - cfg.station_m[1])
    assert dist.min() >= cfg.start.range_m[0] - 1e-9 and dist.max() <= cfg.start.range_m[1] + 1e-9
    opts = {"hs_m": 0.7, "tp_s": 5.0, "heading_deg": 90.0, "start_m": [0.0, -15.0, -2.0], "mass_scale": 1.001}
    _, info = env.reset(seed=3, options=opts)
    for k, v in opts.items():
        assert info["scenario"][k] == v
    # the drawn and the fixed parts are independent: fixing some leaves the other draws as they were
    free = env.reset(seed=3)[1]["scenario"]
    assert info["scenario"]["current_direction_deg"] == free["current_direction_deg"]


def test_roll_pitch_damping_ratio_is_drawn_within_the_calibrated_interval():
    """Triangular over the sim config's interval with its ratio as the mode: inside it, spread over it, its mean
    (a + m + b)/3; and the episode's roll damping is that ratio of the defaults' critical damping."""
    env = gym.make(CALM)
    eng = env.unwrapped.engine
    d = eng.sim.damping
    lo, hi = d.roll_pitch_damping_ratio_interval
    vals = np.array([env.reset(seed=s)[1]["scenario"]["roll_pitch_damping_ratio"] for s in range(300)])
    assert vals.min() >= lo and vals.max() <= hi
    assert vals.min() < lo + 0.1 * (hi - lo) and vals.max() > hi - 0.3 * (hi - lo)
    assert vals.mean() == pytest.approx((lo + d.roll_pitch_damping_ratio + hi) / 3, rel=0.05)
    base = eng._defaults.lind[0]
    for zeta in (0.05, 0.3):
        env.reset(seed=1, options={"roll_pitch_damping_ratio": zeta, "damping_scale": 1.0})
        lind = eng.state.lind[0]
        assert lind[3, 3] == pytest.approx(base[3, 3] * zeta / d.roll_pitch_damping_ratio, rel=1e-12)
        assert lind[4, 4] == pytest.approx(base[4, 4] * zeta / d.roll_pitch_damping_ratio, rel=1e-12)
    with pytest.raises(ValueError, match="roll_pitch_damping_ratio"):
        env.reset(seed=1, options={"roll_pitch_damping_ratio": 3.0})


def test_without_calibrated_damping_the_ratio_scales_with_the_rest():
    env = gym.make(CALM, overrides={"model": {"calibrated_damping": False}})
    d = env.unwrapped.engine.sim.damping
    for s in range(5):
        sc = env.reset(seed=s)[1]["scenario"]
        assert sc["roll_pitch_damping_ratio"] == pytest.approx(d.roll_pitch_damping_ratio * sc["damping_scale"])


def test_randomised_mass_changes_the_motion():
    env = gym.make(CALM)
    acts = np.tile(np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0], np.float32), (30, 1))
    opts = {"start_m": [0.0, -15.0, -3.0], "yaw_deg": 0.0, "sensor_quality": 0.0}
    a = _rollout(env, 0, acts, {**opts, "mass_scale": 0.995})
    b = _rollout(env, 0, acts, {**opts, "mass_scale": 1.005})
    assert abs(a[-1][0][4] - b[-1][0][4]) > 1e-3  # depth after 3 s


@pytest.mark.parametrize("n", [1, 8])
def test_vector_env_gives_the_single_envs_trajectories_including_autoreset(n):
    over = {"time_limit_s": 2.0}  # 20 steps: the 45-step run crosses two autoresets
    vec = gym.make_vec(RECOVERY, num_envs=n, overrides=over)
    singles = [gym.make(RECOVERY, overrides=over) for _ in range(n)]
    acts = np.random.default_rng(5).uniform(-1, 1, (45, n, 7)).astype(np.float32)
    obs, _ = vec.reset(seed=100)
    vec_obs, vec_rew, vec_done = [obs], [np.zeros(n)], [np.zeros(n, bool)]
    for a in acts:
        obs, r, term, trunc, _ = vec.step(a)
        vec_obs.append(obs)
        vec_rew.append(r)
        vec_done.append(term | trunc)
    assert np.sum(vec_done) >= 2 * n
    for i, env in enumerate(singles):
        # the single env with the action slots the vector env used (its autoreset steps ignore their action)
        obs_i, _ = env.reset(seed=100 + i)
        got = [obs_i]
        ended = False
        for k in range(45):
            if ended:
                obs_i, _ = env.reset()
                ended = False
            else:
                obs_i, r, term, trunc, _ = env.step(acts[k, i])
                # to rounding: the serial and the parallel kernel may fuse the fast-math arithmetic differently
                assert r == pytest.approx(vec_rew[k + 1][i], rel=1e-12, abs=1e-15)
                ended = term or trunc
                assert ended == vec_done[k + 1][i]
            got.append(obs_i)
        np.testing.assert_array_equal(np.array(got), np.array(vec_obs)[:, i])


def test_vector_reset_mask_resets_only_the_masked_sub_envs():
    vec = gym.make_vec(RECOVERY, num_envs=4)
    obs0, _ = vec.reset(seed=0)
    for _ in range(5):
        obs, *_ = vec.step(np.zeros((4, 7), np.float32))
    mask = np.array([True, False, True, False])
    obs2, info = vec.reset(seed=0, options={"reset_mask": mask})
    np.testing.assert_array_equal(obs2[mask], obs0[mask])
    np.testing.assert_array_equal(obs2[~mask], obs[~mask])
    assert len(info["scenario"]) == 2


# ------------------------------------------------------------------------------------------ long rollouts
@pytest.mark.parametrize(("env_id", "over", "n_envs", "steps"), [
    (RECOVERY, {}, 256, 400),
    (RECOVERY, {"action_mode": "thrusters", "privileged": True, "sensors": "degraded"}, 64, 400),
    (KEEP, {}, 64, 200),
])
def test_long_random_rollouts_stay_finite_and_inside_the_observation_space(env_id, over, n_envs, steps):
    vec = gym.make_vec(env_id, num_envs=n_envs, overrides=over)
    space = vec.single_observation_space
    rng = np.random.default_rng(1)
    obs, _ = vec.reset(seed=1000)
    ends = 0
    outcomes: set[str] = set()
    for _ in range(steps):
        a = rng.uniform(-1.2, 1.2, vec.action_space.shape)  # beyond the box: clipped
        obs, r, term, trunc, info = vec.step(a)
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(r))
        assert np.all(obs >= space.low) and np.all(obs <= space.high) and obs.dtype == np.float32
        ends += int(np.sum(term | trunc))
        outcomes |= set(info["outcome"][term | trunc])
        for name in rewards.TERMS:
            assert np.all(np.isfinite(info[f"reward_{name}"]))
    assert "non_finite" not in outcomes
    if env_id == RECOVERY and not over:
        assert n_envs * steps >= 100_000 and ends > 0


def test_reward_is_the_weighted_sum_of_the_named_terms_in_info():
    env = gym.make(RECOVERY)
    env.reset(seed=4)
    for a in np.random.default_rng(4).uniform(-1, 1, (30, 7)).astype(np.float32):
        _, r, term, trunc, info = env.step(a)
        assert r == pytest.approx(sum(info[f"reward_{n}"] for n in rewards.TERMS), rel=1e-12, abs=1e-12)
        assert info["reward_energy"] <= 0.0 and info["reward_distance"] <= 0.0
        if term or trunc:
            break


# ------------------------------------------------------------------------------------------ episode ends
def _drive(env_id: str, options: dict, action, overrides: dict | None = None, n: int = 3000):
    env = gym.make(env_id, overrides=overrides or {})
    obs, info = env.reset(seed=1, options=options)
    for i in range(n):
        a = action(obs) if callable(action) else np.asarray(action, dtype=np.float32)
        obs, r, term, trunc, info = env.step(a)
        if term or trunc:
            return env, i + 1, term, trunc, info, r
    raise AssertionError(f"no end in {n} steps: {info}")


def test_pushing_into_the_hull_ends_in_a_collision():
    _, steps, term, trunc, info, r = _drive(CALM, {"start_m": [0.0, -3.0, -0.7], "yaw_deg": 0.0}, [0, 1, 0, 0, 0, 0, 0])
    assert term and not trunc and info["outcome"] == "hull_collision" and steps < 50
    assert info["reward_failure"] == -100.0 and r < -99.0


def test_rising_through_the_surface_ends_in_a_breach():
    _, steps, term, _, info, _ = _drive(CALM, {"start_m": [0.0, -20.0, -1.0], "yaw_deg": 0.0}, [0, 0, 1, 0, 0, 0, 0])
    assert term and info["outcome"] == "surface_breach" and steps < 60


def test_driving_out_of_the_operating_area_ends_the_episode():
    _, _, term, _, info, _ = _drive(CALM, {"start_m": [26.0, -20.0, -2.0], "yaw_deg": 0.0}, [1, 0, 0, 0, 0, 0, 0])
    assert term and info["outcome"] == "left_area"


def test_a_non_finite_state_ends_the_episode_with_a_finite_observation():
    env = gym.make(RECOVERY)
    env.reset(seed=2)
    env.unwrapped.engine.state.y[0, 7] = np.nan  # a blown-up velocity, as a numerical failure would leave it
    obs, r, term, trunc, info = env.step(np.zeros(7, np.float32))
    assert term and info["outcome"] == "non_finite" and np.all(np.isfinite(obs)) and np.isfinite(r)
    assert env.observation_space.contains(obs)


def test_the_time_limit_truncates():
    _, steps, term, trunc, info, _ = _drive(CALM, {}, [0, 0, 0, 0, 0, 0, 0], {"time_limit_s": 2.0})
    assert steps == 20 and trunc and not term and info["outcome"] == "time_limit"


def test_stepping_a_finished_episode_is_refused():
    env, *_ = _drive(CALM, {}, [0, 0, 0, 0, 0, 0, 0], {"time_limit_s": 1.0})
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(7, np.float32))


@pytest.mark.parametrize("options", [{}, {"hs_m": 0.5, "tp_s": 6.0}])
def test_a_privileged_pd_controller_reaches_and_holds_the_station(options):
    env_id = CALM if not options else RECOVERY
    _, steps, term, _, info, r = _drive(env_id, options, privileged_pd, {"privileged": True})
    assert term and info["outcome"] == "success" and info["is_success"]
    assert info["distance_m"] < 0.5 and steps >= 100  # held for 10 s (100 steps) at least
    assert info["reward_success"] == 100.0


def test_station_keeping_flags_success_and_goes_on_to_the_time_limit():
    env = gym.make(CALM, overrides={"privileged": True, "time_limit_s": 40.0, "success": {"terminate": False},
                                    "start": {"range_m": [0.0, 1.0], "bearing_deg": [0.0, 360.0],
                                              "z_m": [-2.5, -1.5]}})
    obs, _ = env.reset(seed=0)
    flags, bonus = [], []
    for _ in range(400):
        obs, r, term, trunc, info = env.step(privileged_pd(obs))
        flags.append(info["is_success"])
        bonus.append(info["reward_success"])
        assert not term
    assert trunc and flags[-1] and not flags[0]
    assert np.count_nonzero(bonus) == 1 and max(bonus) == 100.0  # the bonus is paid once
    assert bonus.index(100.0) == flags.index(True)  # when the hold completes


# ------------------------------------------------------------------------------------------ bad input
@pytest.fixture(scope="module")
def env() -> gym.Env:
    e = gym.make(RECOVERY)
    e.reset(seed=0)
    return e


@pytest.mark.parametrize("action", [np.zeros(4), np.zeros((1, 7)), "forward", [0, 0, 0, 0, 0, 0]])
def test_a_wrong_action_shape_is_a_value_error(env, action):
    with pytest.raises(ValueError, match="shape|numbers"):
        env.step(action)


def test_a_nan_action_is_a_value_error_and_moves_nothing(env):
    y = env.unwrapped.engine.state.y.copy()
    with pytest.raises(ValueError, match=r"action\[0\]\[2\] = nan"):
        env.step(np.array([0, 0, np.nan, 0, 0, 0, 0], np.float32))
    np.testing.assert_array_equal(env.unwrapped.engine.state.y, y)


def test_a_nan_action_in_a_vector_env_names_the_sub_env():
    vec = gym.make_vec(RECOVERY, num_envs=8)
    vec.reset(seed=0)
    a = np.zeros((8, 7), np.float32)
    a[5, 1] = np.inf
    with pytest.raises(ValueError, match=r"action\[5\]\[1\] = inf"):
        vec.step(a)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((7, 7)))


@pytest.mark.parametrize(("options", "words"), [
    ({"wave_height": 1.0}, ["wave_height", "allowed"]),
    ({"hs_m": 9.0}, ["hs_m", "9", "[0, 5]"]),
    ({"heading_deg": 60.0}, ["heading_deg", "60.0"]),
    ({"start_m": [0.0, -1.0, -0.5]}, ["start_m", "hull"]),
    ({"start_m": [100.0, -5.0, -2.0]}, ["start_m[0]", "area"]),
    ({"start_m": "here"}, ["start_m"]),
])
def test_bad_reset_options_are_value_errors_that_name_them(env, options, words):
    with pytest.raises(ValueError) as err:
        env.reset(options=options)
    for w in words:
        assert w in str(err.value)


def test_unknown_config_keys_and_render_modes_are_value_errors():
    with pytest.raises(ValueError, match="wave_hight"):
        gym.make(RECOVERY, overrides={"wave_hight": 1.0})
    with pytest.warns(UserWarning, match="render_mode"), pytest.raises(ValueError, match="render_mode"):
        gym.make(RECOVERY, render_mode="ascii")  # Gymnasium warns first, the env refuses
    with pytest.raises(ValueError, match="hs_m"):
        gym.make(CALM, disable_env_checker=True).reset(options={"hs_m": 0.5})
