"""The command's start: the garbage collector is paused while a command imports what it
needs (:func:`skyline.cli.main`) and started again by :func:`imports_done`; a progress bar
that imports tqdm only when it is shown (:func:`progress`)."""

import gc
import sys


def imports_done():
    """Start the garbage collector again once a command's first image has imported and
    loaded everything it needs (torch, the models, the compiled kernels).

    :func:`main` runs a command with the collector paused: those imports make a million
    objects and no garbage, and collecting while they are made cost 0.35 of the 2.8 s of a
    one-photo ``skyline detect``. What they made is frozen (never walked again), and the
    collector runs as usual for the images that follow. A no-op when it is already running.

    Returns
    -------
    bool
        True when this call started it again.
    """
    if gc.isenabled():
        return False
    gc.freeze()
    gc.enable()
    return True


class _Plain:
    """What :func:`progress` gives when no bar is shown: the items, and ``write`` printing."""

    def __init__(self, items):
        self._items = items

    def __iter__(self):
        return iter(self._items)

    def close(self):
        pass

    @staticmethod
    def write(message, file=None):
        print(message, file=sys.stdout if file is None else file)


def progress(items, *, desc, unit, disable):
    """A tqdm progress bar over ``items`` on standard error, or, ``disable``-d, a plain
    iteration: importing tqdm costs 0.03 s of a one-photo command, which shows no bar.

    Parameters
    ----------
    items : iterable
    desc, unit : str
        The bar's label and unit.
    disable : bool
        No bar (one photo, ``--quiet``).

    Returns
    -------
    tqdm.tqdm or _Plain
        Iterable; ``write(message, file=None)`` prints a line without breaking the bar
        (standard output by default, as ``tqdm.write``), ``close()`` ends it.
    """
    if disable:
        return _Plain(items)
    from tqdm import tqdm

    return tqdm(items, desc=desc, unit=unit, file=sys.stderr)
