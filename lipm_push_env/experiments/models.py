"""Trained models from any stable-baselines3 save: the model file, its VecNormalize statistics, its algorithm and the env it was trained on.

:func:`find_model` reads what ``lipm-push eval --model-dir`` (and :func:`~lipm_push_env.experiments.training.load_policy`) is given:

=============================  ===================================================================
a ``lipm-push train`` folder   ``model.zip``, ``vecnormalize.pkl``, ``run.json`` (env id and kwargs)
an rl-zoo3 run folder          ``<log>/<algo>/<env id>_<n>/``: ``<env id>.zip``, and in ``<env id>/``
                               ``vecnormalize.pkl``, ``config.yml`` and ``args.yml`` (env id, algo,
                               env kwargs)
a path to a ``.zip``           any of the above's models (``best_model.zip``, a checkpoint
                               ``<prefix>_<N>_steps.zip`` with ``<prefix>_vecnormalize_<N>_steps.pkl``),
                               or a plain ``model.save(...)``
a folder with one ``.zip``     a plain save; ``vecnormalize.pkl`` or ``vec_normalize.pkl`` beside it
                               if the model was trained inside VecNormalize
=============================  ===================================================================

The statistics are found beside the model as listed (or given); a model without them sees raw
observations. The algorithm is the one the run recorded, else the one the zip's policy class
implies (PPO and A2C told apart by PPO's ``clip_range``; a DDPG save loads as TD3, its parent
class, which acts the same). rl-zoo3's YAML files are read with a safe loader that understands
the two Python tags zoo writes (``OrderedDict`` and tuples) and nothing else.
"""

from __future__ import annotations

import dataclasses
import json
import re
import zipfile
from pathlib import Path
from typing import Any

import yaml

ALGORITHMS = ("a2c", "ddpg", "ppo", "sac", "td3")
"""The stable-baselines3 algorithms a model may be loaded with (``--algo``): those with continuous actions."""

RUN_FILE = "run.json"
MODEL_FILE = "model.zip"
VECNORMALIZE_FILES = ("vecnormalize.pkl", "vec_normalize.pkl")
"""The names the statistics have beside a model: ``lipm-push train``'s and rl-zoo3's, and stable-baselines3's documentation's."""
ZOO_ARGS_FILE = "args.yml"
ZOO_CONFIG_FILE = "config.yml"
CHECKPOINT_DIR = "checkpoints"
_CHECKPOINT = re.compile(r"(?P<prefix>.+)_(?P<steps>\d+)_steps")
_POLICY_MODULES = {"stable_baselines3.sac.policies": "sac", "stable_baselines3.td3.policies": "td3"}


@dataclasses.dataclass(frozen=True)
class ModelSource:
    """A trained model's files and what its run recorded about it."""

    model_path: Path
    vecnormalize_path: Path | None
    """The observation statistics; None: the model sees raw observations."""
    algo: str
    """A name of :data:`ALGORITHMS`."""
    env_id: str | None = None
    """The env id the run recorded; None where nothing recorded it (a plain save)."""
    env_kwargs: dict[str, Any] | None = None
    """The ``gymnasium.make`` kwargs the run recorded; None where nothing recorded them."""
    record_path: Path | None = None
    """The file the env id, kwargs and algorithm were read from (``run.json`` or zoo's ``args.yml``)."""
    frame_stack: int = 1
    """Observations the model sees at once, stacked (the run's ``frame_stack``; 1 where nothing recorded it)."""
    env_wrapper: str | None = None
    """The wrapper its training envs had (``run.json``'s ``env_wrapper``, e.g. a privileged teacher's); None: none."""

    @property
    def files(self) -> tuple[Path, ...]:
        """The files that make the policy: the model and its statistics."""
        return (self.model_path,) + ((self.vecnormalize_path,) if self.vecnormalize_path else ())


class _ZooLoader(yaml.SafeLoader):
    """YAML's safe loader with the two Python tags rl-zoo3's ``yaml.dump`` writes: an OrderedDict
    (a list of key-value pairs) and a tuple."""


_ZooLoader.add_constructor(
    "tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
    lambda loader, node: dict(loader.construct_sequence(node, deep=True)[0]),
)
_ZooLoader.add_constructor("tag:yaml.org,2002:python/tuple", lambda loader, node: tuple(loader.construct_sequence(node, deep=True)))


def read_zoo_yaml(path: Path) -> dict[str, Any]:
    """An rl-zoo3 ``args.yml`` or ``config.yml`` as a dict; ValueError if it is something else."""
    try:
        document = yaml.load(path.read_text(encoding="utf-8"), Loader=_ZooLoader)  # noqa: S506 (a safe loader)
    except yaml.YAMLError as error:
        raise ValueError(f"cannot read {path}: {str(error).splitlines()[0]}") from None
    if not isinstance(document, dict):
        raise ValueError(f"{path} is not a mapping of rl-zoo3's settings")
    return document


def zoo_env_dir(run_dir: Path) -> Path | None:
    """The folder of an rl-zoo3 run that holds its ``args.yml`` (named after the env), or None."""
    found = sorted(path.parent for path in run_dir.glob(f"*/{ZOO_ARGS_FILE}"))
    return found[0] if len(found) == 1 else None


