"""Make every image the docs show, from the package and the committed results, into docs/images/.

    python scripts/make_figures.py [--only NAME ...] [--out docs/images]

========================  =====================================================================
image                     what it is (the page that shows it)
========================  =====================================================================
episode.gif               LipmPush-v2, the best constant action, a viscous box it walks on
                          behind, one frame per env step (README, environment)
obstacle_kinds.png        the four obstacle kinds as the side camera sees them at the touch
                          (environment)
v3_obstacle_kinds.png     v3's eight kinds likewise, at the paper's gait (v3)
paper/fig*.png            ``lipm-push reproduce``'s figures like the paper's Figs. 7, 9-12 (paper)
v2_success_by_kind.png    success per policy and obstacle kind over results/v2-evaluation (v2)
v2_decision.png           the analytic controller and the best constant on one viscous box to be
                          stopped for, over time (v2)
========================  =====================================================================

The episodes shown are chosen from results/v2-evaluation/episodes.csv by the rules of
:data:`CHOICES`, so the images can be made again and say which scenario they show. Rendering is
headless (``MUJOCO_GL`` is chosen as the environment does, egl or osmesa).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
from collections.abc import Callable
from pathlib import Path

import imageio.v3 as iio
import numpy as np
from PIL import Image

from lipm_push_env.envs.registration import make
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS, V2_KINDS, Scenario
from lipm_push_env.experiments import baselines, plotting, report, reproduce
from lipm_push_env.experiments.episodes import run_episode
from lipm_push_env.experiments.results import EpisodeResult

ROOT = Path(__file__).resolve().parents[1]
IMAGES = ROOT / "docs" / "images"
EVALUATION = ROOT / "results" / "v2-evaluation" / "episodes.csv"
ENV_ID = "LipmPush-v2"
GIF_SIZE = (480, 360)
"""Width, height of the animation's frames [pixels]."""
GIF_SECONDS = 6.0
"""The animation's length at most [s]: one frame per env step (0.1 s), played in real time."""
GIF_COLOURS = 96
"""Colours of the animation's palette."""
KINDS_SIZE = (640, 480)
"""Width, height of each obstacle kind's render [pixels] (shown at half size in the mosaic)."""


def evaluation_results(path: Path = EVALUATION) -> list[EpisodeResult]:
    """The committed evaluation's episodes (``lipm-push eval``'s episodes.csv) as results."""
    types = {f.name: f.type for f in dataclasses.fields(EpisodeResult)}
    parse: dict[str, Callable[[str], object]] = {"int": int, "float": float, "bool": lambda text: text == "True", "str": str}
    with open(path, newline="", encoding="utf-8") as handle:
        return [EpisodeResult(**{key: parse[types[key]](value) for key, value in row.items()}) for row in csv.DictReader(handle)]


CHOICES = {
    "walk_on": ("viscous", {"constant": "pushed_through"}),
    "decision": ("viscous", {"analytic": "collided", "constant": "stopped"}, "stop"),
}
"""The episodes shown: (obstacle kind, outcome of each named policy[, demand]); the first
scenario of the evaluation set that matches is taken."""


def chosen(results: list[EpisodeResult], name: str) -> EpisodeResult:
    """The first episode of ``results`` (of the first policy named in ``CHOICES[name]``) whose
    scenario matches that choice."""
    kind, outcomes, *demand = CHOICES[name]
    by_scenario: dict[int, dict[str, EpisodeResult]] = {}
    for result in results:
        by_scenario.setdefault(result.scenario_id, {})[result.policy] = result
    for scenario_id in sorted(by_scenario):
        episodes = by_scenario[scenario_id]
        first = episodes[next(iter(outcomes))]
        if first.obstacle_kind == kind and all(episodes[p].outcome == o for p, o in outcomes.items()) and first.demand in (demand or [first.demand]):
            return first
    raise ValueError(f"no scenario of {EVALUATION} matches {name!r}: {CHOICES[name]}")


def constant_action() -> np.ndarray:
    """The best constant action of LipmPush-v2, as shipped."""
    return np.asarray(baselines.shipped("constant", ENV_ID)["action"], dtype=np.float32)


