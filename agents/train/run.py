"""The run lifecycle: :func:`train`, validation and the best model, checkpoints,
resume, atomic files and ``meta.json`` (part of :mod:`ride_env_agents.train`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import os
import pickle
import platform
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import ride_env_agents.train.sb3 as sb3
from ride_env._io import atomic_write_bytes, atomic_write_json, atomic_write_text
from ride_env.config import ConfigError
from ride_env.envs.scenarios import VALIDATION_SEED_BASE, validation_scenarios
from ride_env_agents.train.checks import METRICS, OFF_POLICY, ON_POLICY
from ride_env_agents.train.config import TrainConfig
from ride_env_agents.train.sb3 import (
    _load_vecnormalize,
    _model_bytes,
    _sb3_kwargs,
    _wrap,
    evaluate_on_validation,
)

if TYPE_CHECKING:
    from ride_env_agents.constrained import StrokeConstraint


def _resume_seed(seed: int, n_envs: int, steps: int) -> int:
    """Seed of the training envs and torch after resuming at ``steps`` (below the
    validation seeds, deterministic in (seed, steps))."""
    state = np.random.SeedSequence([seed, steps]).generate_state(1, np.uint64)[0]
    return int(state % np.uint64(VALIDATION_SEED_BASE - n_envs))


def _ckpt_dirs(out: Path) -> list[Path]:
    """Complete checkpoints (with state.json), oldest first."""
    root = out / "checkpoints"
    if not root.is_dir():
        return []
    dirs = [d for d in root.glob("step_*") if (d / "state.json").is_file()]
    return sorted(dirs, key=lambda d: int(d.name.split("_")[1]))


def _config_diff(a: Mapping[str, Any], b: Mapping[str, Any], prefix: str = "") -> list[str]:
    out = []
    for key in sorted(set(a) | set(b)):
        p = f"{prefix}{key}"
        if p in ("timesteps", "checkpoint_freq_steps", "eval.freq_steps"):
            continue
        va, vb = a.get(key), b.get(key)
        if isinstance(va, Mapping) and isinstance(vb, Mapping):
            out += _config_diff(va, vb, p + ".")
        elif va != vb:
            out.append(f"{p}: checkpoint {va!r}, now {vb!r}")
    return out


def _versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    import ride_env

    return {"ride_env": ride_env.__version__, "stable_baselines3": stable_baselines3.__version__,
            "torch": torch.__version__, "gymnasium": gymnasium.__version__,
            "numpy": np.__version__, "python": platform.python_version()}


def _git_commit() -> str | None:
    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).resolve().parent,
                           capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return (r.stdout.strip() or None) if r.returncode == 0 else None


def _has_policy_files(algo: str) -> bool:
    """Whether ``algo``'s models have the pickle-free shipped format
    (:data:`ride_env_agents.policies.POLICY_CLASSES`: PPO, SAC, TD3 and sb3-contrib's TQC and
    RecurrentPPO)."""
    from ride_env_agents.policies import POLICY_CLASSES

    return any(a == algo for a, _ in POLICY_CLASSES)


def _rank(m: Mapping[str, Any], limit: float | None = None) -> tuple[bool, float]:
    """Model selection: within the stroke rule first (``limit``, default the benchmark's
    :data:`ride_env_agents.evaluation.STROKE_EXCEEDANCE_LIMIT`), then the target."""
    from ride_env_agents.evaluation import STROKE_EXCEEDANCE_LIMIT

    lim = STROKE_EXCEEDANCE_LIMIT if limit is None else limit
    return (m.get("exceedance", 0.0) > lim, m["target"])


class _Run:
    """State of one training session (validation history, best model, checkpoints)."""

    def __init__(self, cfg: TrainConfig, out: Path, progress: bool,
                 budget_s: float | None = None) -> None:
        self.cfg, self.out, self.show_progress = cfg, out, progress
        #: the wall-clock budget of the whole run (s, resumed sessions included), or None
        self.budget_s = budget_s
        #: why learning stopped: "timesteps", "budget" (set when training ends)
        self.stopped_by: str | None = None
        self.task = cfg.make_task()
        self.evaluations: list[dict[str, Any]] = []
        self.best: dict[str, Any] | None = None
        self.wall_before_s = 0.0
        self.t0 = time.perf_counter()
        self.start_steps = 0
        self.resumed_from: int | None = None
        self.last_eval = -1
        self.last_ckpt = -1
        self.bar: Any = None
        self.constraint: StrokeConstraint | None = None
        self._reference: dict[str, Any] | bool | None = False  # False: not looked up yet
        if cfg.constraint is not None:
            from ride_env_agents.constrained import StrokeConstraint

            self.constraint = StrokeConstraint(cfg.constraint)

    # ---------------------------------------------------------------- validation
    def reference(self) -> dict[str, Any] | None:
        """The validation episodes' ceiling (``agents/oracle/validation``), looked up once;
        None when none is cached for exactly these episodes and this task's physics."""
        if self._reference is False:
            from ride_env_agents.oracle import ceiling_reference, validation_cache_dir

            self._reference = ceiling_reference(
                self.task, validation_scenarios(self.cfg.eval.episodes, self.task),
                validation_cache_dir())
        return self._reference  # type: ignore[return-value]

    def evaluate(self, model: Any, steps: int) -> dict[str, Any]:
        vecnorm = model.get_vec_normalize_env()
        m = evaluate_on_validation(model, vecnorm, self.task, self.cfg.eval.episodes,
                                   residual=self.cfg.residual, reference=self.reference())
        rec = {"steps": int(steps), "wall_clock_s": self.wall_clock_s(), **m}
        if self.constraint is not None:
            rec["constraint_lambda"] = self.constraint.value
        self.evaluations.append(rec)
        self.last_eval = steps
        lim = self.cfg.eval.exceedance_limit
        if self.best is None or _rank(m, lim) < _rank(self.best, lim):
            self.best = dict(rec)
            self._save_best(model, vecnorm, rec)
        logger = getattr(model, "_logger", None)  # set by learn()
        if logger is not None:
            for k in (*METRICS, "return", "target", "exceedance", "score"):
                if k in m:
                    logger.record(f"eval/{k}", m[k])
            logger.record("eval/best_target", self.best["target"])
            logger.dump(steps)
        self.write_evaluations()
        if self.bar is not None:
            self.bar.set_postfix_str(f"{self.task.target_metric} {m['target']:.4f} "
                                     f"(best {self.best['target']:.4f})", refresh=False)
        return rec

    def _save_best(self, model: Any, vecnorm: Any, rec: Mapping[str, Any]) -> None:
        """Replace best/ by a complete new one (write best.new/, then swap directories)."""
        new, best, old = self.out / "best.new", self.out / "best", self.out / "best.old"
        shutil.rmtree(new, ignore_errors=True)
        atomic_write_bytes(new / "model.zip", _model_bytes(model))
        atomic_write_bytes(new / "vecnormalize.pkl", pickle.dumps(vecnorm))
        if _has_policy_files(self.cfg.algo):
            from ride_env_agents.policies import save_policy_files  # the pickle-free format

            save_policy_files(new, model.policy, vecnorm, algo=self.cfg.algo,
                              env_kwargs=self.cfg.env_kwargs, residual=self.cfg.residual)
        atomic_write_json(new / "metrics.json", rec)
        if best.exists():
            shutil.rmtree(old, ignore_errors=True)
            best.rename(old)
        new.rename(best)
        shutil.rmtree(old, ignore_errors=True)

    def write_evaluations(self) -> None:
        ev = self.evaluations
        scen = validation_scenarios(self.cfg.eval.episodes, self.task)
        atomic_write_json(self.out / "evaluations.json", {
            "env_id": self.cfg.env_id, "algo": self.cfg.algo,
            "target_metric": self.task.target_metric,
            "episodes": self.cfg.eval.episodes, "seeds": [scen[0][0], scen[-1][0]],
            "steps": [e["steps"] for e in ev],
            "wall_clock_s": [e["wall_clock_s"] for e in ev],
            "budget_s": self.budget_s,
            "metrics": {k: [e.get(k) for e in ev] for k in (*METRICS, "return",
                                                             "exceedance", "score")},
            "score_reference": (None if not self._reference
                                else self._reference["cache"]),  # type: ignore[index]
            "best": self.best,
            **({"constraint": self.constraint_record()} if self.constraint else {}),
        })

    def constraint_record(self) -> dict[str, Any]:
        """The constraint's settings, λ now and its update history (steps, mean training
        cost since the previous update, λ after the update)."""
        assert self.constraint is not None
        st = self.constraint.state()
        return {**self.constraint.config.to_dict(), "lambda": st["lambda"],
                "updates": st["history"]}

    # ---------------------------------------------------------------- checkpoints
    def wall_clock_s(self) -> float:
        """The run's wall clock (s): this session's since its start plus what the resumed
        checkpoint had recorded (time after that checkpoint was lost with the work done)."""
        return self.wall_before_s + time.perf_counter() - self.t0

    def budget_spent(self) -> bool:
        """Whether the wall-clock budget (if any) is used up."""
        return self.budget_s is not None and self.wall_clock_s() >= self.budget_s

    def checkpoint(self, model: Any, steps: int, reason: str = "periodic") -> Path:
        d = self.out / "checkpoints" / f"step_{steps:012d}"
        atomic_write_bytes(d / "model.zip", _model_bytes(model))
        atomic_write_bytes(d / "vecnormalize.pkl", pickle.dumps(model.get_vec_normalize_env()))
        if self.cfg.algo in OFF_POLICY:
            buf = io.BytesIO()
            model.save_replay_buffer(buf)
            atomic_write_bytes(d / "replay_buffer.pkl", buf.getvalue())
        self.write_state(d, steps, reason)
        self.last_ckpt = steps
        for old in _ckpt_dirs(self.out)[:-1]:  # only the latest keeps its (large) buffer
            (old / "replay_buffer.pkl").unlink(missing_ok=True)
        return d

    def write_state(self, d: Path, steps: int, reason: str) -> None:
        """The checkpoint's state.json (written last: it marks the checkpoint complete)."""
        atomic_write_json(d / "state.json", {
            "num_timesteps": int(steps), "reason": reason, "config": self.cfg.to_dict(),
            "evaluations": self.evaluations, "best": self.best,
            "wall_clock_s": self.wall_clock_s(), "replay_buffer": self.cfg.algo in OFF_POLICY,
            "ride_env_version": _versions()["ride_env"],
            **({"constraint": self.constraint.state()} if self.constraint else {}),
        })

    def restore(self, ckpt: Path) -> dict[str, Any]:
        state = json.loads((ckpt / "state.json").read_text())
        now = json.loads(json.dumps(self.cfg.to_dict()))
        diff = _config_diff(state["config"], now)
        if diff:
            raise ConfigError(f"resume: the config differs from the checkpoint's in {ckpt}: "
                              + "; ".join(diff) + f". Resume with the run's own config "
                              f"({self.out / 'train_config.yaml'}) or start a new --out")
        self.evaluations = list(state["evaluations"])
        self.best = state["best"]
        best_file = self.out / "best" / "metrics.json"
        if best_file.is_file():  # best/ may hold a model validated after the checkpoint
            self.best = json.loads(best_file.read_text())
        self.wall_before_s = float(state["wall_clock_s"])
        self.resumed_from = self.start_steps = int(state["num_timesteps"])
        self.last_eval = self.evaluations[-1]["steps"] if self.evaluations else -1
        self.last_ckpt = self.start_steps
        if self.constraint is not None:  # the config check above guarantees its presence
            self.constraint.load_state(state["constraint"])
        return state


