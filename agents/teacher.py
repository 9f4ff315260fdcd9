"""Teacher data at scale: clairvoyant-oracle episodes for imitation, chunk by chunk, on a
Dask cluster (``ride-env oracle-data``, issue 25).

The episodes are :func:`ride_env_agents.imitation.imitation_scenarios` (training seeds,
roads x loads cycled, speeds drawn over the task's range). They are cut into chunks of
``chunk`` episodes; each chunk is one task of the engine, optimised by
:func:`ride_env_agents.oracle.compute_oracle` and written to **one file**::

    <out>/<Task>_<first seed>_<key[:12]>.npz

where the key (:func:`chunk_key`) is the sha256 of everything that determines the file:
the oracle's cache key of the chunk (:func:`ride_env_agents.oracle.cache_key`: the task's
physics, every resolved value of the vehicle's config, the chunk's seeds and options,
floats canonicalised, so it is the same on every platform), the oracle settings
(:class:`OracleSettings`), the stored information and :data:`FORMAT_VERSION`. A file is
written atomically (a temporary file in the same folder, then ``os.replace``), so a file
that exists is complete: a re-run skips every chunk whose file holds its key, a killed
driver resumes where it stopped, and a chunk whose worker was killed is rescheduled by
the Dask scheduler on another worker (a task survives ``distributed.scheduler.allowed-failures``
= 3 worker deaths by default) while the nanny restarts the killed worker; a chunk that
raises is retried ``retries`` times (``Client.submit(retries=)``).

The file holds the fields of ``scripts/oracle_training_data.py``'s chunks (actions float32
(n, steps, n_act), seeds int64, options as JSON, the replayed per-episode target metric
``oracle`` and of the start ``init`` and of the passive vehicle ``passive``, the replayed
stroke ``exceedance``, ``wall_s``, ``maxiter``, ``margin``), so
:func:`ride_env_agents.imitation.load_oracle_chunks` reads both, plus ``key``, ``format``,
``settings`` (JSON), ``information`` and, with ``information="sensors"``, ``observations``
float32 (n, steps, obs_dim): the ``-v1`` sensor observation (``full_state=False``,
``observation_version=1``, as the students read it) the student
sees before each command, logged along the oracle's replay
(:func:`ride_env_agents.imitation.record_observations`, through
:func:`ride_env_agents.evaluation.rollout`, which sets the sensor noise: none today).
The oracle's physics does not depend on the observation; ``full_state`` stores nothing
more (a student re-records its observations by replaying the actions, as
``scripts/train_imitation.py`` does).

Older chunk files of ``scripts/oracle_training_data.py`` (``<Task>_<first seed>.npz``, no
key) are *adopted* as finished when their seeds, options and ``maxiter`` are the chunk's
and the settings are unpreconditioned (they do not record the init family, the penalty or
the retries: they were made with that script's defaults, the init ``adaptive_iso_lqr``,
penalty 100, 3 retries); any other file of the task in the
folder that holds one of the chunk's seeds is an error (the folder would hold an episode
twice).

Engines: ``address=None`` and ``workers >= 1`` start a Dask ``LocalCluster`` of ``workers``
processes (one thread each; ``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``,
``MKL_NUM_THREADS`` and ``NUMBA_NUM_THREADS`` = 1 in the workers); ``address="tcp://host:port"``
joins a running scheduler (its workers need this package installed and ``out`` on a shared
file system); ``workers=0``, or Dask not installed, runs the chunks in this process, one
after the other (the same files).
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ride_env._io import atomic_write_bytes
from ride_env.envs.tasks import RideTask, make_task

__all__ = [
    "ADDRESS_SCHEMES",
    "FORMAT_VERSION",
    "INFORMATION",
    "Chunk",
    "OracleSettings",
    "TeacherReport",
    "check_address",
    "chunk_key",
    "compute_chunk",
    "local_cluster",
    "plan_chunks",
    "run_teacher",
    "settings_from_args",
    "worker_environment",
]

#: version of the chunk files' content (enters every key)
FORMAT_VERSION = "teacher-v1"
#: what is stored beside the actions for the student
INFORMATION = ("full_state", "sensors")
#: environment of a worker process: one thread per BLAS / OpenMP / numba pool
_WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               "NUMBA_NUM_THREADS": "1"}


def worker_environment() -> dict[str, str]:
    """The environment variables set in every local worker (one thread each)."""
    return dict(_WORKER_ENV)


@dataclass(frozen=True)
class OracleSettings:
    """How each episode's oracle is computed (:func:`ride_env_agents.oracle.compute_oracle`).

    Attributes:
        init: controller families to start from (the best per episode is kept).
        maxiter: L-BFGS-B iterations.
        margin: the stroke penalty starts at this fraction of each usable stroke.
        penalty: weight of the stroke penalty.
        max_retries: re-optimisations of episodes that break the stroke rule.
        precondition: scale each damper's commands by its gradient's size
            (:func:`ride_env_agents.oracle.optimize_episodes`): the fast oracle, as good
            after 150 iterations as the unscaled one after 300 (docs/BENCHMARKS.md,
            issue 25).

    The defaults are the fast oracle of ``ride-env oracle-data``;
    ``OracleSettings(maxiter=300, precondition=False)`` are the settings of the 60-episode
    data of ``scripts/oracle_training_data.py`` (``data/oracle_train/``).
    """

    init: tuple[str, ...] = ("adaptive_iso_lqr",)
    maxiter: int = 150
    margin: float = 0.9
    penalty: float = 100.0
    max_retries: int = 3
    precondition: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "init", tuple(str(f) for f in self.init))
        if int(self.maxiter) < 0:
            raise ValueError(f"maxiter must be >= 0, got {self.maxiter!r}")
        if not 0.0 < float(self.margin) <= 1.0:
            raise ValueError(f"margin must lie in (0, 1], got {self.margin!r}")
        if not float(self.penalty) >= 0.0:
            raise ValueError(f"penalty must be >= 0, got {self.penalty!r}")
        if int(self.max_retries) < 0:
            raise ValueError(f"max_retries must be >= 0, got {self.max_retries!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"init": list(self.init), "maxiter": int(self.maxiter),
                "margin": float(self.margin), "penalty": float(self.penalty),
                "max_retries": int(self.max_retries), "precondition": bool(self.precondition)}


def chunk_key(task: RideTask, scenarios: Sequence[tuple[int, Mapping[str, Any]]],
              settings: OracleSettings, information: str = "full_state") -> str:
    """sha256 (hex) of what determines a chunk's file: :data:`FORMAT_VERSION`, the oracle's
    :func:`~ride_env_agents.oracle.cache_key` of the task and the chunk's scenarios, the
    settings and the stored information."""
    from ride_env_agents.oracle import _canonical, cache_key

    if information not in INFORMATION:
        raise ValueError(f"information must be one of {', '.join(INFORMATION)}, got "
                         f"{information!r}")
    fields = {"format": FORMAT_VERSION, "oracle": cache_key(task, scenarios),
              "settings": settings.to_dict(), "information": information}
    blob = json.dumps(_canonical(fields), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=True)
    return hashlib.sha256(blob.encode("ascii")).hexdigest()


@dataclass(frozen=True)
class Chunk:
    """One engine task: episodes of a task and the file they go to."""

    task: RideTask
    scenarios: tuple[tuple[int, Mapping[str, Any]], ...]
    settings: OracleSettings
    information: str
    key: str
    path: Path

    @property
    def seeds(self) -> list[int]:
        """The chunk's episode seeds."""
        return [int(s) for s, _ in self.scenarios]


