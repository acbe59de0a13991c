"""Trained Stable-Baselines3 policies as agents (same interface as the controllers).

A checkpoint is an SB3 ``.zip``; what the policy sees is stored beside it in ``coni_gym.json``
(DESIGN.md, checkpoints)::

    {"task": "hover", "algo": "ppo", "obs": "plain" | "adapter",
     "vecnormalize": "vecnormalize.pkl" | null,     # relative to the zip's folder
     "action_scale": 0.5,                            # adapter only, with features:
     "features": "v1" | "v2" | "v1i" | "v2i" | "v2w" | "v2n" | "v1in",
     "actions": "rates" | "thrust_vector"}          # adapter only; "rates" if absent

``obs: plain``: the policy reads the env's raw ``Box(26,)`` observation (after the frozen
``VecNormalize`` statistics, when there are any) and returns the env's action, as rl-zoo3 trains
it. ``obs: adapter``: the project's fixed features and actions around hover
(:mod:`agents.sb3_features`). Without ``coni_gym.json`` the loader detects: a
``config.yaml`` of ``coni-gym train`` beside the zip means the adapter; otherwise the
observation shape of the model decides (26: plain, 27: adapter), and rl-zoo3's
``vecnormalize.pkl`` is picked up where rl-zoo3 saves it: beside the zip, or in the
``<env name>/`` folder beside it (``coni_gym-HoverPoint-v0/vecnormalize.pkl``).
"""

from __future__ import annotations

import json
import math
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, MlpExtractor
from stable_baselines3.common.utils import get_device
from stable_baselines3.sac.policies import Actor, SACPolicy
from torch import nn

from agents.sb3_features import ACTION_KINDS, FEATURE_SETS, env_action, error_integral_step
from coni_gym.spec import CONTROL_DT, IDLE_ACTION, OBS_DIM, ActionLimits

CHECKPOINTS = Path(__file__).resolve().parent / "checkpoints"
META_FILE = "coni_gym.json"
OBS_KINDS = ("plain", "adapter")
ALGOS = ("ppo", "sac", "td3", "a2c")


class CheckpointError(ValueError):
    """A file that is not a usable coni-gym SB3 checkpoint (the message says why)."""


def shipped_checkpoint(algo: str, task: str) -> Path:
    """The checkpoint committed with the package for ``algo`` on ``task``."""
    path = CHECKPOINTS / f"{algo}_{task}" / "model.zip"
    if not path.exists():
        have = sorted(p.name for p in CHECKPOINTS.iterdir() if p.is_dir()) \
            if CHECKPOINTS.is_dir() else []
        raise FileNotFoundError(f"no shipped {algo.upper()} checkpoint for task {task!r} "
                                f"(shipped: {have}); train one with coni-gym train")
    return path


def _algo_class(algo: str) -> type:
    import stable_baselines3 as sb3

    return {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3, "a2c": sb3.A2C}[algo]


def _zip_data(path: Path) -> dict[str, Any]:
    """The ``data`` JSON of an SB3 zip (no torch needed); :class:`CheckpointError` otherwise."""
    try:
        with zipfile.ZipFile(path) as zf:
            if "data" not in zf.namelist():
                raise CheckpointError(f"{path} is a zip but not an SB3 checkpoint (no 'data' "
                                      f"entry; has {zf.namelist()[:5]})")
            return json.loads(zf.read("data"))
    except zipfile.BadZipFile as err:
        raise CheckpointError(f"{path} is not a valid zip file (empty or corrupt): {err}") \
            from err
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise CheckpointError(f"{path}: the SB3 'data' entry is not valid JSON: {err}") from err


def _detect_algo(data: dict[str, Any]) -> str:
    """The SB3 algorithm of a checkpoint from its policy class (module path)."""
    pc = data.get("policy_class", {})
    text = json.dumps(pc) if isinstance(pc, dict) else str(pc)
    for name in ("sac", "td3"):
        if f"stable_baselines3.{name}" in text or f"{name.upper()}Policy" in text:
            return name
    return "ppo"  # actor-critic policies (PPO, A2C, the asymmetric one) load as PPO