def _recover_best(out: Path) -> None:
    """Complete an interrupted swap of best/ (see :meth:`_Run._save_best`)."""
    best, new, old = out / "best", out / "best.new", out / "best.old"
    if not (best / "metrics.json").is_file():
        shutil.rmtree(best, ignore_errors=True)
        for cand in (new, old):
            if (cand / "metrics.json").is_file():
                cand.rename(best)
                break
    shutil.rmtree(new, ignore_errors=True)
    shutil.rmtree(old, ignore_errors=True)


def _callback(run: _Run) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    cfg = run.cfg

    class _Hooks(BaseCallback):
        """Progress bar, validation and checkpoints, on every vectorised step."""

        def _on_step(self) -> bool:
            if run.budget_spent():
                run.stopped_by = "budget"
                return False  # SB3 ends learn() (PPO: the partial rollout is not trained on)
            n = self.num_timesteps
            if run.bar is not None:
                run.bar.update(n - run.bar.n)
            f = cfg.eval.freq_steps
            if f and n // f > max(run.last_eval, 0) // f:
                run.evaluate(self.model, n)
            f = cfg.checkpoint_freq_steps
            if f and n // f > max(run.last_ckpt, 0) // f:
                run.checkpoint(self.model, n)
            return True

    return _Hooks()


