"""Train a Stable-Baselines3 policy on a coni-gym task (PPO on the native batched env; SAC and
TD3 on a few envs). Readable in one sitting: config -> env -> model -> callbacks -> learn -> save.

    coni-gym train --algo ppo --task hover --config configs/rl/ppo_hover.yaml --out runs/ppo

Writes ``model.zip`` (the final policy), ``best_model.zip`` (lowest true tracking error on the
evaluation set), ``config.yaml`` (the exact configuration), ``curve.json`` and ``curve.png``
(the learning curve on the paper's metrics), ``summary.json`` (wall time, steps/s, results),
with ``eval.keep_checkpoints`` every checkpoint evaluated at the full ranges
(``checkpoints/step_<N>.zip``, for ``scripts/select_checkpoint.py``), and
TensorBoard logs under ``tb/``.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from coni_gym.config import (
    SEED_MAX,
    ConfigError,
    Range,
    check_range,
    config_dir,
    from_dict,
    load_yaml,
    num,
    output_dir,
)

ALGOS = ("ppo", "sac", "td3")
TASK_ENVS = {"hover": "HoverPointEnv", "landing": "LandingEnv", "orbit": "OrbitEnv",
             "rings": "RingCrossingEnv"}
#: where ``eval.keep_checkpoints`` saves a run's checkpoints, inside its output directory
CHECKPOINT_DIR = "checkpoints"


def kept_checkpoint(timesteps: int) -> str:
    """Path, inside a run's output directory, of the checkpoint ``eval.keep_checkpoints`` keeps
    at ``timesteps``."""
    return f"{CHECKPOINT_DIR}/step_{timesteps}.zip"


def checkpoint_rank(success_rate: float, error: float) -> tuple[float, float]:
    """How checkpoints are compared, in the run and on the validation suite: the higher success
    rate, then the lower true error (the larger tuple is the better checkpoint)."""
    return (success_rate, -error)



@dataclass
class EvalConfig:
    every_steps: int = num(200_000, ge=1, integer=True)
    #: configurations of the evaluation set, ``[r, v, omega]`` (circle target) or
    #: ``[r, v, omega, target]``; paper noise
    configs: list[list[Any]] = field(
        default_factory=lambda: [[1.0, 1.0, 0.5], [1.0, 1.5, 1.0]])
    episodes: int = num(1, ge=1, le=10_000, integer=True)
    seed: int = num(10_000, ge=0, le=SEED_MAX, integer=True)
    max_episode_steps: int | None = num(None, ge=1, le=1_000_000, integer=True)
    #: also save every checkpoint evaluated at the curriculum's full ranges as
    #: ``checkpoints/step_<N>.zip``, so that ``scripts/select_checkpoint.py`` can choose among
    #: them on the validation suite (the in-run set is a few episodes: a noisy choice)
    keep_checkpoints: bool = False

    def validate(self) -> None:
        if not isinstance(self.keep_checkpoints, bool):
            raise ConfigError(f"eval.keep_checkpoints: true or false, got {self.keep_checkpoints!r}")
        if not self.configs:
            raise ConfigError("eval.configs: give at least one (r, v, omega) configuration")
        for c in self.configs:
            if not isinstance(c, list | tuple) or len(c) not in (3, 4):
                raise ConfigError(f"eval.configs: each is [r, v, omega] or [r, v, omega, "
                                  f"target], got {c!r}")
            r, v, om = (float(x) for x in c[:3])
            if r < 0 or v < 0:
                raise ConfigError(f"eval.configs: ({r:g}, {v:g}, {om:g}): r and v must be >= 0")
        if self.seed + self.episodes - 1 > SEED_MAX:
            raise ConfigError(f"eval: seed + episodes - 1 must be <= {SEED_MAX}")


#: accepted ranges of the numeric SB3 keyword arguments checked before training starts
ALGO_KWARG_RANGES = {
    "n_steps": Range(ge=1, integer=True), "batch_size": Range(ge=2, integer=True),
    "n_epochs": Range(ge=1, integer=True), "learning_rate": Range(gt=0),
    "gamma": Range(ge=0, le=1), "gae_lambda": Range(ge=0, le=1), "clip_range": Range(gt=0),
    "clip_range_vf": Range(gt=0), "ent_coef": Range(ge=0), "vf_coef": Range(ge=0),
    "max_grad_norm": Range(gt=0), "target_kl": Range(gt=0),
    "buffer_size": Range(ge=1, integer=True), "learning_starts": Range(ge=0, integer=True),
    "tau": Range(gt=0, le=1), "train_freq": Range(ge=1, integer=True),
    "gradient_steps": Range(ge=-1, integer=True), "policy_delay": Range(ge=1, integer=True),
    "target_policy_noise": Range(ge=0), "target_noise_clip": Range(ge=0),
}


#: how a curriculum measures training's progress: ``"budget"``, the further of the steps done
#: (of ``timesteps``) and the wall time spent (of ``max_wall_minutes``), so that it widens fully
#: within a wall-time budget, on any machine; ``"steps"``, the steps done only, so that a run
#: does not depend on the machine's speed or load (same seed and config, same policy)
CURRICULUM_PACES = ("budget", "steps")


@dataclass
class CurriculumConfig:
    """Randomised ranges (``keys`` of ``env.randomize``) widen linearly from ``start`` of their
    width to all of it at the fraction ``until`` of training (``pace``: see
    :data:`CURRICULUM_PACES`); ``until: 0`` switches the curriculum off."""

    start: float = 1.0
    until: float = 0.0
    keys: list[str] = field(default_factory=lambda: ["v", "omega", "r"])
    pace: str = "budget"

    def progress(self, steps: int, timesteps: int, elapsed_s: float,
                 max_wall_minutes: float | None) -> float:
        """Training's progress in [0, 1] as this curriculum measures it."""
        done = steps / timesteps
        if self.pace == "budget" and max_wall_minutes:
            done = max(done, elapsed_s / (60 * max_wall_minutes))
        return min(1.0, done)

    def level(self, progress: float) -> float:
        if self.until <= 0:
            return 1.0
        return self.start + (1.0 - self.start) * min(1.0, progress / self.until)


