"""Training of learned damper policies: PPO, SAC and TD3 (Stable-Baselines3), TQC and
RecurrentPPO (sb3-contrib) on the ride tasks.

The package, one job per module (every name is importable from ``ride_env_agents.train`` itself):

* :mod:`ride_env_agents.train.checks`: the checker language and the allowed SB3 arguments
  (:data:`HYPERPARAMS`, :data:`POLICY_KWARGS`);
* :mod:`ride_env_agents.train.config`: :class:`TrainConfig`, its strict loading and YAML form;
* :mod:`ride_env_agents.train.sb3`: Stable-Baselines3 glue (algorithm classes, constructor
  arguments, VecNormalize, validation of a model, :func:`load_run`);
* :mod:`ride_env_agents.train.run`: the run lifecycle (:func:`train`: validation, best model,
  checkpoints, resume, ``meta.json``);
* :mod:`ride_env_agents.train.zoo`: the rl-zoo3 export (PPO, SAC, TD3, TQC, RecurrentPPO);
* :mod:`ride_env_agents.train.leaderboard` (and ``leaderboard_plots``): the RL leaderboard,
  rows of ``ride-env train`` runs under one wall-clock budget and their report (its names
  are imported from that module, not from this package).

Configuration
-------------
A :class:`TrainConfig` is one resolved run (one algorithm, one task). The shipped files
``configs/train/<Task>.yaml`` hold every algorithm of a task: top-level keys apply to all,
``algos.<algo>`` holds what is specific to one, and ``algo`` is the default::

    env: SeatDamper                  # task name or id (ride_env/SeatDamper-v0)
    algo: ppo                        # the default of --algo
    seed: 0
    env_kwargs: {full_state: true}   # RideTask field changes (make_task)
    normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0}   # VecNormalize
    eval: {freq_steps: 100000, episodes: 30}
    checkpoint_freq_steps: 100000
    policy: MlpPolicy
    algos:
      ppo:
        n_envs: 16
        timesteps: 2000000
        policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
        hyperparams: {learning_rate: 3.0e-4, n_steps: 512, batch_size: 1024, ...}
      sac: {...}

A mapping in a section (``hyperparams``, ``normalize``, ...) is merged key by key into the
top-level one. Loading is strict: an unknown key, a wrong type or an out-of-range value
raises :class:`~ride_env.config.ConfigError` (a ``ValueError``) naming the file, the key
path, the value and what is allowed. ``hyperparams`` go to the SB3 constructor
(``learning_rate`` and, for PPO, ``clip_range`` may be ``lin_<v>``: a linear decay from v
to 0); TD3's ``action_noise_std`` becomes a ``NormalActionNoise``. ``normalize.gamma``
defaults to ``hyperparams.gamma``. A resolved config (``train_config.yaml`` of a run) is
the same format without ``algos``.

An optional ``constraint`` block (:class:`ride_env_agents.constrained.ConstraintConfig`) poses the
benchmark's stroke rule as a constraint::

    constraint: {exceedance_limit: 0.004, lambda_init: 0.0, lambda_lr: 0.05,
                 lambda_max: 10.0, cost_scale: 100.0, update_freq_steps: null}

The reward becomes r − λ·cost_scale·c (c: the step's largest fraction over the dampers of
physics samples beyond the usable stroke; the wrapper sits inside ``VecNormalize``), and
λ follows dual ascent on the mean cost after every PPO rollout (SAC/TD3: every
``update_freq_steps``, null resolving to 16384). λ is logged (``constraint/lambda``,
``constraint/cost``), recorded with every validation and in ``evaluations.json`` and
``meta.json`` (``constraint.updates``), and kept in every checkpoint's ``state.json``.

Training
--------
:func:`train` trains on the batched :class:`~ride_env.envs.sb3.RideSB3VecEnv` (training
seeds ``seed .. seed + n_envs - 1``) inside ``VecNormalize``, evaluates every
``eval.freq_steps`` on the **validation** roads (:func:`~ride_env.envs.validation_scenarios`,
never the held-out evaluation roads) and keeps the model with the lowest mean target
metric of the task (``task.target_metric``: ``a_wz_m_s2`` for SeatDamper, ``a_v_m_s2``
otherwise) among those within the benchmark's stroke rule (no damper beyond its usable
stroke more than 0.5 % of the time; any model within it ranks before every model beyond
it). Output directory::

    out_dir/
      policy.json, policy.safetensors,       the shipped artefact: the BEST validation model
        vecnormalize.json                    (ride_env_agents.policies' format, nothing pickled)
      model.zip, vecnormalize.pkl            the same model as SB3 zip + pickle (trusted
                                             files only: load_run, fine-tuning)
      last_model.zip, last_vecnormalize.pkl  the model at the end of training
      best/                                  the same files as above, metrics.json
      checkpoints/step_<N>/                  model.zip, vecnormalize.pkl, replay_buffer.pkl
                                             (SAC/TD3, latest checkpoint only), state.json
      evaluations.json                       validation history: steps, metrics, best
      train_config.yaml                      the resolved config (effective algo, seed, steps)
      meta.json                              wall clock, steps/s, versions, command, metrics
      tensorboard/<ALGO>_1/                  SB3 scalars and eval/* (validation means)

Every file is written atomically; a checkpoint is complete once its ``state.json``
(written last) exists, and ``meta.json`` (written last) marks a finished run. Validation
and checkpoints happen at the first vectorised step at or past each multiple of their
frequency. PPO collects whole rollouts (``n_envs × n_steps``), so it may end up to one
rollout past ``timesteps`` (SB3's behaviour); the steps reached are in ``meta.json``.

Resuming
--------
An interrupted run (Ctrl-C writes a checkpoint first; a killed one has its latest
complete checkpoint) continues with ``resume=True`` (``ride-env train ... --resume``): the
model, the VecNormalize statistics, the replay buffer (SAC/TD3), the validation history
and the best model (and the constraint's λ) are restored, and training continues to the
target ``timesteps`` (which may be raised to extend a finished run; the final state is
always checkpointed).
The config must be the one of the checkpoint except ``timesteps``,
``checkpoint_freq_steps`` and ``eval.freq_steps``. Without a checkpoint a resumed run
starts afresh.

A resumed run is **not bit-identical** to an uninterrupted one: the training envs start
new episodes (the interrupted ones and a PPO rollout in progress are lost) from seeds
derived from (seed, checkpoint step), torch's generator is re-seeded from the same
derived seed, and SB3's episode statistics restart. It is reproducible: resuming from the
same checkpoint gives the same run.

Wall-clock budget
-----------------
``train(..., budget_s=S)`` (``ride-env train --budget-s S``) stops training at the first
vectorised step at which the run's wall clock reaches S seconds (the clock of
``evaluations.json``'s ``wall_clock_s``: setup, training, validations, checkpoints; a
resumed run starts from the clock its checkpoint recorded, so the time after that
checkpoint, lost with its work, is not counted), or at ``timesteps``, whichever comes
first. A validation started before the budget ran out is finished, and the final
validation and checkpoint follow; ``meta.json`` records ``budget_s``, ``stopped_by``
(``budget`` or ``timesteps``) and ``stopped_at_wall_clock_s``. A run resumed with a
spent budget trains no further; a larger budget extends it.

sb3-contrib
-----------
``tqc`` (TQC, off-policy like SAC: its replay buffer is checkpointed) and
``recurrent_ppo`` (RecurrentPPO with ``policy: MlpLstmPolicy``; validated by
:class:`RecurrentModelPolicy`, which carries the LSTM state through the episode; no
residual) are written in the pickle-free policy format too (:mod:`ride_env_agents.policies`:
``policy.json``, ``policy.safetensors``, ``vecnormalize.json`` beside the SB3 zip), read by
:func:`ride_env_agents.policies.load_policy` and evaluated like the other policies (the
recurrent one with its LSTM states carried per member of the batch).
"""