def _obs_shape(data: dict[str, Any]) -> tuple[int, ...] | None:
    space = data.get("observation_space", {})
    shape = space.get("_shape") if isinstance(space, dict) else None
    return tuple(shape) if shape is not None else None


def find_vecnormalize(path: Path) -> Path | None:
    """rl-zoo3's ``vecnormalize.pkl`` for the model at ``path``: beside it, in the folder named
    after the zip, or in the one ``<env name>/`` folder beside it that holds one."""
    for cand in (path.parent / "vecnormalize.pkl", path.parent / path.stem / "vecnormalize.pkl"):
        if cand.is_file():
            return cand
    found = sorted(path.parent.glob("*/vecnormalize.pkl"))
    return found[0] if len(found) == 1 else None


def read_metadata(path: str | Path) -> dict[str, Any]:
    """What the loader needs about the checkpoint at ``path``: ``coni_gym.json`` when present,
    else detected (see the module docstring). Raises :class:`CheckpointError` for a file that
    is no SB3 checkpoint or whose observation fits neither kind."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no policy at {path}")
    data = _zip_data(path)
    shape = _obs_shape(data)
    meta_path = path.parent / META_FILE
    if meta_path.is_file():
        try:
            meta = json.loads(meta_path.read_text())
        except json.JSONDecodeError as err:
            raise CheckpointError(f"{meta_path} is not valid JSON: {err}") from err
        if not isinstance(meta, dict):
            raise CheckpointError(f"{meta_path} must hold a JSON object")
        meta = dict(meta)
        meta.setdefault("algo", _detect_algo(data))
        if meta.get("vecnormalize"):
            meta["vecnormalize"] = str(path.parent / meta["vecnormalize"])
    else:
        cfg_path = path.parent / "config.yaml"
        cfg: dict[str, Any] = {}
        if cfg_path.is_file():
            import yaml

            loaded = yaml.safe_load(cfg_path.read_text())
            cfg = loaded if isinstance(loaded, dict) else {}
        vn = find_vecnormalize(path)
        if "action_scale" in cfg:  # coni-gym train's config.yaml: the project's adapter
            kind = "adapter"
        elif shape == (OBS_DIM,):
            kind = "plain"
        elif shape is not None and len(shape) == 1 and shape[0] in {
                fs.dim for fs in FEATURE_SETS.values()}:
            kind = "adapter"
        else:
            kind = "unknown"
        meta = {"task": cfg.get("task"), "algo": cfg.get("algo") or _detect_algo(data),
                "obs": kind, "vecnormalize": str(vn) if vn and kind == "plain" else None,
                "action_scale": cfg.get("action_scale", 0.5),
                "features": cfg.get("features", "v1"), "actions": cfg.get("actions", "rates")}
    kind = meta.get("obs")
    if kind not in OBS_KINDS:
        raise CheckpointError(
            f"{path}: observation shape {shape} fits neither the plain env ({OBS_DIM},) nor the "
            f"project's adapter ({', '.join(f'{k}: {v.dim}' for k, v in FEATURE_SETS.items())}),"
            f" and there is no {META_FILE} beside it saying which (obs: plain or adapter)")
    if meta.get("algo") not in ALGOS:
        raise CheckpointError(f"{path}: algo must be one of {ALGOS}, got {meta.get('algo')!r}")
    if kind == "adapter":
        fs = meta.setdefault("features", "v1")
        if fs not in FEATURE_SETS:
            raise CheckpointError(f"{path}: unknown feature set {fs!r}; valid: "
                                  f"{sorted(FEATURE_SETS)}")
        want = (FEATURE_SETS[fs].dim,)
        if meta.setdefault("actions", "rates") not in ACTION_KINDS:
            raise CheckpointError(f"{path}: unknown actions {meta['actions']!r}; valid: "
                                  f"{ACTION_KINDS}")
    else:
        want = (OBS_DIM,)
    # an asymmetric actor-critic's observation has the critic's privileged part after the
    # actor's; the actor reads the first entries only
    n_actor = meta.get("actor_obs_dim", want[0])
    if shape is not None and (len(shape) != 1 or shape[0] < n_actor or (
            shape[0] != n_actor and not meta.get("actor_obs_dim"))):
        raise CheckpointError(f"{path}: the model's observation shape {shape} does not match "
                              f"obs={kind!r} ({want}); was it trained on another env?")
    return meta


class ObsNormalizer:
    """Frozen observation statistics: ``clip((x - mean) / sqrt(var + eps), -clip, clip)``."""

    def __init__(self, mean: Any, var: Any, clip: float = 10.0, eps: float = 1e-8) -> None:
        self.mean = np.asarray(mean, dtype=np.float64)
        self.var = np.asarray(var, dtype=np.float64)
        self.clip = float(clip)
        self.eps = float(eps)
        if self.mean.shape != self.var.shape or self.mean.ndim != 1:
            raise CheckpointError(f"normalisation statistics of shapes {self.mean.shape}, "
                                  f"{self.var.shape}")

    @classmethod
    def from_vecnormalize(cls, path: str | Path) -> ObsNormalizer | None:
        """The statistics in an SB3/rl-zoo3 ``vecnormalize.pkl`` (None when it normalises
        only rewards)."""
        try:
            with open(path, "rb") as f:
                vn = pickle.load(f)  # noqa: S301 (a file the user points at, as SB3 does)
        except Exception as err:  # noqa: BLE001 (a corrupt pickle raises anything)
            raise CheckpointError(f"{path}: not a readable VecNormalize pickle: {err}") from err
        rms = getattr(vn, "obs_rms", None)
        if rms is None or not getattr(vn, "norm_obs", True):
            return None
        if isinstance(rms, dict):
            raise CheckpointError(f"{path}: dict observations are not supported")
        return cls(rms.mean, rms.var, getattr(vn, "clip_obs", 10.0), getattr(vn, "epsilon", 1e-8))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        y = (np.asarray(x, dtype=np.float64) - self.mean) / np.sqrt(self.var + self.eps)
        return np.clip(y, -self.clip, self.clip).astype(np.float32)


class SB3Policy:
    """A trained policy: observation -> (features | normalisation) -> deterministic action ->
    env action. ``obs="adapter"``: :mod:`agents.sb3_features`; ``obs="plain"``: the raw
    observation through ``normalizer`` (frozen statistics, may be None)."""

    def __init__(self, model: Any, action_scale: float = 0.5, hover_action: Any = None,
                 g: float = 9.81, obs: str = "adapter", normalizer: ObsNormalizer | None = None,
                 features: str = "v1", env: Any = None, meta: dict[str, Any] | None = None,
                 idle_on_touchdown: bool = True) -> None:
        if obs not in OBS_KINDS:
            raise ValueError(f"obs must be one of {OBS_KINDS}, got {obs!r}")
        self.model = model
        self.obs = obs
        self.action_scale = float(action_scale)
        self.hover_action = np.asarray(
            hover_action if hover_action is not None else [-0.132, 0, 0, 0], dtype=np.float64)
        self.g = g
        self.normalizer = normalizer
        self.feature_set = FEATURE_SETS[features]
        self.env = env
        self.meta = dict(meta or {})
        #: the policy's action kind (agents.sb3_features): "rates" or "thrust_vector"
        self.actions = self.meta.get("actions", "rates")
        if self.actions not in ACTION_KINDS:
            raise ValueError(f"actions must be one of {ACTION_KINDS}, got {self.actions!r}")
        #: the env's action map (the thrust-vector action's commands go through it)
        self.limits = getattr(getattr(env, "unwrapped", None), "limits", None) or ActionLimits()
        if not isinstance(idle_on_touchdown, bool):
            raise ValueError(f"sb3 policy: 'idle_on_touchdown' must be true or false, got "
                             f"{idle_on_touchdown!r}")
        #: landing: once the skids touch down (``info["touchdown"]``, the landing gear's contact
        #: switch) the motors idle, as CoNi-MPC's and the cascaded controller's do
        self.idle_on_touchdown = idle_on_touchdown
        self._idle = np.array(IDLE_ACTION, dtype=np.float32)
        self.n_actor = int(self.meta.get("actor_obs_dim", 0)) or None
        self.fallbacks = 0  # malformed observations answered with hover
        self._safe = self.hover_action.astype(np.float32)
        self._integral = np.zeros(3)  # feature sets v1i, v2i: this episode's error integral

    @classmethod
    def load(cls, path: str | Path, env: Any, idle_on_touchdown: bool = True) -> SB3Policy:
        """Load a checkpoint (any SB3 algorithm; plain or adapter, see the module docstring)
        for ``env``. Raises :class:`CheckpointError` with the reason for anything else."""
        path = Path(path)
        meta = read_metadata(path)
        base = env.unwrapped
        task = getattr(getattr(base, "task", None), "name", None)
        if meta.get("task") and task and meta["task"] != task:
            raise CheckpointError(f"{path} was trained on task {meta['task']!r}, the env is "
                                  f"{task!r}")
        try:
            model = _algo_class(meta["algo"]).load(path, device="cpu")
        except Exception as err:  # noqa: BLE001 (SB3 raises many kinds for a broken zip)
            raise CheckpointError(f"{path}: SB3 could not load it as {meta['algo'].upper()}: "
                                  f"{type(err).__name__}: {err}") from err
        normalizer = None
        if meta["obs"] == "plain" and meta.get("vecnormalize"):
            normalizer = ObsNormalizer.from_vecnormalize(meta["vecnormalize"])
        elif meta.get("obs_norm"):
            normalizer = ObsNormalizer(meta["obs_norm"]["mean"], meta["obs_norm"]["var"],
                                       meta["obs_norm"].get("clip", 10.0))
        return cls(model, meta.get("action_scale", 0.5), base.core.hover_action, base.core.g,
                   obs=meta["obs"], normalizer=normalizer, features=meta.get("features", "v1"),
                   env=env, meta=meta, idle_on_touchdown=idle_on_touchdown)

    @classmethod
    def for_env(cls, env: Any, algo: str = "ppo", path: str | Path | None = None,
                idle_on_touchdown: bool = True) -> SB3Policy:
        task = getattr(env.unwrapped.task, "name", "hover")
        return cls.load(path or shipped_checkpoint(algo, task), env,
                        idle_on_touchdown=idle_on_touchdown)

    def reset(self, seed: int | None = None) -> None:
        """A new episode: the error integral (feature sets ``v1i``, ``v2i``) starts from zeros."""
        self._integral = np.zeros(3)

    def policy_input(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        """What the network reads for ``obs`` (and ``info``, for features that need time);
        with feature sets ``v1i``, ``v2i`` it also advances the episode's error integral."""
        if self.obs == "plain":
            x = np.asarray(obs, dtype=np.float32)
            return self.normalizer(x) if self.normalizer is not None else x
        if self.feature_set.integral:
            self._integral = error_integral_step(self._integral, obs, CONTROL_DT)
        x = self.feature_set.from_obs(obs, self.g, info=info, env=self.env,
                                      integral=self._integral)
        return self.normalizer(x) if self.normalizer is not None else x

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        if self.idle_on_touchdown and isinstance(info, dict) and info.get("touchdown"):
            return self._idle.copy()
        try:
            o = np.asarray(obs, dtype=np.float64)
            if o.shape != (OBS_DIM,) or not math.isfinite(float(o.sum())):
                raise ValueError("malformed observation")
            x = self.policy_input(o, info)
            if self.n_actor is not None:  # an asymmetric actor-critic: zeros for the critic
                x = np.concatenate([x, np.zeros(self._critic_dim(), np.float32)])
            a, _ = self.model.predict(x, deterministic=True)
        except (ValueError, TypeError, KeyError, IndexError):
            self.fallbacks += 1
            return self._safe.copy()
        if self.obs == "plain":
            return np.clip(np.asarray(a, dtype=np.float32), -1.0, 1.0)
        return env_action(self.actions, a, o, self.hover_action, self.limits, self.g,
                          self.action_scale)

    def _critic_dim(self) -> int:
        return int(self.model.observation_space.shape[0]) - int(self.n_actor or 0)

    def episode_stats(self) -> dict[str, Any]:
        return {"policy_fallbacks": self.fallbacks}