@dataclass
class TrainConfig:
    algo: str = "ppo"
    task: str = "hover"
    timesteps: int = num(1_000_000, ge=1, le=10**11, integer=True)
    seed: int = num(0, ge=0, le=SEED_MAX, integer=True)
    num_envs: int = num(32, ge=1, le=65_536, integer=True)
    env: dict[str, Any] = field(default_factory=dict)  # keyword args of the env
    action_scale: float = num(0.5, gt=0, le=2)
    algo_kwargs: dict[str, Any] = field(default_factory=dict)
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    eval: EvalConfig = field(default_factory=EvalConfig)
    #: torch threads while collecting rollouts and evaluating (small batches: one is fastest)
    torch_threads: int = num(1, ge=1, le=1024, integer=True)
    #: torch threads for the gradient updates (large batches); None: ``torch_threads``
    update_threads: int | None = num(None, ge=1, le=1024, integer=True)
    #: "constant", or "linear": the learning rate falls linearly to zero over the run
    lr_schedule: str = "constant"
    #: stop when this much wall time has passed (the best checkpoint is kept); None: no limit
    max_wall_minutes: float | None = num(None, gt=0)
    #: policy features (agents.sb3_features): "v1" (27, the observation), "v2" (36, with the
    #: reference ahead), "v1i" (30, v1 and a leaky integral of the position error), "v2i"
    #: (39, v2 and that integral), "v2w" (42, v2 and the errors on a wider scale), "v2n" (42,
    #: v2 and the non-inertial frame's velocity and fictitious acceleration) or "v1in" (36, v1,
    #: those and the integral)
    features: str = "v1"
    #: the policy's action (agents.sb3_features): "rates" (thrust and body rates around hover,
    #: the env's own action) or "thrust_vector" (a specific force in N around hover, turned
    #: into thrust and body rates by a fixed attitude loop, agents.attitude)
    actions: str = "rates"
    #: PPO and SAC: an asymmetric actor-critic, the critic also reads the privileged truth
    privileged: bool = False
    #: with privileged: the critic also reads the episode's running mean e_i over the failure
    #: threshold (the success rule, and so the landing bonus, depends on it)
    critic_mean_error: bool = False
    #: training-only reward terms (coni_gym.rl.sb3): precision, precision_scale, progress
    shaping: dict[str, float] = field(default_factory=dict)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    #: continue a run: its output directory (its best_model.zip, else model.zip, its curve and
    #: wall time carry on; the curriculum resumes at full ranges)
    resume: str | None = None
    #: landing: the motors idle once the skids touch down (coni_gym.rl.sb3), as in evaluation
    idle_on_touchdown: bool = True
    #: exploring starts (coni_gym.rl.sb3): ``fraction`` of the training episodes start with the
    #: drone's velocity (``vel``, m/s), tilt (``tilt``, rad) and body rates (``rate``, rad/s)
    #: perturbed; {}: off. Evaluation episodes start as the task says.
    start_noise: dict[str, float] = field(default_factory=dict)
    #: the hard end of a randomised range (coni_gym.rl.sb3): ``fraction`` of the training
    #: episodes draw ``key`` (v, omega or r) from ``[low, high]`` instead of its whole range
    #: (with ``seconds``: drills, cut after that long as time-limit truncations); {}: off
    oversample: dict[str, Any] = field(default_factory=dict)

    def validate(self) -> None:
        if self.algo not in ALGOS:
            raise ConfigError(f"algo must be one of {ALGOS}, got {self.algo!r}")
        if self.task not in TASK_ENVS:
            raise ConfigError(f"task must be one of {tuple(TASK_ENVS)}, got {self.task!r}")
        if not isinstance(self.idle_on_touchdown, bool):
            raise ConfigError(f"idle_on_touchdown must be true or false, got "
                              f"{self.idle_on_touchdown!r}")
        if self.lr_schedule not in ("constant", "linear"):
            raise ConfigError(f"lr_schedule must be 'constant' or 'linear', got "
                              f"{self.lr_schedule!r}")
        for name in ("timesteps", "num_envs", "torch_threads"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name!r} must be an integer >= 1")
        from agents.sb3_features import ACTION_KINDS, FEATURE_SETS

        if self.features not in FEATURE_SETS:
            raise ConfigError(f"features must be one of {sorted(FEATURE_SETS)}, got "
                             f"{self.features!r}")
        if self.actions not in ACTION_KINDS:
            raise ConfigError(f"actions must be one of {ACTION_KINDS}, got {self.actions!r}")
        if self.critic_mean_error and not self.privileged:
            raise ConfigError("critic_mean_error needs privileged: true (it is a critic input)")
        from coni_gym.rl.sb3 import check_oversample, check_start_noise

        try:
            check_start_noise(self.start_noise)
            check_oversample(self.oversample)
        except ValueError as err:
            raise ConfigError(str(err)) from None
        if self.privileged and self.algo not in ("ppo", "sac"):
            raise ConfigError(f"privileged (an asymmetric actor-critic) needs algo ppo or sac, "
                              f"got {self.algo!r}")
        bad_keys = sorted(set(self.curriculum.keys) - {"v", "omega", "r"})
        if bad_keys:
            raise ConfigError(f"curriculum.keys: unknown {bad_keys}; valid: v, omega, r")
        if not 0.0 <= self.curriculum.start <= 1.0 or not 0.0 <= self.curriculum.until <= 1.0:
            raise ConfigError("curriculum.start and curriculum.until must lie in [0, 1]")
        if self.curriculum.pace not in CURRICULUM_PACES:
            raise ConfigError(f"curriculum.pace: unknown {self.curriculum.pace!r}; valid: "
                              f"{', '.join(CURRICULUM_PACES)}")
        algo_cls = _algo_class(self.algo)
        valid = set(inspect.signature(algo_cls.__init__).parameters) - {
            "self", "policy", "env", "seed", "policy_kwargs", "tensorboard_log", "verbose"}
        bad = sorted(set(self.algo_kwargs) - valid)
        if bad:
            raise ConfigError(f"algo_kwargs: unknown key(s) {bad} for {algo_cls.__name__}; "
                              f"valid: {sorted(valid)}")
        for key, value in self.algo_kwargs.items():
            rng = ALGO_KWARG_RANGES.get(key)
            if rng is not None and not isinstance(value, bool) and isinstance(value, int | float):
                check_range("algo_kwargs", key, value, rng)