@dataclass
class TeacherReport:
    """What :func:`run_teacher` did.

    Attributes:
        files: every chunk file of the run (finished ones included), in episode order.
        computed: chunk files computed by this run.
        skipped: chunk files found finished (``adopted``: older files among them).
        episodes_computed: episodes of the computed chunks.
        wall_s: wall-clock time of the run (s).
        engine: ``"local"`` (a LocalCluster), ``"address"`` or ``"in-process"``.
        workers: number of workers used (1 in-process).
    """

    files: list[Path]
    computed: list[Path]
    skipped: list[Path]
    adopted: list[Path]
    episodes_computed: int
    wall_s: float
    engine: str
    workers: int

    @property
    def episodes_per_s(self) -> float:
        """Computed episodes per second of wall clock."""
        return self.episodes_computed / self.wall_s if self.wall_s > 0 else 0.0


# ---------------------------------------------------------------------- the worker side
def _file_key(path: Path) -> str | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            return str(z["key"]) if "key" in z else None
    except (OSError, ValueError, KeyError):
        return None


def compute_chunk(chunk: Chunk, log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Compute a chunk's oracle episodes and write its file atomically (the worker's task).

    A file that already holds the chunk's key (a retry after a lost result, or another
    worker) is left alone. Returns a summary: ``path``, ``episodes``, ``wall_s``,
    ``computed`` (False when the file was there), the means of ``passive``, ``init`` and
    ``oracle`` and the largest ``exceedance``.
    """
    from ride_env_agents.oracle import compute_oracle

    path = Path(chunk.path)
    if path.exists() and _file_key(path) == chunk.key:
        return {"path": str(path), "episodes": len(chunk.scenarios), "computed": False,
                "wall_s": 0.0}
    scen = [(int(s), dict(o)) for s, o in chunk.scenarios]
    st = chunk.settings
    t0 = time.perf_counter()
    res = compute_oracle(chunk.task, scen, init=st.init, maxiter=st.maxiter, margin=st.margin,
                         penalty=st.penalty, max_retries=st.max_retries, log=log,
                         precondition=st.precondition)
    actions = np.asarray(res["actions"], dtype=np.float32)
    fields: dict[str, Any] = {
        "actions": actions, "seeds": np.array([s for s, _ in scen], dtype=np.int64),
        "options": np.array(json.dumps([o for _, o in scen])),
        "passive": res["passive"], "init": res["init"], "oracle": res["oracle"],
        "exceedance": res["exceedance"], "maxiter": np.array(st.maxiter),
        "margin": np.array(st.margin), "key": np.array(chunk.key),
        "format": np.array(FORMAT_VERSION), "settings": np.array(json.dumps(st.to_dict())),
        "information": np.array(chunk.information),
        "init_family": np.array(json.dumps(list(res["init_family"]))),
        "iterations": np.array(int(res["iterations"]))}
    if chunk.information == "sensors":
        from ride_env_agents.imitation import record_observations

        data = record_observations(chunk.task, actions, scen, full_state=False)
        fields["observations"] = data.obs.astype(np.float32)
    wall = time.perf_counter() - t0
    fields["wall_s"] = np.array(wall)
    buf = io.BytesIO()
    np.savez_compressed(buf, **fields)
    atomic_write_bytes(path, buf.getvalue())
    return {"path": str(path), "episodes": len(scen), "computed": True, "wall_s": wall,
            "passive": float(np.mean(res["passive"])), "init": float(np.mean(res["init"])),
            "oracle": float(np.mean(res["oracle"])),
            "exceedance": float(np.max(res["exceedance"]))}


# ---------------------------------------------------------------------- the driver side
def plan_chunks(task: RideTask | str, n_episodes: int, out: str | Path, *, chunk: int = 10,
                seed_base: int = 20_000, settings: OracleSettings | None = None,
                information: str = "full_state", vehicles: str | None = None
                ) -> tuple[list[Chunk], list[Path], list[Path]]:
    """The chunks of a run and which of them are finished.

    Returns (pending chunks, finished files, adopted older files); every chunk's file is
    either pending or finished. Raises ValueError when a file of the task in ``out``
    holds one of a chunk's seeds but not its key (and is no adoptable older file).

    ``vehicles``: a fleet (a name of :data:`ride_env.fleet.NAMED_FLEETS`, e.g. ``fleet_train``):
    episode i runs on vehicle i mod n (``options["vehicle"]``), and the fleet's vehicles
    enter every chunk's key (through :func:`ride_env_agents.oracle.cache_key`).
    """
    from ride_env_agents.imitation import imitation_scenarios

    task = make_task(task) if isinstance(task, str) else task
    if int(n_episodes) < 1:
        raise ValueError(f"episodes must be >= 1, got {n_episodes!r}")
    if int(chunk) < 1:
        raise ValueError(f"chunk must be >= 1, got {chunk!r}")
    if information not in INFORMATION:
        raise ValueError(f"information must be one of {', '.join(INFORMATION)}, got "
                         f"{information!r}")
    settings = settings or OracleSettings()
    out = Path(out)
    scen = imitation_scenarios(int(n_episodes), task, seed_base=int(seed_base))
    if vehicles:  # a fleet (ride_env.fleet): episode i on vehicle i mod n; the key holds them
        from ride_env.envs.tasks import resolve_vehicles

        task = make_task(task, vehicles=vehicles)
        n_v = len(resolve_vehicles(task))
        scen = [(s, {**o, "vehicle": i % n_v}) for i, (s, o) in enumerate(scen)]
    # what the folder holds already: seeds per file of this task
    held: dict[Path, tuple[list[int], str | None]] = {}
    if out.is_dir():
        for p in sorted(out.glob(f"{task.name}_*.npz")):
            try:
                with np.load(p, allow_pickle=False) as z:
                    held[p] = ([int(s) for s in z["seeds"]],
                               str(z["key"]) if "key" in z else None)
            except (OSError, ValueError, KeyError) as exc:
                raise ValueError(f"{p}: not a readable oracle chunk ({exc}); move it away"
                                 ) from None
    pending: list[Chunk] = []
    done: list[Path] = []
    adopted: list[Path] = []
    for i0 in range(0, len(scen), int(chunk)):
        part = tuple(scen[i0:i0 + int(chunk)])
        key = chunk_key(task, part, settings, information)
        path = out / f"{task.name}_{part[0][0]}_{key[:12]}.npz"
        c = Chunk(task, part, settings, information, key, path)
        seeds = set(c.seeds)
        if path in held and held[path][1] == key:
            done.append(path)
            continue
        clash = [p for p, (s, _) in held.items() if seeds & set(s)]
        if not clash:
            pending.append(c)
            continue
        legacy = out / f"{task.name}_{part[0][0]}.npz"
        if clash == [legacy] and _adoptable(legacy, part, settings, information):
            done.append(legacy)
            adopted.append(legacy)
            continue
        raise ValueError(f"{clash[0]} holds episodes (seeds) of the chunk {c.seeds[0]}.. "
                         f"computed with other settings or chunking (its key is not "
                         f"{key[:12]}...): write to another --out, or move that file away")
    return pending, done, adopted


def _adoptable(path: Path, part: Sequence[tuple[int, Mapping[str, Any]]],
               settings: OracleSettings, information: str) -> bool:
    """An older file (no key) with exactly the chunk's seeds, options and maxiter."""
    if information != "full_state" or settings.precondition:
        return False
    with np.load(path, allow_pickle=False) as z:
        if "key" in z:
            return False
        seeds = [int(s) for s in z["seeds"]]
        opts = json.loads(str(z["options"]))
        maxiter = int(z["maxiter"]) if "maxiter" in z else None
        margin = float(z["margin"]) if "margin" in z else settings.margin
    return (seeds == [int(s) for s, _ in part] and opts == [dict(o) for _, o in part]
            and maxiter == settings.maxiter and margin == settings.margin)