def _model_path(path: Path) -> Path:
    """The model file ``path`` names: itself if a file; in a folder ``model.zip``, zoo's final
    ``<env id>.zip``, or the folder's one ``.zip``."""
    if path.is_file():
        if path.suffix != ".zip":
            raise ValueError(f"{path} is not a stable-baselines3 model: a model is a .zip file")
        return path
    if not path.is_dir():
        raise ValueError(f"{path} does not exist")
    zoo = zoo_env_dir(path)
    candidates = [path / MODEL_FILE] + ([path / f"{zoo.name}.zip"] if zoo else [])
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    zips = sorted(p.name for p in path.glob("*.zip"))
    if len(zips) == 1:
        return path / zips[0]
    if zips:
        raise ValueError(f"{path} holds several models ({', '.join(zips)}): give the path of one")
    raise ValueError(
        f"{path} has no model: expected {MODEL_FILE} (lipm-push train), <env id>.zip (rl-zoo3) or another "
        "stable-baselines3 .zip"
    )


def _vecnormalize_path(model_path: Path) -> Path | None:
    """The statistics beside ``model_path`` (see the module docstring), or None."""
    folder = model_path.parent
    checkpoint = _CHECKPOINT.fullmatch(model_path.stem)
    names = [f"{checkpoint['prefix']}_vecnormalize_{checkpoint['steps']}_steps.pkl"] if checkpoint else []
    candidates = [folder / name for name in (*names, *VECNORMALIZE_FILES)]
    zoo = zoo_env_dir(folder)
    if zoo is not None:
        candidates.append(zoo / VECNORMALIZE_FILES[0])
    return next((candidate for candidate in candidates if candidate.is_file()), None)


def _zip_algo(model_path: Path) -> str:
    """The algorithm a stable-baselines3 zip's policy class implies."""
    try:
        with zipfile.ZipFile(model_path) as archive:
            data = json.loads(archive.read("data"))
        module = data["policy_class"]["__module__"]
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, TypeError):
        raise ValueError(f"{model_path} is not a stable-baselines3 model (no readable 'data' with a policy class)") from None
    if module == "stable_baselines3.common.policies":
        return "ppo" if "clip_range" in data else "a2c"
    if module in _POLICY_MODULES:
        return _POLICY_MODULES[module]
    raise ValueError(f"cannot tell which algorithm saved {model_path} (policy class from {module}): pass --algo, one of {', '.join(ALGORITHMS)}")


def _recorded(model_path: Path) -> dict[str, Any]:
    """What a run recorded beside ``model_path``: ``lipm-push train``'s ``run.json`` (in the folder,
    or its parent for a checkpoint), else rl-zoo3's ``args.yml`` and ``config.yml``; {} if neither."""
    folder = model_path.parent
    for run_file in (folder / RUN_FILE, *((folder.parent / RUN_FILE,) if folder.name == CHECKPOINT_DIR else ())):
        if run_file.is_file():
            record = json.loads(run_file.read_text(encoding="utf-8"))
            config = record["config"]
            return {
                "env_id": config["env_id"], "env_kwargs": config["env_kwargs"], "algo": config.get("algo", "ppo"),
                "record_path": run_file, "frame_stack": config.get("frame_stack", 1), "env_wrapper": record.get("env_wrapper"),
            }
    zoo = zoo_env_dir(folder)
    if zoo is None:
        return {}
    args = read_zoo_yaml(zoo / ZOO_ARGS_FILE)
    config_file = zoo / ZOO_CONFIG_FILE
    # As rl-zoo3's enjoy reads them: the entry's env_kwargs, replaced by the command line's where given.
    config = read_zoo_yaml(config_file) if config_file.is_file() else {}
    env_kwargs = config.get("env_kwargs") or {}
    if args.get("env_kwargs") is not None:
        env_kwargs = args["env_kwargs"]
    return {
        "env_id": args.get("env"), "env_kwargs": dict(env_kwargs), "algo": args.get("algo"), "record_path": zoo / ZOO_ARGS_FILE,
        "frame_stack": config.get("frame_stack") or 1,
    }


def find_model(path: str | Path, algo: str | None = None, vecnormalize: str | Path | None = None) -> ModelSource:
    """The model ``path`` names (see the module docstring), loaded with ``algo`` (default: the
    recorded or implied one) and the statistics ``vecnormalize`` (default: those found beside it).
    Anything that is not a model is a ValueError naming the path."""
    if algo is not None and algo not in ALGORITHMS:
        raise ValueError(f"algo must be one of {', '.join(ALGORITHMS)}, got {algo!r}")
    model_path = _model_path(Path(path))
    recorded = _recorded(model_path)
    if vecnormalize is not None and not Path(vecnormalize).is_file():
        raise ValueError(f"the statistics file {vecnormalize} does not exist")
    recorded_algo = recorded.pop("algo", None)
    chosen = algo or recorded_algo or _zip_algo(model_path)
    if chosen not in ALGORITHMS:
        raise ValueError(f"{recorded['record_path']} names the algorithm {chosen!r}; pass --algo, one of {', '.join(ALGORITHMS)}")
    return ModelSource(
        model_path=model_path,
        vecnormalize_path=Path(vecnormalize) if vecnormalize is not None else _vecnormalize_path(model_path),
        algo=chosen,
        **recorded,
    )


def model_files(path: str | Path) -> tuple[Path, ...]:
    """The files of the model ``path`` names (see :func:`find_model`): the model, and its statistics where found."""
    model_path = _model_path(Path(path))
    stats = _vecnormalize_path(model_path)
    return (model_path,) + ((stats,) if stats else ())


def algorithm_class(algo: str) -> type:
    """stable-baselines3's class of ``algo`` (a name of :data:`ALGORITHMS`)."""
    import stable_baselines3

    return getattr(stable_baselines3, algo.upper())