def _algo_class(algo: str) -> type:
    import stable_baselines3 as sb3

    return {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]


def load_train_config(path: str | Path | None, **overrides: Any) -> TrainConfig:
    """A training config from ``path`` (or the defaults), with the ``overrides`` that are not
    ``None`` applied over the file's values."""
    data = load_yaml(path) if path else {}
    data.update({k: v for k, v in overrides.items() if v is not None})
    return from_dict(TrainConfig, data, where=str(path or "train config"))


def default_config_path(algo: str, task: str) -> Path | None:
    """``configs/rl/<algo>_<task>.yaml`` when it exists."""
    p = config_dir() / "rl" / f"{algo}_{task}.yaml"
    return p if p.exists() else None


def resolve_train_config(config: str | Path | None = None, *, algo: str | None = None,
                         task: str | None = None, **overrides: Any) -> TrainConfig:
    """The configuration ``coni-gym train`` runs: the file's ``algo`` and ``task`` unless given
    explicitly (``None``: not given); without a file, ``configs/rl/<algo>_<task>.yaml`` of the
    given (or default ``ppo`` / ``hover``) algorithm and task when it exists, else the
    defaults. Other ``overrides`` (``timesteps``, ``seed``, ``num_envs``) apply when not None."""
    if config is None:
        config = default_config_path(algo or "ppo", task or "hover")
    return load_train_config(config, algo=algo, task=task, **overrides)