def local_cluster(n_workers: int, **kwargs: Any) -> Any:
    """A Dask ``LocalCluster`` of ``n_workers`` processes with one thread each (and one-thread
    BLAS, OpenMP and numba pools: :func:`worker_environment`), dashboard off."""
    from distributed import LocalCluster

    opts: dict[str, Any] = {"n_workers": int(n_workers), "threads_per_worker": 1,
                            "processes": True, "dashboard_address": None,
                            "env": worker_environment()}
    opts.update(kwargs)
    return LocalCluster(**opts)


#: Schemes of a Dask scheduler address (``distributed``'s comm backends).
ADDRESS_SCHEMES = ("tcp", "tls", "inproc", "ws", "wss", "ucx")


def check_address(address: str, what: str = "--address") -> str:
    """``address`` if it is a Dask scheduler address (``scheme://host:port``, a scheme of
    :data:`ADDRESS_SCHEMES`, port 1–65535) and ``distributed`` is installed; else a
    ValueError naming ``what``, the value and what is allowed. Nothing is contacted."""
    from ride_env._io import short_repr

    scheme, sep, rest = str(address).partition("://")
    host, _, port = rest.rpartition(":")
    ok = (sep and scheme in ADDRESS_SCHEMES and host and port.isdigit()
          and 1 <= int(port) <= 65535) or (scheme == "inproc" and sep and rest)
    if not ok:
        raise ValueError(f"{what} {short_repr(address)} is not a Dask scheduler address; "
                         f"allowed: scheme://host:port with scheme one of "
                         f"{', '.join(ADDRESS_SCHEMES)} (e.g. tcp://10.0.0.5:8786)")
    if not _have_distributed():
        raise ValueError(f"{what} needs Dask distributed: pip install 'ride_env[cluster]'")
    return str(address)


