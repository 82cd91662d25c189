"""Command-line interface: ``mpsframe run | plugins | schema | ...``.

Exit status: 0 completed; 2 invalid config; 3 numerical failure (frames so far
kept); 130 interrupted (Ctrl-C; the file stays readable).
"""

from __future__ import annotations

import argparse
import json
import sys

EXIT_OK, EXIT_CONFIG, EXIT_FAILURE, EXIT_INTERRUPT = 0, 2, 3, 130

#: modules that add subcommands: each has ``add_parser(subparsers)`` setting ``func``
COMMAND_MODULES: list[str] = [
    "mpsframe.commands.study",
    "mpsframe.commands.study_plot",
    "mpsframe.commands.validate",
    "mpsframe.commands.export",
    "mpsframe.commands.plot",
    "mpsframe.commands.compare",
    "mpsframe.commands.animate",
    "mpsframe.commands.rheology",
]


def _cmd_run(args) -> int:
    from mpsframe.config import check_output_path, load_config
    from mpsframe.errors import ConfigError, NumericalFailure, RestartError
    from mpsframe.io.netcdf import check_new_output
    from mpsframe.simulation import Simulation, restart_simulation

    overrides = list(args.set or [])
    if args.out:
        overrides.append(("output.path", args.out))
    if args.overwrite:
        overrides.append(("output.overwrite", True))
    restart = args.restart
    try:
        if restart:  # continue a run; without --out append to its file (mpsframe.io.restart)
            try:
                cfg, sim = restart_simulation(restart, args.config, overrides + ([] if args.out else [("output.path", restart)]))
            except RestartError as exc:
                print(f"mpsframe: cannot restart: {exc}", file=sys.stderr)
                return EXIT_CONFIG
        else:
            cfg = load_config(args.config, overrides)
            if not args.explain:  # refuse a bad or existing file before the set-up (compilation) starts
                check_output_path(cfg.output.path)
                check_new_output(cfg.output.path, cfg.output.overwrite)
            sim = Simulation(cfg)
        if cfg.output.path is None:
            raise ConfigError("output.path: given null (an in-memory run, for the Python API); "
                              "the command line writes a file: give a path (--out FILE)")
    except ConfigError as exc:
        print(f"mpsframe: invalid config: {exc}", file=sys.stderr)
        return EXIT_CONFIG
    if args.explain:
        print(sim.explain())
        return EXIT_OK
    progress = cfg.output.progress and not args.quiet
    try:
        check_output_path(cfg.output.path)
        res = sim.run(progress=progress, exit_on_interrupt=True)
    except ConfigError as exc:  # e.g. the output file exists and may not be replaced
        print(f"mpsframe: invalid config: {exc}", file=sys.stderr)
        return EXIT_CONFIG
    except NumericalFailure as exc:
        last = getattr(exc, "result", None)
        at = f" at t = {last.last_frame_time:.6g} s" if last is not None and last.last_frame_time is not None else ""
        print(f"mpsframe: numerical failure: {exc} (frames so far kept in {cfg.output.path}; to continue from its last "
              f"frame{at} with changed settings: {_continue_command(cfg.output.path)} --set KEY=VALUE)", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as exc:  # the file system refused the output file
        print(f"mpsframe: cannot write the output file {cfg.output.path!r}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_CONFIG
    line = (f"{res.status}: {res.particles} particles ({res.fluid_particles} fluid), {res.steps} steps to "
            f"t = {res.time:.6g} s, wall {res.wall_time_s:.2f} s (setup {res.setup_time_s:.2f} s), "
            f"{res.particle_steps_per_s:.3g} particle-steps/s ({res.fluid_particle_steps_per_s:.3g} fluid) -> {res.path}")
    if res.stopped_by == "time.max_steps":
        line += (f"; stopped by {res.stopped_by} = {cfg.time.max_steps} before time.end = {cfg.time.end:g} s, last frame "
                 f"at t = {res.last_frame_time:.6g} s; to go on: {_continue_command(res.path)} --set time.max_steps=null")
    elif res.status == "interrupted":
        line += f"; to continue: {_continue_command(res.path)}"
    print(line)
    return EXIT_INTERRUPT if res.status == "interrupted" else EXIT_OK


def _continue_command(path) -> str:
    """The command that continues the run saved in ``path`` from its last complete frame."""
    import shlex

    return f"mpsframe run --restart {shlex.quote(str(path))}"


def _cmd_plugins(args) -> int:
    from mpsframe.plugins import KINDS, get_registry

    reg = get_registry()
    for kind in KINDS:
        entries = reg.entries(kind)
        if not entries:
            continue
        print(f"{kind}:")
        for e in entries:
            print(f"  {e.name:28s} {e.origin}")
    return EXIT_OK


def _cmd_schema(args) -> int:
    from mpsframe.config import json_schema

    print(json.dumps(json_schema(), indent=2))
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    from mpsframe._version import __version__

    parser = argparse.ArgumentParser(prog="mpsframe", description="Moving Particle Semi-implicit simulations")
    parser.add_argument("--version", action="version", version=f"mpsframe {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a simulation (default: the Martin & Moyce dam break)")
    p.add_argument("config", nargs="?", help="YAML config file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a config key by its dotted path")
    p.add_argument("--out", help="output file (sets output.path)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the output file if it exists (sets output.overwrite; without it an existing file stops the run)")
    p.add_argument("--restart", metavar="OUT.nc",
                   help="continue the run saved in OUT.nc from its last complete frame (config: CONFIG if given, "
                        "else the file's own); appends to OUT.nc unless --out names a new file")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--explain", action="store_true",
                   help="print the step plan (stage, component, what it computes, reads, writes) and exit without running")
    p.set_defaults(func=_cmd_run)
    p = sub.add_parser("plugins", help="list registered components by kind, with their origin")
    p.set_defaults(func=_cmd_plugins)
    p = sub.add_parser("schema", help="print the JSON schema of the config")
    p.set_defaults(func=_cmd_schema)
    import importlib

    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ImportError as exc:  # a broken subcommand must not take the others down
            print(f"mpsframe: warning: subcommand module {name} failed to import: {exc}", file=sys.stderr)
            continue
        module.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        return EXIT_INTERRUPT


if __name__ == "__main__":
    sys.exit(main())
