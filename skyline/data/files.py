"""Files written whole or not at all, and the torch model files: the part of the I/O that
needs neither pandas nor pyarrow, so that loading a model or writing one file does not
import them (:mod:`skyline.data.io` re-exports every name).

- :func:`atomic_path`: a temporary file renamed over the target only on success;
- :func:`state_dict_to_bytes` / :func:`state_dict_from_bytes`: a torch ``state_dict`` with a
  JSON header, read with ``weights_only=True`` and checked by content.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from skyline.errors import SchemaError

__all__ = ["atomic_path", "state_dict_to_bytes", "state_dict_from_bytes"]


# --------------------------------------------------------------------------- atomic I/O
@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` only on success.

    On any exception the temporary file is removed and ``path`` is left untouched, so a
    failed write never leaves a half-written output behind.

    Parameters
    ----------
    path : str or Path
        The file to write; its folder is created when absent.

    Yields
    ------
    Path
        A temporary file in the same folder (so the final rename is atomic).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp creates 0600 files; give the result the permissions of a normal file.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


# --------------------------------------------------------------------------- torch models
def state_dict_to_bytes(state, header):
    """A torch ``state_dict`` file (bytes) carrying the JSON ``header`` as a uint8 tensor
    ``__header__``: loadable with ``torch.load(weights_only=True)``, no pickled objects.

    Parameters
    ----------
    state : dict of str to torch.Tensor
        A model's ``state_dict``.
    header : dict
        JSON-serializable.

    Returns
    -------
    bytes
    """
    import io as _io
    import json

    import torch

    state = {k: v.detach().clone() for k, v in state.items()}
    state["__header__"] = torch.tensor(list(json.dumps(header).encode()), dtype=torch.uint8)
    buf = _io.BytesIO()
    torch.save(state, buf)
    return buf.getvalue()


def state_dict_from_bytes(data):
    """Inverse of :func:`state_dict_to_bytes`: ``(state, header)``, read with
    ``weights_only=True``.

    The content is checked, whatever the file is called: a torch zip archive, a mapping of
    tensors with a JSON object as ``__header__``, and finite floating-point weights.
    Anything else raises :class:`SchemaError` with one line saying what is wrong (never
    PyTorch's own advice to load with ``weights_only=False``, which would run pickled code).

    Parameters
    ----------
    data : bytes

    Returns
    -------
    state : dict of str to torch.Tensor
        Without ``__header__``.
    header : dict

    Raises
    ------
    SchemaError
    """
    import io as _io
    import json

    import torch

    if not bytes(data[:4]) == b"PK\x03\x04":
        raise SchemaError("not a torch state_dict file (no zip archive)")
    try:
        state = torch.load(_io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - torch's messages advise unsafe loading
        raise SchemaError(f"not a torch state_dict file ({type(exc).__name__})") from None
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise SchemaError("not a state_dict (a mapping of names to tensors)")
    if "__header__" not in state:
        raise SchemaError("a state_dict without the skyline header tensor '__header__'")
    raw = state.pop("__header__")
    try:
        header = json.loads(bytes(raw.to(torch.uint8).tolist()).decode())
    except (ValueError, TypeError, RuntimeError):
        header = None
    if not isinstance(header, dict):
        raise SchemaError("the '__header__' tensor is not a JSON object")
    for name, value in state.items():
        if value.is_floating_point() and not bool(torch.isfinite(value).all()):
            raise SchemaError(f"weight {name!r} has NaN or infinite values")
    return state, header