def _have_distributed() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def run_teacher(task: RideTask | str, n_episodes: int, out: str | Path, *, chunk: int = 10,
                seed_base: int = 20_000, settings: OracleSettings | None = None,
                information: str = "full_state", workers: int = 2,
                address: str | None = None, client: Any = None, retries: int = 3,
                vehicles: str | None = None, progress: bool = True,
                log: Callable[[str], None] | None = None) -> TeacherReport:
    """Compute the teacher data of ``n_episodes`` training episodes into ``out``.

    Args:
        task: the task (its physics; a preview task shares the files' content with the task
            of the same vehicle, but the files are named after this one).
        n_episodes, chunk, seed_base: the episodes
            (:func:`~ride_env_agents.imitation.imitation_scenarios`) and their chunking.
        settings: the oracle's settings (default :class:`OracleSettings`).
        information: ``"full_state"`` (the actions) or ``"sensors"`` (and the sensor
            observations).
        workers: local worker processes (0: in this process, no Dask).
        address: a Dask scheduler to join (``tcp://host:port``) instead.
        client: a ``distributed.Client`` to use (overrides ``workers`` and ``address``).
        retries: times a chunk that raised is retried (a chunk whose worker died is
            rescheduled by the scheduler whatever this is).
        progress: a tqdm bar (episodes, episodes/s, ETA).
        log: where one line per finished chunk goes (default print).

    One driver per ``out`` at a time: a run removes the temporary files of its pending
    chunks that an interrupted run left behind.
    """
    say = log or (lambda s: print(s, flush=True))
    t0 = time.perf_counter()
    task = make_task(task) if isinstance(task, str) else task
    pending, done, adopted = plan_chunks(task, n_episodes, out, chunk=chunk,
                                         seed_base=seed_base, settings=settings,
                                         information=information, vehicles=vehicles)
    Path(out).mkdir(parents=True, exist_ok=True)
    # an earlier run killed while writing a chunk leaves its hidden temporary file
    # (``atomic_write_bytes``: ``.<chunk>.npz.<random>.tmp``); the chunk is pending again
    stale = [t for c in pending for t in Path(out).glob(f".{c.path.name}.*.tmp")]
    for t in stale:
        t.unlink(missing_ok=True)
    if stale:
        say(f"removed {len(stale)} temporary file(s) of interrupted chunk writes in {out}")
    order = {c.path: c.seeds[0] for c in pending}
    n_done = int(n_episodes) - sum(len(c.scenarios) for c in pending)
    if done:
        say(f"{len(done)} chunk file(s) in {out} finished already ({n_done} episodes); "
            f"{len(pending)} to compute")
    computed: list[Path] = []
    engine, n_workers = "in-process", 1
    bar = None
    if progress and pending:
        from tqdm.auto import tqdm

        bar = tqdm(total=int(n_episodes), initial=n_done, unit="ep", smoothing=0.1,
                   desc=f"{task.name} oracle", dynamic_ncols=True)

    def finished(summary: Mapping[str, Any]) -> None:
        if summary.get("computed"):
            computed.append(Path(summary["path"]))
            say(f"{summary['path']}: passive {summary['passive']:.4f} init "
                f"{summary['init']:.4f} oracle {summary['oracle']:.4f} exceedance max "
                f"{summary['exceedance']:.4f} ({summary['wall_s']:.1f} s)")
        if bar is not None:
            bar.update(int(summary["episodes"]))

    try:
        if pending and (client is not None or address is not None
                        or (workers > 0 and _have_distributed())):
            engine, n_workers = _run_dask(pending, finished, workers=workers, address=address,
                                          client=client, retries=retries)
        else:
            if pending and workers > 1:
                say("distributed (Dask) is not installed: the chunks run in this process "
                    "(pip install 'ride_env[cluster]' for workers)")
            for c in pending:
                finished(compute_chunk(c))
    finally:
        if bar is not None:
            bar.close()
    files = sorted(done + [c.path for c in pending],
                   key=lambda p: order.get(p, _first_seed(p)))
    done_set = set(done)
    return TeacherReport(files=files, computed=sorted(computed, key=lambda p: order[p]),
                         skipped=[p for p in files if p in done_set], adopted=adopted,
                         episodes_computed=sum(len(c.scenarios) for c in pending
                                               if c.path in set(computed)),
                         wall_s=time.perf_counter() - t0, engine=engine, workers=n_workers)


