"""Stable-Baselines3's VecEnv over quadplan's C++ vector environment.

    from stable_baselines3 import PPO
    import quadplan.sb3
    model = PPO("MlpPolicy", quadplan.sb3.VecEnv("scenarios/paper.yaml", num_envs=8, threads=2))

The envs step in C++ on `threads` threads with the GIL released (quadplan.VectorEnv in its
same-step autoreset mode, which is SB3's): an ended episode's last observation is in
infos[i]["terminal_observation"] and "TimeLimit.truncated" says whether the time limit cut it,
so that SB3 bootstraps there. Rewards, gamma and seeds as in quadplan.Env; set gamma to the
learner's. Needs stable-baselines3 (imported here, not by `import quadplan`).
"""

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv

import quadplan


class VecEnv(_SB3VecEnv):
    """num_envs quadplan environments as one SB3 VecEnv. seed(s) makes the next reset start env
    i at seed s + i, as SB3's own VecEnvs do."""

    def __init__(self, scenario_path, num_envs, threads=1, overrides=None, obs_type="features",
                 render_mode=None, gamma=0.99, scenario_episodes=False):
        self.venv = quadplan.VectorEnv(scenario_path, num_envs, threads=threads,
                                       overrides=overrides, obs_type=obs_type,
                                       render_mode=render_mode, gamma=gamma,
                                       autoreset_mode="same_step",
                                       scenario_episodes=scenario_episodes)
        self._actions = None
        super().__init__(self.venv.num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)

    def reset(self):
        seeds = None if self._seeds[0] is None else list(self._seeds)
        obs, info = self.venv.reset(seed=seeds)
        self.reset_infos = [self._env_info(info, i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions):
        # One action per env: an index, or a direction of 3 (task.actions: continuous).
        self._actions = np.asarray(actions).reshape(
            (self.num_envs,) + self.venv.single_action_space.shape)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos = []
        for i in range(self.num_envs):
            if dones[i]:
                # The ended episode's info, as a Gymnasium env returned it on its last step.
                env_info = self._env_info(info["final_info"], i)
                env_info["terminal_observation"] = info["final_obs"][i]
                env_info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                self.reset_infos[i] = self._env_info(info, i)
            else:
                env_info = self._env_info(info, i)
            infos.append(env_info)
        return obs, rewards.astype(np.float32), dones, infos

    @staticmethod
    def _env_info(info, i):
        return {key: info[key][i] for key in ("outcome", "clearance", "time", "seed")}

    def close(self):
        self.venv.close()

    def get_images(self):
        frames = self.venv.render()
        return [None] * self.num_envs if frames is None else list(frames)

    def get_attr(self, attr_name, indices=None):
        values = self.venv.get_attr(attr_name)
        return [values[i] for i in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        self.venv.set_attr(attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        values = self.venv.call(method_name, *method_args, **method_kwargs)
        return [values[i] for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]  # no Gymnasium wrappers inside