from __future__ import annotations

from ride_env_agents.train.checks import (
    _ACT,
    _DEVICE,
    _FIXED_TASK_FIELDS,
    _GAMMA,
    _LR,
    _OFF_COMMON,
    ACTIVATIONS,
    ALGOS,
    ALL_ALGOS,
    CONTRIB_ALGOS,
    HYPERPARAMS,
    METRICS,
    OFF_POLICY,
    ON_POLICY,
    POLICIES,
    POLICY_KWARGS,
    POLICY_OF_ALGO,
    RECURRENT,
    Checker,
    _as_number,
    _auto_or,
    _bad,
    _bool,
    _check_keys,
    _choice,
    _float,
    _hint,
    _int,
    _net_arch,
    _optional,
    _schedule,
)
from ride_env_agents.train.config import (
    _DEFAULTS,
    _EVAL_CHECKS,
    _MAPPING_FIELDS,
    _NORMALIZE_CHECKS,
    _SECTION_KEYS,
    _TOP_KEYS,
    CONSTRAINT_CHECKS,
    EvalConfig,
    NormalizeConfig,
    TrainConfig,
    _check_env_kwargs,
    _check_fields,
    _dump_yaml,
    _Dumper,
    _list_representer,
    _merge,
    _plain,
    _str_representer,
    _task_changes,
    default_config_path,
    load_train_config,
    task_name,
)
from ride_env_agents.train.run import (
    _callback,
    _ckpt_dirs,
    _command,
    _config_diff,
    _git_commit,
    _has_policy_files,
    _rank,
    _recover_best,
    _resume_seed,
    _Run,
    _versions,
    planned_steps,
    train,
)
from ride_env_agents.train.sb3 import (
    LinearDecay,
    RecurrentModelPolicy,
    _algo_class,
    _build_model_policy,
    _load_vecnormalize,
    _model_bytes,
    _sb3_kwargs,
    _wrap,
    evaluate_on_validation,
    is_recurrent,
    load_run,
)
from ride_env_agents.train.zoo import (
    _py,
    _zoo_entry,
    rl_zoo3_hyperparams,
    rl_zoo3_yaml,
)

__all__ = [
    "ACTIVATIONS",
    "ALGOS",
    "ALL_ALGOS",
    "CONTRIB_ALGOS",
    "METRICS",
    "EvalConfig",
    "LinearDecay",
    "NormalizeConfig",
    "RecurrentModelPolicy",
    "TrainConfig",
    "default_config_path",
    "evaluate_on_validation",
    "is_recurrent",
    "load_run",
    "load_train_config",
    "rl_zoo3_hyperparams",
    "rl_zoo3_yaml",
    "task_name",
    "train",
]