def _env_cls(task: str) -> type:
    import coni_gym.envs as envs

    return getattr(envs, TASK_ENVS[task])


def checkpoint_metadata(cfg: TrainConfig) -> dict[str, Any]:
    """``coni_gym.json`` of a checkpoint trained with ``cfg`` (DESIGN.md, checkpoints)."""
    from agents.sb3_features import FEATURE_SETS

    meta: dict[str, Any] = {"task": cfg.task, "algo": cfg.algo, "obs": "adapter",
                            "vecnormalize": None, "action_scale": cfg.action_scale,
                            "features": cfg.features, "actions": cfg.actions}
    if cfg.privileged:
        meta["actor_obs_dim"] = FEATURE_SETS[cfg.features].dim
    return meta


def evaluation_episodes(cfg: TrainConfig) -> list[dict[str, Any]]:
    """The fixed evaluation set: one row per (configuration, episode) with its seed."""
    rows = []
    for k_cfg, c in enumerate(cfg.eval.configs):
        r, v, om = (float(x) for x in c[:3])
        target = str(c[3]) if len(c) > 3 else "circle"
        for k in range(cfg.eval.episodes):
            rows.append({"r": r, "v": v, "omega": om, "target": target,
                         "seed": cfg.eval.seed + 100 * k_cfg + k})
    return rows


#: env arguments that only ease training: the evaluation set runs the task's own rule instead
#: (RingCrossing's ``rim_contact="penalty"``: a contact there ends the episode, as scored)
TRAINING_AIDS = ("rim_contact",)


def evaluation_env_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    """The env arguments of the in-run evaluation: the training env's, without its draws
    (each evaluation episode sets its own target, v and omega) and its training aids."""
    kw = {k: val for k, val in cfg.env.items()
          if k not in ("randomize", "target_kwargs", "target", *TRAINING_AIDS)}
    if cfg.eval.max_episode_steps:
        kw["max_episode_steps"] = cfg.eval.max_episode_steps
    return kw


def evaluate_policy_metrics(model: Any, cfg: TrainConfig) -> dict[str, Any]:
    """The paper's metrics of the deterministic policy on the fixed evaluation set (the
    task's own rules: the env's :data:`TRAINING_AIDS` are left out)."""
    from agents.sb3_policy import SB3Policy
    from coni_gym.evaluation import make_env, run_episode

    rows = []
    meta = checkpoint_metadata(cfg)
    kw = evaluation_env_kwargs(cfg)
    for ep in evaluation_episodes(cfg):
        env = make_env(cfg.task, r=ep["r"], target=ep["target"],
                       target_kwargs={"v": ep["v"], "omega": ep["omega"]}, **kw)
        agent = SB3Policy(model, action_scale=cfg.action_scale,
                          hover_action=env.unwrapped.core.hover_action, g=env.unwrapped.core.g,
                          features=cfg.features, env=env, meta=meta)
        m = run_episode(env, agent, seed=ep["seed"])
        rows.append({**ep, **{key: m[key] for key in (
            "mean_tracking_error", "mean_tracking_error_true", "failed", "success")}})
        env.close()
    return {"configs": rows,
            "mean_tracking_error_true": float(np.mean([x["mean_tracking_error_true"]
                                                       for x in rows])),
            "success_rate": float(np.mean([x["success"] for x in rows])),
            "failure_rate": float(np.mean([x["failed"] for x in rows]))}


def _vec_env_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    """The env's keyword arguments, with a list of target profiles tiled to one per env."""
    kw = dict(cfg.env)
    for key in ("target", "target_kwargs"):
        val = kw.get(key)
        if isinstance(val, list | tuple) and len(val) != cfg.num_envs:
            kw[key] = [val[i % len(val)] for i in range(cfg.num_envs)]
    if isinstance(kw.get("target"), list) and isinstance(kw.get("target_kwargs"), dict):
        kw["target_kwargs"] = [dict(kw["target_kwargs"]) for _ in range(cfg.num_envs)]
    return kw


