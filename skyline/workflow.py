"""Glue between Snakemake ``script:`` entry points and the library.

The only module that knows about the ``snakemake`` object; the library stays free of
Snakemake imports.
"""

import contextlib
import logging
import sys
import traceback


@contextlib.contextmanager
def script_logging(smk):
    """Route logging and any exception of a rule's script into the rule's ``log:`` file.

    Use as ``with script_logging(snakemake): ...``. The exception is re-raised so the job
    fails (and Snakemake removes its outputs); its traceback is in the log and its
    message on stderr, where it names the bad file or key.
    """
    log_path = smk.log[0] if len(smk.log) else None
    handlers = [logging.StreamHandler(sys.stderr)]
    if log_path:
        handlers.append(logging.FileHandler(log_path, mode="w"))
    logging.basicConfig(level=logging.INFO, handlers=handlers, force=True,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    try:
        yield logging.getLogger(f"skyline.rule.{smk.rule}")
    except BaseException as exc:
        logging.getLogger("skyline").error("%s failed: %s\n%s", smk.rule, exc, traceback.format_exc())
        raise


def threads(smk, default=1):
    """Limit numpy/torch threads to the job's ``threads:``."""
    n = int(getattr(smk, "threads", default) or default)
    try:
        import threadpoolctl
        threadpoolctl.threadpool_limits(n)
    except ImportError:  # pragma: no cover - threadpoolctl ships with scikit-learn
        pass
    return n
