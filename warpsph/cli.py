"""The ``warpsph`` command: list, show, run and render scenes.

Exit codes: 0 success, 1 a run that failed (non-finite values, a guard tripped), 2 usage or
input errors (reported on one line, before anything is written).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import os
import sys
import tempfile
import traceback
from pathlib import Path

from .config import ConfigError, Precision, RunOptions, apply_overrides, describe, validate

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2
        raise ConfigError(message)


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(prog="warpsph", description="SPH on NVIDIA Warp")
    p.add_argument("--version", action="version", version=f"warpsph {__version__}")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true",
                        help="show the full traceback of an input error")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="built-in scenes, one line each", parents=[common])
    show = sub.add_parser("show", help="parameters, defaults, units and stages of a scene",
                          parents=[common])
    show.add_argument("scene")
    show.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                      help="show the scene with this parameter changed (repeatable)")
    run = sub.add_parser("run", help="run a scene", parents=[common])
    run.add_argument("scene", help="built-in scene name or path of a scene script")
    run.add_argument("--out", type=Path, help="output directory (default runs/<scene>-<time>)")
    run.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                     help="override a scene parameter (repeatable)")
    run.add_argument("--device", default=os.environ.get("WARPSPH_DEVICE", "cpu"),
                     help="cpu or cuda:N (default: $WARPSPH_DEVICE, else cpu)")
    run.add_argument("--precision", choices=[p.value for p in Precision], default="float32")
    run.add_argument("--outputs", type=int, default=20,
                     help="frames/snapshots at K+1 evenly spaced times (default 20)")
    run.add_argument("--overwrite", action="store_true",
                     help="replace the outputs of an earlier warpsph run in --out")
    run.add_argument("--render", action="store_true",
                     help="render PNGs of every frame and a movie at the end")
    run.add_argument("--quiet", action="store_true", help="no progress, only the final summary")
    run.add_argument("--silent", action="store_true", help="nothing on stdout (errors still on stderr)")
    run.add_argument("--threads", type=int, help="CPU threads (default: every available core)")
    run.add_argument("--restart", type=Path, metavar="SNAPSHOT",
                     help="continue from a snapshot of an earlier run with the same parameters")
    render = sub.add_parser("render", help="render a run's frames off-screen to PNG",
                            parents=[common])
    render.add_argument("run_dir", type=Path)
    render.add_argument("--field", default="density")
    render.add_argument("--every", type=int, default=1, help="every K-th frame (and the last)")
    render.add_argument("--movie", action="store_true", help="also write an mp4 (or GIF)")
    plot = sub.add_parser("plot", help="the comparison plot of a finished run against its reference",
                          parents=[common])
    plot.add_argument("run_dir", type=Path)
    study = sub.add_parser("study", help="run a scene over several values of one parameter",
                           parents=[common])
    study.add_argument("scene")
    study.add_argument("--vary", required=True, metavar="NAME=V1,V2,...")
    study.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE")
    study.add_argument("--out", type=Path, help="output directory (default runs/study-<scene>-<time>)")
    study.add_argument("--precision", choices=[p.value for p in Precision], default="float32")
    study.add_argument("--device", default=os.environ.get("WARPSPH_DEVICE", "cpu"),
                       help="cpu or cuda:N (default: $WARPSPH_DEVICE, else cpu)")
    study.add_argument("--repeat", type=int, default=1, help="runs per value; median stepping time")
    study.add_argument("--overwrite", action="store_true")
    study.add_argument("--quiet", action="store_true")
    study.add_argument("--threads", type=int, help="CPU threads (default: every available core)")
    return p


def _scene_and_params(name: str, sets: list[str]):
    from .scene import load_scene

    scene = load_scene(name)
    params = scene.defaults()
    validate(params)
    return scene, apply_overrides(params, sets)


def cmd_list(args) -> int:
    from .scene import BUILTIN, load_scene

    width = max(len(name) for name in BUILTIN)
    for name in BUILTIN:
        print(f"{name:{width}s}  {load_scene(name).summary}")
    return EXIT_OK


#: what Warp's native code prints on a machine without the CUDA driver
CUDA_DRIVER_WARNING = "Could not find or load the NVIDIA CUDA driver"


@contextlib.contextmanager
def _native_stderr_without(text: str):
    """Run the block with the process's stderr (file descriptor 2, where native code writes)
    captured; afterwards pass on every captured line that does not contain ``text``."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as captured:
        os.dup2(captured.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            captured.seek(0)
            for line in captured.read().decode(errors="replace").splitlines(keepends=True):
                if text not in line:
                    sys.stderr.write(line)
            sys.stderr.flush()


def _init_warp(device: str = "cpu"):
    """Import and initialise Warp without its banner and module-load lines (imported lazily:
    ``warpsph list`` does not need it). Warp's warning that it found no CUDA driver is dropped
    when the CPU was asked for (it means nothing there) and kept when a GPU was."""
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    if device == "cpu":
        with _native_stderr_without(CUDA_DRIVER_WARNING):
            wp.init()
    else:
        wp.init()
    return wp


def cmd_show(args) -> int:
    from .particles import Model
    from .schemes import build_scheme

    scene, params = _scene_and_params(args.scene, args.sets)
    print(f"{scene.name}: {scene.summary}\n\nparameters (override with --set NAME=VALUE):")
    for name, value, unit, doc in describe(params):
        print(f"  {name:18s} {value:>14s}  {unit:16s} {doc}")
    setup = scene.build(params)
    model = Model(setup.physics.dim, len(setup.initial.m), Precision.FLOAT32, "cpu",
                  n_fluid=setup.initial.n_fluid)
    _init_warp()
    walls = model.n - model.n_moving
    where = "with these parameters" if args.sets else "at the defaults"
    print(f"\nparticles {where}: {model.n_moving} fluid" + (f", {walls} wall" if walls else ""))
    for box in setup.solids:
        print(f"solid {'wall' if box.wall else 'body'}: box {box.describe()}")
    print(f"\nscheme ({type(setup.physics).__name__}):")
    for k, line in enumerate(build_scheme(setup.physics, model, setup.solids).stage_lines(), 1):
        print(f"  {k}. {line}")
    return EXIT_OK


def _default_out(out: Path | None, name: str) -> Path:
    """``--out``, or ``runs/<name>-<time>``."""
    if out is None:
        return Path("runs") / f"{name}-{datetime.datetime.now().strftime('%Y%m%d-%H%M%S')}"
    return out


def cmd_run(args) -> int:
    scene, params = _scene_and_params(args.scene, args.sets)
    if args.outputs < 1:
        raise ConfigError(f"--outputs {args.outputs}: must be at least 1")
    if not (args.device == "cpu" or args.device.startswith("cuda")):
        raise ConfigError(f"--device {args.device}: expected cpu or cuda:N")
    setup = scene.build(params)  # cross-parameter checks happen here, before any output
    options = RunOptions(device=args.device, precision=Precision(args.precision),
                         outputs=args.outputs, quiet=args.quiet or args.silent,
                         threads=args.threads)
    wp = _init_warp(args.device)
    try:
        wp.get_device(args.device)
    except Exception:
        raise ConfigError(f"--device {args.device}: not available on this machine") from None
    from .parallel.comm import world
    from .runner import run_scene

    ranks = world()
    out = ranks.bcast(_default_out(args.out, scene.name))
    if not ranks.root:  # rank 0 speaks and writes for all
        args.silent, args.render = True, False
    result = run_scene(scene, params, options, out, setup=setup, restart=args.restart,
                       overwrite=args.overwrite)
    rep = result.report
    if not args.silent:
        print(f"{scene.name}: {result.status}, {rep['n_particles']} particles, {rep['steps']} steps, "
              f"stepping {rep['stepping_time_s']:.2f} s, set-up {rep['setup_time_s']:.2f} s -> {out}")
        for key, value in rep["errors"].items():
            if isinstance(value, float):
                print(f"  {key:28s} {value:.6g}")
    if not result.ok:
        if ranks.root:
            print(f"warpsph: error: {result.status}", file=sys.stderr)
        return EXIT_FAILED
    if hasattr(setup.reference, "plot") and ranks.root:
        from .plot import plot_run

        path = plot_run(out)
        if not args.silent:
            print(f"  comparison plot -> {path}")
    if args.render:
        _render(out, "density", 1, movie=True, quiet=args.silent)
    return EXIT_OK


def _render(run_dir: Path, field: str, every: int, movie: bool, quiet: bool) -> None:
    from .render import render_run, write_movie

    try:
        paths = render_run(run_dir, field=field, every=every)
    except KeyError as err:
        raise ConfigError(str(err.args[0])) from None
    if not quiet:
        print(f"  rendered {len(paths)} PNGs -> {paths[-1].parent}")
    if movie:
        path = write_movie(paths, run_dir / "render" / f"{field}")
        if not quiet:
            print(f"  movie -> {path}")


def cmd_render(args) -> int:
    if not (args.run_dir / "frames.pvd").is_file():
        raise ConfigError(f"{args.run_dir}: not a run directory (no frames.pvd)")
    if args.every < 1:
        raise ConfigError(f"--every {args.every}: must be at least 1")
    _render(args.run_dir, args.field, args.every, args.movie, quiet=False)
    return EXIT_OK


def cmd_plot(args) -> int:
    from .plot import plot_run

    if not (args.run_dir / "config.json").is_file():
        raise ConfigError(f"{args.run_dir}: not a run directory (no config.json)")
    print(f"comparison plot -> {plot_run(args.run_dir)}")
    return EXIT_OK


def cmd_study(args) -> int:
    from .runner import check_options
    from .study import format_table, parse_vary, plan_study, run_study, write_study

    from .parallel.comm import launched_size

    if launched_size() > 1:
        raise ConfigError("warpsph study runs on one rank (mpiexec runs warpsph run on several)")
    scene, _ = _scene_and_params(args.scene, args.sets)
    name, values = parse_vary(args.vary)
    plan = plan_study(scene, args.sets, name, values)
    if args.repeat < 1:
        raise ConfigError(f"--repeat {args.repeat}: must be at least 1")
    _init_warp(args.device)
    options = RunOptions(device=args.device, precision=Precision(args.precision), quiet=True,
                         threads=args.threads)
    check_options(options)
    from .io.outdir import prepare_output_dir

    out = prepare_output_dir(_default_out(args.out, f"study-{scene.name}"), args.overwrite)
    say = (lambda *a: None) if args.quiet else print
    rows = run_study(plan, options, out, args.repeat, progress=say)
    summary = write_study(rows, name, out, scene, args.precision)
    say(format_table(rows, name, summary["fitted_orders"]))
    say(f"-> {out}/study.csv, study.json, study.png")
    return EXIT_OK


def script_main(path: str) -> int:
    """``python scenes/<name>.py [run options]``: the same as ``warpsph run <path> ...``."""
    return main(["run", path, *sys.argv[1:]])


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    try:
        args = _parser().parse_args(argv)
        return {"list": cmd_list, "show": cmd_show, "run": cmd_run, "render": cmd_render,
                "plot": cmd_plot, "study": cmd_study}[
            args.command](args)
    except ConfigError as err:
        if "--debug" in argv and err.__cause__ is not None:
            traceback.print_exception(err.__cause__, file=sys.stderr)
        if _speaks():
            print(f"warpsph: error: {err}", file=sys.stderr)
        return EXIT_USAGE


def _speaks() -> bool:
    """Whether this process reports errors: rank 0 of several (the same error on each)."""
    from .parallel.comm import launched_rank

    return launched_rank() == 0


if __name__ == "__main__":
    sys.exit(main())