def _first_seed(path: Path) -> int:
    with np.load(path, allow_pickle=False) as z:
        return int(z["seeds"][0])


def _run_dask(pending: Sequence[Chunk], finished: Callable[[Mapping[str, Any]], None], *,
              workers: int, address: str | None, client: Any, retries: int
              ) -> tuple[str, int]:
    from distributed import Client, as_completed

    own_cluster = own_client = None
    try:
        if client is not None:
            engine = "client"
        elif address is not None:
            client = own_client = Client(address)
            engine = "address"
        else:
            own_cluster = local_cluster(workers)
            client = own_client = Client(own_cluster)
            engine = "local"
        n_workers = len(client.scheduler_info().get("workers", {})) or int(workers)
        futures = [client.submit(compute_chunk, c, key=f"oracle-chunk-{c.key}", pure=False,
                                 retries=int(retries)) for c in pending]
        for fut in as_completed(futures):
            finished(fut.result())
        return engine, n_workers
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()


def settings_from_args(init: str | Sequence[str], maxiter: int, margin: float,
                       penalty: float = 100.0, max_retries: int = 3,
                       precondition: bool = True) -> OracleSettings:
    """:class:`OracleSettings` from command-line values (``init`` comma-separated)."""
    fams = [f.strip() for f in init.split(",")] if isinstance(init, str) else list(init)
    return OracleSettings(init=tuple(f for f in fams if f), maxiter=int(maxiter),
                          margin=float(margin), penalty=float(penalty),
                          max_retries=int(max_retries), precondition=bool(precondition))

