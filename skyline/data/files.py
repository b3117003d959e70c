"""Files written whole or not at all, and the torch model files: the part of the I/O that
needs neither pandas nor pyarrow, so that loading a model or writing one file does not
import them (:mod:`skyline.data.io` re-exports every name).

- :func:`atomic_path`: a temporary file renamed over the target only on success;
- :func:`state_dict_to_bytes` / :func:`state_dict_from_bytes`: a torch ``state_dict`` with a
  JSON header, checked by content; :func:`state_arrays_from_bytes` reads it into numpy
  arrays without torch (no pickled code runs).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from skyline.errors import SchemaError

__all__ = [
    "atomic_path",
    "state_dict_to_bytes",
    "state_dict_from_bytes",
    "state_arrays_from_bytes",
]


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
    """Inverse of :func:`state_dict_to_bytes`: ``(state, header)`` as torch tensors.

    Read by :func:`state_arrays_from_bytes` (no pickled code can run) and checked there.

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
    import torch

    arrays, header = state_arrays_from_bytes(data)
    return {k: torch.from_numpy(v) for k, v in arrays.items()}, header


# the storage classes a state_dict of ours can name, and their element types
_STORAGE_DTYPES = {
    "FloatStorage": "<f4",
    "DoubleStorage": "<f8",
    "HalfStorage": "<f2",
    "LongStorage": "<i8",
    "IntStorage": "<i4",
    "ShortStorage": "<i2",
    "CharStorage": "i1",
    "ByteStorage": "u1",
    "BoolStorage": "?",
}


def state_arrays_from_bytes(data):
    """A torch ``state_dict`` file of :func:`state_dict_to_bytes` read into numpy arrays,
    without torch: ``(arrays, header)``.

    The file is a zip archive whose ``data.pkl`` pickles a mapping of names to tensors
    (``torch._utils._rebuild_tensor_v2`` of a storage, an offset, a size and a stride) and
    whose ``data/KEY`` members hold the storages' raw little-endian bytes. The pickle is
    read by an unpickler that knows only those names (a mapping, the tensor rebuild and the
    storage types): anything else in it is refused, so no pickled code can run (as
    ``torch.load(weights_only=True)``). Importing torch costs about 1.2 s, more than a
    photo's whole detection: the shipped networks' forward passes run in numpy
    (:mod:`skyline.context.forward`, :mod:`skyline.edgeless.patch_net`) from these arrays.

    The content is checked, whatever the file is called: a torch zip archive, a mapping of
    tensors with a JSON object as ``__header__``, and finite floating-point weights.
    Anything else raises :class:`SchemaError` with one line saying what is wrong.

    Parameters
    ----------
    data : bytes

    Returns
    -------
    arrays : dict of str to ndarray
        Without ``__header__``; each a contiguous copy.
    header : dict

    Raises
    ------
    SchemaError
    """
    import io as _io
    import json
    import pickle
    import zipfile

    import numpy as np

    if not bytes(data[:4]) == b"PK\x03\x04":
        raise SchemaError("not a torch state_dict file (no zip archive)")
    try:
        archive = zipfile.ZipFile(_io.BytesIO(data))
        names = archive.namelist()
        pkl = next(n for n in names if n.endswith("/data.pkl") or n == "data.pkl")
        prefix = pkl[: -len("data.pkl")]
        order = prefix + "byteorder"
        if order in names and archive.read(order).strip() not in (b"", b"little"):
            raise SchemaError("a big-endian torch state_dict file is not supported")
    except SchemaError:
        raise
    except Exception as exc:  # noqa: BLE001 - a broken archive is one line
        raise SchemaError(f"not a torch state_dict file ({type(exc).__name__})") from None

    class _Storage:
        def __init__(self, dtype, key):
            self.dtype, self.key = dtype, key

    def rebuild(storage, offset, size, stride, *_):
        raw = np.frombuffer(archive.read(f"{prefix}data/{storage.key}"), dtype=storage.dtype)
        item = raw.dtype.itemsize
        if size and (offset + sum((n - 1) * s for n, s in zip(size, stride)) >= raw.size):
            raise SchemaError(f"tensor storage {storage.key} is shorter than its tensor")
        view = np.lib.stride_tricks.as_strided(
            raw[offset:], shape=tuple(size), strides=tuple(s * item for s in stride)
        )
        return np.array(view, copy=True)

    class _Unpickler(pickle.Unpickler):
        def find_class(self, module, name):
            if (module, name) == ("collections", "OrderedDict"):
                import collections

                return collections.OrderedDict
            if (module, name) == ("torch._utils", "_rebuild_tensor_v2"):
                return rebuild
            if module == "torch" and name in _STORAGE_DTYPES:
                return _STORAGE_DTYPES[name]
            raise SchemaError(f"not a plain state_dict (it pickles {module}.{name})")

        def persistent_load(self, pid):
            if not (isinstance(pid, tuple) and len(pid) == 5 and pid[0] == "storage"):
                raise SchemaError("not a plain state_dict (unknown persistent object)")
            return _Storage(np.dtype(pid[1]), str(pid[2]))

    try:
        state = _Unpickler(_io.BytesIO(archive.read(pkl))).load()
    except SchemaError:
        raise
    except Exception as exc:  # noqa: BLE001 - any failure: not a state_dict of ours
        raise SchemaError(f"not a torch state_dict file ({type(exc).__name__})") from None
    if not isinstance(state, dict) or not all(isinstance(v, np.ndarray) for v in state.values()):
        raise SchemaError("not a state_dict (a mapping of names to tensors)")
    state = dict(state)
    if "__header__" not in state:
        raise SchemaError("a state_dict without the skyline header tensor '__header__'")
    raw = state.pop("__header__")
    try:
        header = json.loads(bytes(raw.astype(np.uint8).tolist()).decode())
    except (ValueError, TypeError, OverflowError):
        header = None
    if not isinstance(header, dict):
        raise SchemaError("the '__header__' tensor is not a JSON object")
    for name, value in state.items():
        if value.dtype.kind == "f" and not bool(np.isfinite(value).all()):
            raise SchemaError(f"weight {name!r} has NaN or infinite values")
    return state, header