def train(cfg: TrainConfig, out: str | Path, progress: bool = True) -> dict[str, Any]:
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    from coni_gym.rl.sb3 import SB3VecEnv

    out = output_dir(out, "out")
    torch.set_num_threads(cfg.torch_threads)  # one thread is ~10x faster for small MLPs here
    torch.manual_seed(cfg.seed)
    venv = SB3VecEnv(_env_cls(cfg.task), cfg.num_envs, action_scale=cfg.action_scale,
                     seed=cfg.seed, features=cfg.features, privileged=cfg.privileged,
                     shaping={**cfg.shaping, "gamma": cfg.algo_kwargs.get("gamma", 0.99)},
                     idle_on_touchdown=cfg.idle_on_touchdown,
                     critic_mean_error=cfg.critic_mean_error, start_noise=cfg.start_noise,
                     oversample=cfg.oversample, actions=cfg.actions,
                     **_vec_env_kwargs(cfg))
    algo_kwargs = dict(cfg.algo_kwargs)
    if cfg.lr_schedule == "linear":  # SB3 passes the remaining progress, 1 -> 0
        lr0 = float(algo_kwargs.get("learning_rate", 3e-4))
        algo_kwargs["learning_rate"] = lambda progress: lr0 * progress
    policy: Any = "MlpPolicy"
    policy_kwargs = dict(cfg.policy_kwargs)
    if cfg.privileged:
        from agents.sb3_policy import AsymmetricActorCriticPolicy, AsymmetricSACPolicy

        policy = AsymmetricSACPolicy if cfg.algo == "sac" else AsymmetricActorCriticPolicy
        policy_kwargs["n_actor"] = venv.n_features
    prior_curve: list[dict[str, Any]] = []
    prior_wall = 0.0
    if cfg.resume:
        prev = Path(cfg.resume)
        start = prev / "best_model.zip" if (prev / "best_model.zip").exists() else \
            prev / "model.zip"
        model = _algo_class(cfg.algo).load(start, env=venv, device="cpu",
                                           tensorboard_log=str(out / "tb"), **algo_kwargs)
        prior = json.loads((prev / "curve.json").read_text())
        prior_wall = json.loads((prev / "summary.json").read_text())["wall_time_s"]
        # the curve up to the checkpoint resumed from
        prior_curve = [c for c in prior if c["timesteps"] <= model.num_timesteps]
        prior_wall = prior_curve[-1]["wall_s"] if prior_curve else prior_wall
    else:
        try:
            model = _algo_class(cfg.algo)(policy, venv, seed=cfg.seed, verbose=0,
                                          tensorboard_log=str(out / "tb"),
                                          policy_kwargs=policy_kwargs or None, **algo_kwargs)
        except (AssertionError, TypeError, ValueError) as err:  # SB3's own setting checks
            venv.close()
            raise ConfigError(f"{cfg.algo} rejects the settings (algo_kwargs, policy_kwargs, "
                              f"num_envs): {type(err).__name__}: {' '.join(str(err).split())}",
                              arg="--config") from None
    (out / "config.yaml").write_text(yaml.safe_dump(dataclasses.asdict(cfg), sort_keys=False))
    (out / "coni_gym.json").write_text(json.dumps(checkpoint_metadata(cfg), indent=1))
    if cfg.eval.keep_checkpoints:  # the loader reads the task beside each kept zip
        (out / CHECKPOINT_DIR).mkdir(exist_ok=True)
        shutil.copy(out / "coni_gym.json", out / CHECKPOINT_DIR / "coni_gym.json")
    venv.set_curriculum(1.0 if cfg.resume else cfg.curriculum.level(0.0),
                        tuple(cfg.curriculum.keys))
    curve: list[dict[str, Any]] = list(prior_curve)
    best = {"error": np.inf}
    t_start = time.perf_counter() - prior_wall  # a resumed run's clock carries on

    class Monitor(BaseCallback):
        """Progress bar, periodic evaluation on the paper's metrics, best checkpoint."""

        def _on_training_start(self) -> None:
            self.bar = tqdm(total=cfg.timesteps, unit="step", file=sys.stderr,
                            disable=not progress, desc=f"{cfg.algo} {cfg.task}")
            self.next_eval = (self.num_timesteps // cfg.eval.every_steps + 1) * cfg.eval.every_steps
            self.last = self.num_timesteps
            self.last_curriculum = 0

        def _on_step(self) -> bool:
            n = self.num_timesteps
            self.bar.update(n - self.last)
            self.last = n
            if n >= self.next_eval:
                self.next_eval += cfg.eval.every_steps
                self._evaluate(n)
            elapsed = time.perf_counter() - t_start
            progress = cfg.curriculum.progress(n, cfg.timesteps, elapsed, cfg.max_wall_minutes)
            if cfg.curriculum.until > 0 and not cfg.resume and n - self.last_curriculum >= 10_000:
                self.last_curriculum = n
                venv.set_curriculum(cfg.curriculum.level(progress), tuple(cfg.curriculum.keys))
                self.logger.record("train/curriculum", venv.curriculum_level)
            if cfg.max_wall_minutes and elapsed - prior_wall > 60 * cfg.max_wall_minutes:
                return False  # the wall-time budget is spent
            return True

        def _evaluate(self, n: int) -> None:
            res = evaluate_policy_metrics(self.model, cfg)
            wall = time.perf_counter() - t_start
            full = venv.curriculum_level >= 1.0  # only these compete, and only these are kept
            curve.append({"timesteps": n, "wall_s": wall, "curriculum": venv.curriculum_level,
                          **{k: res[k] for k in ("mean_tracking_error_true", "success_rate",
                                                 "failure_rate")}, "configs": res["configs"]})
            if full and cfg.eval.keep_checkpoints:
                curve[-1]["checkpoint"] = kept_checkpoint(n)
                self.model.save(out / curve[-1]["checkpoint"])
            (out / "curve.json").write_text(json.dumps(curve, indent=1))  # readable while training
            self.logger.record("eval/mean_tracking_error_true", res["mean_tracking_error_true"])
            self.logger.record("eval/success_rate", res["success_rate"])
            self.bar.set_postfix(err=f"{res['mean_tracking_error_true']:.3f}",
                                 ok=f"{res['success_rate']:.2f}")
            better = checkpoint_rank(res["success_rate"], res["mean_tracking_error_true"]) > \
                checkpoint_rank(best.get("success", -1.0), best["error"])
            if full and better:
                best.update(error=res["mean_tracking_error_true"], success=res["success_rate"],
                            timesteps=n)
                self.model.save(out / "best_model.zip")

        def _on_rollout_start(self) -> None:
            torch.set_num_threads(cfg.torch_threads)

        def _on_rollout_end(self) -> None:  # the update that follows runs on large batches
            torch.set_num_threads(cfg.update_threads or cfg.torch_threads)

        def _on_training_end(self) -> None:
            self.bar.close()
            torch.set_num_threads(cfg.torch_threads)

    monitor = Monitor()
    model.learn(cfg.timesteps, callback=monitor, tb_log_name=cfg.algo,
                reset_num_timesteps=not cfg.resume)
    wall = time.perf_counter() - t_start
    model.save(out / "model.zip")
    monitor._evaluate(model.num_timesteps)  # the final policy on the same evaluation set
    if not np.isfinite(best["error"]):
        # (only checkpoints at the curriculum's full ranges compete for the best)
        print(f"coni-gym train: no best_model.zip in {out}: the curriculum never reached its "
              f"full ranges (level {venv.curriculum_level:.2f}; with curriculum.pace: steps it "
              f"does at curriculum.until of timesteps, {cfg.curriculum.until} x "
              f"{cfg.timesteps}); model.zip is the final policy", file=sys.stderr)
    summary = {"algo": cfg.algo, "task": cfg.task, "seed": cfg.seed,
               "timesteps": int(model.num_timesteps), "wall_time_s": wall,
               "steps_per_s": model.num_timesteps / wall,
               "best": best if np.isfinite(best["error"]) else None, "final": curve[-1]}
    (out / "curve.json").write_text(json.dumps(curve, indent=1))
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    plot_curve(curve, out / "curve.png", f"{cfg.algo.upper()} on {cfg.task}")
    venv.close()
    return summary


def plot_curve(curve: list[dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    wall = [c["wall_s"] / 60 for c in curve]
    ax.plot(wall, [c["mean_tracking_error_true"] for c in curve], "o-",
            label="mean true tracking error (eval set)")
    ax.set_xlabel("training wall time [min]")
    ax.set_ylabel("error [m]")
    ax.set_yscale("log")
    ax2 = ax.twinx()
    ax2.plot(wall, [c["success_rate"] for c in curve], "s--", color="C1", label="success rate")
    ax2.set_ylim(-0.05, 1.05)
    ax2.set_ylabel("success rate")
    ax.set_title(title)
    lines = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax.legend(lines, [h.get_label() for h in lines], fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