def _command(cfg: TrainConfig, out: Path, budget_s: float | None = None) -> str:
    args = ["ride-env", "train", "--algo", cfg.algo, "--env", cfg.env_id, "--config",
            str(out / "train_config.yaml"), "--timesteps", str(cfg.timesteps), "--seed",
            str(cfg.seed), "--out", str(out)]
    if budget_s is not None:
        args += ["--budget-s", f"{budget_s:g}"]
    return shlex.join(args)


def planned_steps(cfg: TrainConfig, start_steps: int = 0) -> int:
    """The environment steps a run will really make (the progress bar's total): SB3
    collects whole rollouts, so PPO ends at the first multiple of ``n_envs × n_steps`` at or
    above ``timesteps`` (counted from ``start_steps`` when resumed), SAC and TD3 at the
    first multiple of ``n_envs × train_freq``."""
    remaining = cfg.timesteps - int(start_steps)
    if remaining <= 0:
        return int(start_steps)
    if cfg.algo in ON_POLICY:
        default = 2048 if cfg.algo == "ppo" else 128
        chunk = int(cfg.hyperparams.get("n_steps", default)) * cfg.n_envs
    else:  # train_freq env steps per collection (an episode count: unknown, per step)
        tf = cfg.hyperparams.get("train_freq", 1)
        per = tf if isinstance(tf, int) else (int(tf[0]) if str(tf[1]) == "step" else 1)
        chunk = max(per, 1) * cfg.n_envs
    return int(start_steps) + -(-remaining // chunk) * chunk

#: The lock file of a run folder (:func:`run_lock`).
LOCK_FILE = ".train.lock"


@contextlib.contextmanager
def run_lock(out: Path) -> Iterator[None]:
    """Hold an exclusive lock on the run folder ``out`` (``fcntl.flock`` on
    ``out/.train.lock``, which records the holder's pid) while a run writes into it; a
    second run on the same folder is refused (``ValueError``) instead of mixing its files
    with the first. The operating system drops the lock when its process ends, however it
    ends, so a stale lock file never blocks. (No lock where ``fcntl`` is missing.)"""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    path = out / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise ValueError(f"{out} is in use by another training run (pid {holder}); wait "
                             "for it to end or choose another output directory") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


def train(config: TrainConfig, out_dir: str | Path, *, timesteps: int | None = None,
          seed: int | None = None, resume: bool = False, progress: bool = True,
          budget_s: float | None = None) -> Path:
    """Train ``config`` into ``out_dir`` holding its lock (:func:`run_lock`); see
    :func:`_train` (``resume=True`` on a folder without a complete checkpoint is refused:
    there is nothing to resume).

    ``budget_s``: a wall-clock budget (s) for the whole run. Training stops at the first
    vectorised step at which the run's wall clock (``evaluations.json``'s ``wall_clock_s``:
    setup, training, validations and checkpoints; a resumed run starts from the clock its
    checkpoint recorded) reaches it, or at ``timesteps``, whichever comes first; the final
    validation and checkpoint follow (they take seconds, beyond the budget). ``meta.json``
    records ``budget_s`` and ``stopped_by`` (``budget`` or ``timesteps``). A resumed run
    whose budget is spent trains no further."""
    if budget_s is not None and not (isinstance(budget_s, int | float) and not isinstance(
            budget_s, bool) and math.isfinite(budget_s) and budget_s > 0):
        raise ValueError(f"budget_s={budget_s!r} is not allowed; a number of seconds > 0 "
                         "(or None: no budget)")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out):
        if resume and not _ckpt_dirs(out):
            raise ValueError(f"{out}: nothing to resume (no complete checkpoint under "
                             f"{out / 'checkpoints'}); start the run without --resume "
                             "(resume=False)")
        return _train(config, out, timesteps=timesteps, seed=seed, resume=resume,
                      progress=progress, budget_s=budget_s)