def episode_gif(results: list[EpisodeResult], path: Path) -> Path:
    """The best constant on the first viscous box of the evaluation set that it walks on behind."""
    episode = chosen(results, "walk_on")
    env = make(ENV_ID, render_mode="rgb_array", width=GIF_SIZE[0], height=GIF_SIZE[1])
    action = constant_action()
    env.reset(seed=episode.seed, options=episode.scenario.as_options())
    frames = [env.render()]
    done = False
    while not done and len(frames) * env.unwrapped.dt < GIF_SECONDS:
        _, _, terminated, truncated, _ = env.step(action)
        frames.append(env.render())
        done = terminated or truncated
    env.close()
    # One palette for every frame, from frames over the whole episode, without dithering: the
    # moving checker floor dithered costs three times the bytes.
    palette = Image.fromarray(np.concatenate(frames[:: len(frames) // 4], axis=1)).quantize(GIF_COLOURS, Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(frame).quantize(palette=palette, dither=Image.Dither.NONE) for frame in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 * env.unwrapped.dt), loop=0, optimize=True)
    return path


def obstacle_kinds(path: Path, env_id: str = ENV_ID, kinds: tuple[str, ...] = V2_KINDS, columns: int = 2,
                   options: dict | None = None) -> Path:
    """The kinds side by side in a mosaic of ``columns``, each as the camera sees it a few steps
    into the same episode (the zero action), the obstacle placed for a touch halfway through a
    step (``options`` added to the reset's)."""
    env = make(env_id, render_mode="rgb_array", width=KINDS_SIZE[0], height=KINDS_SIZE[1])
    tiles = []
    for kind in kinds:
        env.reset(seed=0, options={**Scenario(obstacle_kind=kind).as_options(), **(options or {})})
        for _ in range(5):
            env.step(np.zeros(env.action_space.shape, np.float32))
        tiles.append(env.render()[::2, ::2])
    env.close()
    rows = [np.concatenate(tiles[i : i + columns], axis=1) for i in range(0, len(tiles), columns)]
    iio.imwrite(path, np.concatenate(rows, axis=0), optimize=True)
    return path


def paper_figures(folder: Path) -> list[Path]:
    """``lipm-push reproduce``'s figures, its default experiment."""
    folder.mkdir(parents=True, exist_ok=True)
    _, runs = reproduce.reproduce()
    return reproduce.write_figures(runs, folder)


def v2_success_by_kind(results: list[EpisodeResult], path: Path) -> Path:
    """The evaluation report's bar chart of success by kind, over the committed v2 evaluation."""
    return report.success_by_kind_figure(results, path)


def v2_decision(results: list[EpisodeResult], path: Path) -> Path:
    """The analytic controller (give-way threshold 5 mm) and the best constant (40 mm) replayed on
    the first viscous box to be stopped for that the first collides with and the second stops at."""
    episode = chosen(results, "decision")
    runs = {
        policy: run_episode(policy, episode.scenario, episode.seed, record_trajectory=True, env_id=ENV_ID).trajectory
        for policy in ("analytic", "constant")
    }
    fig = plotting.figure(9, 6.5)
    travel, gap, speed = fig.subplots(3, 1, sharex=True)
    for (policy, trajectory), colour in zip(runs.items(), ("tab:red", "tab:blue")):
        t = trajectory["t_s"] - trajectory["contact_time_s"]
        after = t >= 0
        label = f"{policy} ({CHOICES['decision'][1][policy]})"
        box = trajectory["obstacle_x_m"]
        travel.plot(t[after], 1000 * (box[after] - box[after][0]), color=colour, label=label)
        gap.plot(t, box - trajectory["base_x_m"], color=colour, label=label)
        speed.plot(t, trajectory["cog_v_m_s"], color=colour, label=label)
        for ax, series in ((gap, box - trajectory["base_x_m"]), (speed, trajectory["cog_v_m_s"])):
            ax.plot(t[-1], series[-1], "x" if policy == "analytic" else "o", color=colour, ms=8)
    for threshold, policy in ((5, "analytic"), (40, "constant")):
        travel.axhline(threshold, color="gray", ls=":", lw=1)
        travel.annotate(f"{policy}'s give-way threshold, {threshold} mm", (0.02, threshold), xycoords=("axes fraction", "data"),
                        va="bottom", fontsize=8, color="gray")
    travel.set_ylabel("box pushed since\nthe touch [mm]")
    gap.set_ylabel("box face - base [m]")
    speed.set_ylabel("COG speed [m/s]")
    speed.set_xlabel("time since the touch [s]")
    for ax in (travel, gap, speed):
        ax.axvline(0, color="k", lw=0.5)
    travel.legend(loc="upper right", fontsize=8)
    fig.suptitle(
        f"LipmPush-v2, scenario {episode.scenario_id}: a viscous box to be stopped for "
        f"({episode.obstacle_mass_kg:.0f} kg, {episode.damping_n_s_m:.0f} N s/m)", fontsize=10,
    )
    return plotting.save(fig, path, 110)


MAKERS = {
    "episode": lambda results, out: [episode_gif(results, out / "episode.gif")],
    "obstacle_kinds": lambda results, out: [obstacle_kinds(out / "obstacle_kinds.png")],
    "v3_obstacle_kinds": lambda results, out: [obstacle_kinds(
        out / "v3_obstacle_kinds.png", "LipmPush-v3", OBSTACLE_KINDS, 4, {"stride_m": 0.1, "step_period_s": 1.0},
    )],
    "paper": lambda results, out: paper_figures(out / "paper"),
    "v2_success_by_kind": lambda results, out: [v2_success_by_kind(results, out / "v2_success_by_kind.png")],
    "v2_decision": lambda results, out: [v2_decision(results, out / "v2_decision.png")],
}
"""Each image's name (``--only``) -> what writes it into a folder, from the evaluation's results."""


def make_all(out: Path = IMAGES, only: set[str] | None = None) -> list[Path]:
    """Write every image (or those named in ``only``) into ``out``; return their paths."""
    unknown = sorted((only or set()) - set(MAKERS))
    if unknown:
        raise SystemExit(f"make_figures: unknown image(s) {unknown}; the images are {sorted(MAKERS)}")
    out.mkdir(parents=True, exist_ok=True)
    results = evaluation_results()
    return [path for name, maker in MAKERS.items() if not only or name in only for path in maker(results, out)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--only", nargs="+", choices=sorted(MAKERS), help="make only these images")
    parser.add_argument("--out", type=Path, default=IMAGES, help="where to write them (default docs/images)")
    args = parser.parse_args(argv)
    for path in make_all(args.out, set(args.only) if args.only else None):
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
