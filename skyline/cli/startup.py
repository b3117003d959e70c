"""The command's start: the garbage collector is paused while a command imports what it
needs (:func:`skyline.cli.main`) and started again by :func:`imports_done`."""

import gc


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