class _AsymmetricExtractor(MlpExtractor):
    """SB3's MLP extractor whose actor reads only the first ``n_actor`` inputs (the onboard
    features); the critic reads all of them (the onboard features and the privileged truth)."""

    def __init__(self, feature_dim: int, net_arch: Any, activation_fn: type[nn.Module],
                 device: Any, n_actor: int) -> None:
        super().__init__(feature_dim, net_arch, activation_fn, device)
        dims = net_arch.get("pi", []) if isinstance(net_arch, dict) else net_arch
        layers: list[nn.Module] = []
        last = n_actor
        for d in dims:
            layers += [nn.Linear(last, d), activation_fn()]
            last = d
        self.policy_net = nn.Sequential(*layers).to(get_device(device))
        self.latent_dim_pi = last
        self.n_actor = n_actor

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return self.policy_net(features[..., :self.n_actor])


class AsymmetricActorCriticPolicy(ActorCriticPolicy):
    """An asymmetric actor-critic for PPO: the observation is ``[onboard features (n_actor),
    privileged truth]``; the actor (what is deployed) sees the onboard part only, the critic
    (training only) both. At deployment the privileged part may be anything (zeros)."""

    def __init__(self, *args: Any, n_actor: int = 27, **kwargs: Any) -> None:
        self.n_actor = int(n_actor)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = _AsymmetricExtractor(self.features_dim, self.net_arch,
                                                  self.activation_fn, self.device, self.n_actor)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["n_actor"] = self.n_actor
        return data


