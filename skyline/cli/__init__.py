"""The ``skyline`` command: ``--version``, ``config``, ``datasets`` and the sub-commands of
:data:`COMMANDS` (``detect``, ``localize``, ``locate``, ``index``).

A command answers in a second only if it imports no more than its work needs: building the
parser imports the standard library and the sub-commands' module tops, which import the
standard library only (``tests/test_cli.py`` checks that ``skyline --help`` imports neither
numpy nor the library); each ``run`` imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
from pathlib import Path

from skyline import __version__
from skyline.cli.startup import imports_done

#: The sub-commands with a module of their own, ``skyline.cli.NAME``, in the order of
#: ``skyline --help``: each module has ``add_parser(subparsers)`` (registering the
#: sub-command, whose ``func`` is the module's ``run(args)``) and imports at its top the
#: standard library only. A module that does not exist (yet) is left out.
COMMANDS = ("detect", "localize", "locate", "index")


def _datasets(args):
    import numpy as np

    from skyline.config import load_config
    from skyline.data import build_manifest
    from skyline.data.io import read_manifest
    from skyline.data.summary import summarize
    from skyline.data.tables import table_markdown
    from skyline.errors import SkylineError

    try:
        config = load_config(args.config[0], overlays=args.config[1:])
    except SkylineError as exc:
        print(f"skyline: {exc}", file=sys.stderr)
        return 2
    manifests, missing, pending = {}, {}, []
    for d in config["datasets"]:
        built = Path(args.results) / "data" / d["name"] / "manifest.parquet"
        if built.exists():
            manifests[d["name"]] = read_manifest(built)
        elif d["kind"] == "synthetic":
            pending.append((d["name"], d["n_images"]))
        elif not Path(d["path"]).exists():
            missing[d["name"]] = f"folder {d['path']} is absent"
        else:
            try:
                manifests[d["name"]], _ = build_manifest(
                    d, built.parent, seed=config["seed"], on_bad_input="skip"
                )
            except SkylineError as exc:
                missing[d["name"]] = str(exc)
    table = summarize(manifests, None, missing)
    for name, n in pending:
        table.loc[len(table)] = dict(
            dataset=name,
            status="synthetic, not yet rendered",
            images=n,
            train=0,
            test=0,
            with_horizon=0,
            gt_coverage=np.nan,
            gt_interpolated_columns=0,
            skipped=0,
            size="",
        )
    order = {d["name"]: i for i, d in enumerate(config["datasets"])}
    table = table.sort_values("dataset", key=lambda c: c.map(order)).reset_index(drop=True)
    print(table_markdown(table))
    return 0


def _config(args):
    """Check config files the way the workflow's dry run does, without Snakemake: YAML
    syntax (file, line, column), the schema and cross-field checks, and the real data
    sets (required folders present, ``n_train`` within the images their folders hold)."""
    from skyline.config import dataset_name_problems, load_config
    from skyline.data import dataset_problems
    from skyline.errors import SkylineError

    try:
        config = load_config(args.files[0], overlays=args.files[1:])
    except SkylineError as exc:
        print(f"skyline: {exc}", file=sys.stderr)
        return 2
    problems = dataset_name_problems(config) + dataset_problems(config["datasets"])
    if problems:
        print("skyline: invalid configuration:\n  " + "\n  ".join(problems), file=sys.stderr)
        return 2
    print(f"{' + '.join(map(str, args.files))}: valid ({len(config['datasets'])} data sets)")
    return 0


def build_parser():
    """The ``skyline`` command's argument parser: ``--version`` and the sub-commands
    ``config``, ``datasets`` and those of :data:`COMMANDS` (:mod:`skyline.cli.detect`,
    :mod:`skyline.cli.localize`, ...), without importing the library.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(
        prog="skyline",
        description="Mountainous skyline detection and visual geo-localization (Ahmad's thesis, "
        "reproduced).",
    )
    parser.add_argument("--version", action="version", version=f"skyline {__version__}")
    sub = parser.add_subparsers(dest="command")
    p = sub.add_parser(
        "config",
        help="check workflow config files (YAML, schema, data set folders and sizes) "
        "the way the workflow's dry run does",
    )
    p.add_argument(
        "files",
        nargs="*",
        default=["config.yaml"],
        metavar="FILE",
        help="the workflow config, then overlays in the order of snakemake --configfile "
        "(default: config.yaml)",
    )
    p.set_defaults(func=_config)
    p = sub.add_parser(
        "datasets", help="list the configured data sets, image counts and ground-truth coverage"
    )
    p.add_argument(
        "--config",
        nargs="+",
        default=["config.yaml"],
        metavar="FILE",
        help="workflow config, then overlays merged over it as snakemake --configfile does "
        "(default: config.yaml)",
    )
    p.add_argument(
        "--results", default="results", help="results folder of the workflow (default: results)"
    )
    p.set_defaults(func=_datasets)
    for name in COMMANDS:
        module = f"{__name__}.{name}"
        try:
            command = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:  # the module is there but imports something absent
                raise
            continue
        command.add_parser(sub)
    return parser


def main(argv=None):
    """Run the ``skyline`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: the sub-command's, 0 after printing the help when none is given,
        130 when interrupted.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    # the compiled kernels' OpenMP workers sleep between parallel loops instead of spinning
    # (GNU OpenMP's default): a command runs the photo's detection beside the panorama, and
    # spinning workers took a core from it (one-photo CH1 `skyline localize` 1.97 -> 1.78 s,
    # CPU -11 %, docs/performance.md). Read when numba first starts its threads, after this.
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    paused = gc.isenabled()
    if paused:
        gc.disable()  # until the command's first image is done (imports_done)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:  # Ctrl-C outside a command's own handling: one line, no traceback
        print("skyline: interrupted", file=sys.stderr)
        return 130
    finally:
        if paused:
            imports_done()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