def _train(config: TrainConfig, out_dir: str | Path, *, timesteps: int | None = None,
           seed: int | None = None, resume: bool = False, progress: bool = True,
           budget_s: float | None = None) -> Path:
    """Train ``config`` (with ``timesteps`` / ``seed`` overriding its own) into ``out_dir``.

    Returns ``out_dir``. The shipped artefact ``out_dir/model.zip`` + ``vecnormalize.pkl`` is
    the model with the best mean validation target metric; the model at the end of
    training is ``last_model.zip`` + ``last_vecnormalize.pkl`` (layout, validation and
    resume semantics: see the module docstring). ``resume=True`` continues from the latest
    complete checkpoint in ``out_dir`` (refused by :func:`train` if there is none); without it an
    ``out_dir`` that already holds a run is an error. Ctrl-C writes a checkpoint and
    re-raises ``KeyboardInterrupt``.
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize
    from tqdm import tqdm

    from ride_env.envs.sb3 import RideSB3VecEnv

    torch.set_num_threads(1)
    changes = {k: v for k, v in (("timesteps", timesteps), ("seed", seed)) if v is not None}
    cfg = dataclasses.replace(config, **changes) if changes else config
    out = Path(out_dir)
    ckpts = _ckpt_dirs(out) if resume else []
    if not resume and any((out / n).exists() for n in ("checkpoints", "best", "model.zip",
                                                       "evaluations.json", "meta.json")):
        raise ValueError(f"{out} already holds a training run; resume it with --resume "
                         "(resume=True) or choose another output directory")
    out.mkdir(parents=True, exist_ok=True)
    _recover_best(out)
    run = _Run(cfg, out, progress, budget_s)
    if ckpts:
        run.restore(ckpts[-1])  # first: a mismatching config must not touch the run
    atomic_write_text(out / "train_config.yaml", cfg.to_yaml())

    cls = sb3._algo_class(cfg.algo)  # looked up at call time: a spy may replace it
    tb = str(out / "tensorboard")
    if ckpts:
        ckpt = ckpts[-1]
        env_seed = _resume_seed(cfg.seed, cfg.n_envs, run.start_steps)
        venv = _wrap(RideSB3VecEnv(cfg.n_envs, run.task, seed=env_seed), cfg, run.constraint)
        vecnorm = _load_vecnormalize(ckpt / "vecnormalize.pkl", venv)
        _, _, device = _sb3_kwargs(cfg, venv.action_space.shape[0])
        model = cls.load(ckpt / "model.zip", env=vecnorm, device=device, tensorboard_log=tb,
                         print_system_info=False)
        model.set_random_seed(env_seed)
        if cfg.algo in OFF_POLICY:
            buf = ckpt / "replay_buffer.pkl"
            if buf.is_file():
                model.load_replay_buffer(buf)
            else:  # pragma: no cover - only after manual deletion
                print(f"warning: {buf} is missing; continuing with an empty replay buffer",
                      file=sys.stderr)
    else:
        venv = _wrap(RideSB3VecEnv(cfg.n_envs, run.task, seed=cfg.seed), cfg, run.constraint)
        n = cfg.normalize
        vecnorm = VecNormalize(venv, training=True, norm_obs=n.norm_obs,
                               norm_reward=n.norm_reward, clip_obs=n.clip_obs, gamma=n.gamma)
        hp, pk, device = _sb3_kwargs(cfg, venv.action_space.shape[0])
        model = cls(cfg.policy, vecnorm, policy_kwargs=pk or None, tensorboard_log=tb,
                    seed=cfg.seed, verbose=0, device=device, **hp)

    remaining = cfg.timesteps - run.start_steps
    run.bar = tqdm(total=planned_steps(cfg, run.start_steps), initial=run.start_steps,
                   unit="step",
                   desc=f"{cfg.algo} {cfg.env}", disable=not progress, dynamic_ncols=True,
                   smoothing=0.05)
    t_learn = time.perf_counter()
    try:
        if remaining > 0 and not run.budget_spent():
            # a fresh run logs to tensorboard/<ALGO>_1; a resumed one continues its latest
            callbacks = [_callback(run)]
            if run.constraint is not None:
                from ride_env_agents.constrained import lagrange_callback

                callbacks.append(lagrange_callback(run.constraint))
            model.learn(remaining, callback=callbacks, reset_num_timesteps=not ckpts,
                        tb_log_name=cfg.algo.upper())
    except KeyboardInterrupt:
        run.bar.close()
        d = run.checkpoint(model, model.num_timesteps, reason="interrupted")
        print(f"\ninterrupted at step {model.num_timesteps}; checkpoint {d}; continue with "
              f"--resume", file=sys.stderr)
        raise
    finally:
        run.bar.close()
    learn_s = time.perf_counter() - t_learn
    stopped_at_s = run.wall_clock_s()
    steps = int(model.num_timesteps)
    if run.stopped_by is None:
        run.stopped_by = "budget" if (run.budget_spent() and steps < cfg.timesteps) \
            else "timesteps"
    evaluated = run.last_eval != steps
    if evaluated:
        run.evaluate(model, steps)
    if run.last_ckpt != steps:
        run.checkpoint(model, steps, reason="final")
    elif evaluated or run.constraint is not None:
        # the checkpoint at this step predates the final validation or multiplier update
        run.write_state(out / "checkpoints" / f"step_{steps:012d}", steps, "final")
    if run.constraint is not None and not evaluated:
        run.write_evaluations()  # with the multiplier updates after the last validation
    final = next(e for e in reversed(run.evaluations) if e["steps"] == steps)

    atomic_write_bytes(out / "last_model.zip", _model_bytes(model))
    atomic_write_bytes(out / "last_vecnormalize.pkl", pickle.dumps(model.get_vec_normalize_env()))
    atomic_write_bytes(out / "model.zip", (out / "best" / "model.zip").read_bytes())
    atomic_write_bytes(out / "vecnormalize.pkl", (out / "best" / "vecnormalize.pkl").read_bytes())
    from ride_env_agents.policies import POLICY_FILES, save_policy_files

    if not _has_policy_files(cfg.algo):
        pass  # an algorithm without the format: the SB3 zip only (model.zip, best/model.zip)
    elif all((out / "best" / f).is_file() for f in POLICY_FILES):
        for f in POLICY_FILES:
            atomic_write_bytes(out / f, (out / "best" / f).read_bytes())
    else:  # best/ of a run resumed from before the pickle-free format: write them now
        best_model = cls.load(out / "best" / "model.zip", device="cpu")  # the run's own
        save_policy_files(out, best_model.policy,
                          pickle.loads((out / "best" / "vecnormalize.pkl").read_bytes()),
                          algo=cfg.algo, env_kwargs=cfg.env_kwargs, residual=cfg.residual)
    atomic_write_text(out / "train_config.yaml", cfg.to_yaml())
    trained = steps - run.start_steps
    atomic_write_json(out / "meta.json", {
        "algo": cfg.algo, "env_id": cfg.env_id, "seed": cfg.seed,
        "timesteps": steps, "target_timesteps": cfg.timesteps,
        "timesteps_this_run": trained, "resumed_from_steps": run.resumed_from,
        "wall_clock_s": run.wall_clock_s(),
        "wall_clock_s_this_run": time.perf_counter() - run.t0,
        "budget_s": budget_s, "stopped_by": run.stopped_by,
        "stopped_at_wall_clock_s": stopped_at_s,
        "steps_per_s": trained / learn_s if trained > 0 and learn_s > 0 else None,
        "versions": _versions(), "git_commit": _git_commit(),
        "command": _command(cfg, out, budget_s), "argv": list(sys.argv),
        "target_metric": run.task.target_metric,
        "shipped_model": "best validation model (policy.json, policy.safetensors, "
                         "vecnormalize.json; for --resume also model.zip, vecnormalize.pkl: "
                         "trusted files only); the last is last_model.zip, "
                         "last_vecnormalize.pkl",
        "validation": {"episodes": cfg.eval.episodes,
                       "final": final, "best": run.best},
        **({"constraint": run.constraint_record()} if run.constraint else {}),
    })
    return out