class _ActorSlice(BaseFeaturesExtractor):
    """The first ``n_actor`` entries of the observation (the onboard features): what an
    asymmetric SAC's actor reads."""

    def __init__(self, observation_space: spaces.Box, n_actor: int) -> None:
        super().__init__(observation_space, features_dim=n_actor)
        self.n_actor = n_actor

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return observations[..., :self.n_actor]


class AsymmetricSACPolicy(SACPolicy):
    """An asymmetric actor-critic for SAC, as :class:`AsymmetricActorCriticPolicy` for PPO: the
    observation is ``[onboard features (n_actor), privileged truth]``; the actor sees the
    onboard part only, the two Q networks (training only) both."""

    def __init__(self, *args: Any, n_actor: int = 27, **kwargs: Any) -> None:
        if kwargs.get("share_features_extractor"):
            raise ValueError("AsymmetricSACPolicy: share_features_extractor must be false (the "
                             "actor reads a slice of the critics' input)")
        self.n_actor = int(n_actor)
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: BaseFeaturesExtractor | None = None) -> Actor:
        # (the actor never shares the critics' extractor: it reads a slice of their input)
        actor_kwargs = self._update_features_extractor(
            self.actor_kwargs, _ActorSlice(self.observation_space, self.n_actor))
        return Actor(**actor_kwargs).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["n_actor"] = self.n_actor
        return data
