"""The Parquet data contracts of the pipeline (docs/outputs.md).

Every tabular output is a Parquet file readable with plain ``pandas.read_parquet``. This
module is the only code that knows the encodings; each writer checks its schema before
writing and each reader checks it after reading, and every write is atomic (a temporary
file in the same folder, renamed into place), so no half-written file is ever left.

Schemas
-------
Manifest (``results/data/{dataset}/manifest.parquet``), one row per image:
    image_id str, split str ("train" | "test"), path str (relative to the repository),
    height int32, width int32, has_horizon bool, gt_rows list<float32> (one per column,
    NaN where the column has no skyline), sky_mask_path str (nullable), lat, lon,
    alt_m, yaw_deg, pitch_deg, roll_deg, fov_deg, focal_px float64 (nullable camera),
    source str, license str, gt_gaps int32 (columns whose truth was interpolated).
    Adapters may add further columns (e.g. prior orientations of geo-localization
    scenes).
Rasters (MSEE maps, DCSIs, fused maps, segmentations), one row per image:
    image_id str, height int32, width int32, dtype str (numpy dtype of the raster),
    scale float64, offset float64, data binary (a lossless PNG). Integer and boolean
    rasters are stored exactly (scale 1, offset 0); float rasters are quantized to
    uint16 as ``value = offset + scale * q`` with ``q = 65535`` reserved for NaN, so the
    quantization error is at most ``scale / 2`` (range / 131068).
Paths, one row per image and method:
    image_id str, method str, rows list<float32> (NaN where no skyline), start_col
    int32, end_col int32, cost_mean float64, cost_std float64. Stages may add columns
    (e.g. ``error`` or ``verdict``); a ``seconds`` column (float64) is allowed for
    ``skyline detect`` output but the workflow keeps timings out of its results.
Detections (``skyline detect --out FILE.parquet``), one row per photo: the Paths columns
    plus path str (the photo file as given), confidence float64 (NaN when unverified),
    verdict str (``horizon`` | ``no_horizon`` | ``unreliable``), seconds float64 (wall
    time of the detection), height int32, width int32.
Collection detections (``results/collection/detections.parquet``, rule
    ``detect_collection``), one row per photo of the collection: the Detections columns
    but ``seconds`` (a workflow result: timings go to the rule's timing file, see
    Timings) plus source_path str (the photo's path relative to the collection folder, POSIX
    separators; ``image_id`` is the same without its suffix), shard str (the job that
    detected it), truth_path str (nullable: the sky mask beside the photo, relative to
    the collection folder) and error float64 (eq. 4.1 against that truth; NaN without
    truth or without a detected skyline).
Tables (``results/tables/{table}.parquet``): any frame of str / numeric / bool columns;
    a column ``X_thesis`` holds the thesis's value for column ``X``. The title and the
    thesis section are stored in the Parquet metadata (``read_table_meta``).
Timings (``results/benchmarks/...parquet``): wall-clock columns (:data:`TIMING_COLUMNS`)
    with the keys of the rows they time (e.g. ``image_id``, ``method``), written by
    :func:`write_timings`. They differ from run to run, so they never go into a result
    file: every other output of the workflow is byte-identical for the same config and
    seed (:func:`split_timings` takes them out of a frame).
"""

from __future__ import annotations

import importlib.abc
import json
import os
import sys
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from skyline.data.files import atomic_path, state_dict_from_bytes, state_dict_to_bytes
from skyline.errors import BadInputError, SchemaError

__all__ = [
    "atomic_path",
    "MANIFEST_COLUMNS",
    "RASTER_COLUMNS",
    "PATH_COLUMNS",
    "DETECT_COLUMNS",
    "COLLECTION_COLUMNS",
    "encode_raster",
    "decode_raster",
    "write_rasters",
    "read_rasters",
    "write_manifest",
    "read_manifest",
    "write_paths",
    "read_paths",
    "write_detections",
    "read_detections",
    "write_collection",
    "read_collection",
    "write_table",
    "read_table",
    "read_table_meta",
    "TIMING_COLUMNS",
    "split_timings",
    "write_timings",
    "state_dict_to_bytes",
    "state_dict_from_bytes",
    "skops_bytes",
    "load_skops",
]

_NAN_CODE = 65535
_MAX_CODE = 65534

MANIFEST_COLUMNS = {
    "image_id": "str",
    "split": "str",
    "path": "str",
    "height": "int",
    "width": "int",
    "has_horizon": "bool",
    "gt_rows": "list",
}
MANIFEST_OPTIONAL = {
    "sky_mask_path": "str",
    "lat": "float",
    "lon": "float",
    "alt_m": "float",
    "yaw_deg": "float",
    "pitch_deg": "float",
    "roll_deg": "float",
    "fov_deg": "float",
    "focal_px": "float",
    "source": "str",
    "license": "str",
    "gt_gaps": "int",
}
RASTER_COLUMNS = {
    "image_id": "str",
    "height": "int",
    "width": "int",
    "dtype": "str",
    "scale": "float",
    "offset": "float",
    "data": "bytes",
}
PATH_COLUMNS = {
    "image_id": "str",
    "method": "str",
    "rows": "list",
    "start_col": "int",
    "end_col": "int",
    "cost_mean": "float",
    "cost_std": "float",
}
PATH_OPTIONAL = {"seconds": "float"}
#: the columns of ``skyline detect --out``, in their order
DETECT_COLUMNS = {
    "image_id": "str",
    "path": "str",
    "method": "str",
    "rows": "list",
    "start_col": "int",
    "end_col": "int",
    "cost_mean": "float",
    "cost_std": "float",
    "confidence": "float",
    "verdict": "str",
    "seconds": "float",
    "height": "int",
    "width": "int",
}
#: a workflow result: the detect columns without the wall-clock ``seconds``
COLLECTION_COLUMNS = {
    **{c: k for c, k in DETECT_COLUMNS.items() if c != "seconds"},
    "source_path": "str",
    "shard": "str",
    "truth_path": "str",
    "error": "float",
}
#: Wall-clock columns: they go into timing files (:func:`write_timings`), never into
#: result files, so that the same config and seed give the same bytes.
TIMING_COLUMNS = (
    "seconds",
    "train_seconds",
    "predict_seconds",
    "seconds_search",
    "seconds_panorama",
    "seconds_per_image",
    "msee_ms_mean",
)


# --------------------------------------------------------------------------- skops models
class _SkipTorchAdapter(importlib.abc.MetaPathFinder):
    """Refuses the import of scikit-learn's vendored torch adapter (and nothing else)."""

    name = "sklearn.externals.array_api_compat.torch"

    def find_spec(self, fullname, path=None, target=None):
        if fullname == self.name:
            raise ImportError(f"{fullname}: not imported while skops lists the sklearn types")
        return None


def _skops_io():
    """``skops.io``, imported without importing torch.

    On import, ``skops.io`` lists every scikit-learn estimator (``all_estimators``), which
    walks all of sklearn's packages, the vendored array-API adapter for torch among them:
    that imports torch (about 0.8 of the 3 CPU seconds the import takes) in jobs that have
    no use for it (the ALE rules). The walk skips a package that fails to import, and
    the adapter holds no estimator, so skops lists the same types and writes and reads
    the same files; the adapter imports as usual if anything asks for it later.
    """
    if "skops.io" in sys.modules or "torch" in sys.modules:
        import skops.io as sio

        return sio
    finder = _SkipTorchAdapter()
    sys.meta_path.insert(0, finder)
    try:
        import skops.io as sio
    finally:
        sys.meta_path.remove(finder)
    return sio


def load_skops(path, trusted):
    """The scikit-learn object in the ``skops`` file ``path``, refusing unexpected types.

    The file is the one :func:`skops_bytes` writes (the ALE pixel classifier, thesis
    6.2.2). ``skops`` is imported without torch (:func:`_skops_io`).

    Parameters
    ----------
    path : str or Path
        The ``.skops`` file.
    trusted : sequence of str
        The non-default type names the file may hold (for an ExtraTreesClassifier
        ``["sklearn.tree._tree.Tree"]``).

    Returns
    -------
    object
        The fitted estimator.

    Raises
    ------
    BadInputError
        When the file holds a type outside the defaults and ``trusted``.
    """
    sio = _skops_io()
    untrusted = set(sio.get_untrusted_types(file=path)) - set(trusted)
    if untrusted:
        raise BadInputError(path, f"unexpected types in the model file: {sorted(untrusted)}")
    return sio.load(path, trusted=list(trusted))


def skops_bytes(obj):
    """A ``skops`` file (bytes) of the scikit-learn object ``obj`` that is the same for
    the same model in any run.

    ``skops.io.dumps`` names the array members after ``id()`` (memory addresses) and stamps
    the zip entries with the time, so two runs of the same seeded training give different
    bytes. Here the ids are renumbered in schema order (``__id__`` values, the ``content`` of
    cached nodes, the array file names) and every entry gets the zip epoch; the file loads
    with ``skops.io.load`` as before.

    Parameters
    ----------
    obj : object
        A fitted scikit-learn estimator or pipeline.

    Returns
    -------
    bytes
    """
    import io as _io
    import zipfile

    sio = _skops_io()
    raw = zipfile.ZipFile(_io.BytesIO(sio.dumps(obj)))
    schema = json.loads(raw.read("schema.json"))
    ids, files = {}, {}

    def walk(node):
        if isinstance(node, dict):
            if isinstance(node.get("__id__"), int):
                node["__id__"] = ids.setdefault(node["__id__"], len(ids) + 1)
            if node.get("__loader__") == "CachedNode" and isinstance(node.get("content"), int):
                node["content"] = ids.setdefault(node["content"], len(ids) + 1)
            if isinstance(node.get("file"), str):
                old = node["file"]
                node["file"] = files.setdefault(old, f"{len(files) + 1:06d}{Path(old).suffix}")
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(schema)
    unknown = set(raw.namelist()) - set(files) - {"schema.json"}
    if unknown:  # a member the schema does not name: do not guess, keep skops's own file
        raise SchemaError(f"skops file has members the schema does not name: {sorted(unknown)[:3]}")
    buf = _io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as out:
        entries = [("schema.json", json.dumps(schema, indent=2).encode())]
        entries += sorted((new, raw.read(old)) for old, new in files.items())
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            out.writestr(info, data)
    return buf.getvalue()


def _write_parquet(df, path, metadata=None):
    table = pa.Table.from_pandas(df, preserve_index=False)
    if metadata:
        meta = dict(table.schema.metadata or {})
        meta[b"skyline"] = json.dumps(metadata).encode()
        table = table.replace_schema_metadata(meta)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


# --------------------------------------------------------------------------- checking
def _kind_ok(series, kind):
    if kind == "str":
        # a missing value is None, or NaN in pandas' str dtype
        return series.map(
            lambda v: v is None or isinstance(v, str) or (isinstance(v, float) and np.isnan(v))
        ).all()
    if kind == "int":
        return pd.api.types.is_integer_dtype(series)
    if kind == "float":
        return pd.api.types.is_numeric_dtype(series) and not pd.api.types.is_bool_dtype(series)
    if kind == "bool":
        return pd.api.types.is_bool_dtype(series)
    if kind == "list":
        return series.map(lambda v: isinstance(v, (list, np.ndarray))).all()
    if kind == "bytes":
        return series.map(lambda v: isinstance(v, (bytes, bytearray))).all()
    raise AssertionError(kind)


def _check(df, required, optional, what, source=""):
    where = f"{source}: " if source else ""
    if not isinstance(df, pd.DataFrame):
        raise SchemaError(f"{where}{what} must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise SchemaError(f"{where}{what} lacks required column(s) {missing}")
    for col, kind in {**required, **optional}.items():
        if col in df.columns and len(df) and not _kind_ok(df[col], kind):
            raise SchemaError(f"{where}{what} column {col!r} must hold {kind} values")


# --------------------------------------------------------------------------- rasters
def encode_raster(raster):
    """Encode one 2-D raster as a lossless PNG (the raster files' ``data`` column).

    Parameters
    ----------
    raster : array_like (H, W)
        Bool, integer (range within 16 bits) or finite float (NaN allowed).

    Returns
    -------
    data : bytes
        The PNG.
    dtype : str
        The raster's dtype name.
    scale, offset : float
        ``value = offset + scale * q`` of the stored 16-bit codes ``q`` (1 and 0, or the
        integer minimum, for integer rasters).

    Raises
    ------
    SchemaError
        For a raster that is not 2-D, holds infinities or does not fit 16 bits.
    """
    raster = np.asarray(raster)
    if raster.ndim != 2:
        raise SchemaError(f"a raster must be 2-D, got shape {raster.shape}")
    dtype = raster.dtype.name
    scale, offset = 1.0, 0.0
    if raster.dtype == np.bool_:
        q = raster.astype(np.uint8)
    elif raster.dtype in (np.uint8, np.uint16):
        q = raster
    elif np.issubdtype(raster.dtype, np.integer):
        lo, hi = (int(raster.min()), int(raster.max())) if raster.size else (0, 0)
        if hi - lo > 65535:
            raise SchemaError(f"integer raster range {lo}..{hi} does not fit in 16 bits")
        offset = float(lo)
        q = (raster.astype(np.int64) - lo).astype(np.uint16)
    elif np.issubdtype(raster.dtype, np.floating):
        values = raster.astype(np.float64)
        finite = np.isfinite(values)
        if np.isinf(values).any():
            raise SchemaError("float rasters must not contain infinities (use NaN for no data)")
        if finite.any():
            lo, hi = float(values[finite].min()), float(values[finite].max())
        else:
            lo, hi = 0.0, 0.0
        offset = lo
        scale = (hi - lo) / _MAX_CODE if hi > lo else 1.0
        q = np.full(values.shape, _NAN_CODE, dtype=np.uint16)
        q[finite] = np.rint((values[finite] - lo) / scale).astype(np.uint16)
    else:
        raise SchemaError(f"unsupported raster dtype {dtype}")
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(q), [cv2.IMWRITE_PNG_COMPRESSION, 3])
    if not ok:
        raise SchemaError("PNG encoding failed")
    return buf.tobytes(), dtype, scale, offset


def decode_raster(data, dtype, scale=1.0, offset=0.0):
    """Inverse of :func:`encode_raster`.

    Parameters
    ----------
    data : bytes
        The PNG.
    dtype : str or numpy.dtype
        The raster's dtype.
    scale, offset : float
        ``value = offset + scale * q`` of the stored codes ``q``.

    Returns
    -------
    ndarray (H, W)
        Of ``dtype``; NaN where a float raster was NaN.

    Raises
    ------
    SchemaError
        When the data is not a PNG.
    """
    q = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if q is None:
        raise SchemaError("raster data is not a PNG")
    dtype = np.dtype(dtype)
    if dtype == np.bool_:
        return q.astype(bool)
    if dtype in (np.uint8, np.uint16):
        return q.astype(dtype)
    if np.issubdtype(dtype, np.integer):
        return (q.astype(np.int64) + int(offset)).astype(dtype)
    out = offset + scale * q.astype(np.float64)
    out[q == _NAN_CODE] = np.nan
    return out.astype(dtype)


def write_rasters(rasters, path, **metadata):
    """Write ``{image_id: 2-D array}`` (or an iterable of pairs) as a raster Parquet file.

    Schema: see the module docstring.

    Parameters
    ----------
    rasters : dict or iterable of (str, ndarray)
        The 2-D rasters by image id (bool, integer or float; floats are quantized to
        uint16, see :func:`encode_raster`).
    path : str or Path
        The Parquet file, written atomically.
    **metadata
        JSON-serializable values stored in the Parquet metadata, e.g. the parameters
        that produced the rasters.
    """
    if isinstance(rasters, (str, os.PathLike)):  # the argument order before (path, rasters)
        raise TypeError("write_rasters(rasters, path): the rasters come first, then the path")
    items = rasters.items() if isinstance(rasters, dict) else rasters
    records = []
    for image_id, raster in items:
        data, dtype, scale, offset = encode_raster(raster)
        h, w = np.asarray(raster).shape
        records.append(
            dict(
                image_id=str(image_id),
                height=h,
                width=w,
                dtype=dtype,
                scale=scale,
                offset=offset,
                data=data,
            )
        )
    df = pd.DataFrame.from_records(records, columns=list(RASTER_COLUMNS))
    df = df.astype({"height": "int32", "width": "int32", "scale": "float64", "offset": "float64"})
    _check(df, RASTER_COLUMNS, {}, "raster table")
    _write_parquet(df, path, metadata or None)


def read_rasters(path, image_ids=None):
    """Read a raster Parquet file of :func:`write_rasters`.

    Parameters
    ----------
    path : str or Path
        The raster file (schema checked).
    image_ids : iterable of str, optional
        Read only these images (default: all).

    Returns
    -------
    dict of str to ndarray
        The 2-D rasters by image id, in the dtype they were written with (floats to
        within their quantization step).

    Raises
    ------
    SchemaError
        When the file does not follow the raster schema, naming it.
    """
    df = pd.read_parquet(path)
    _check(df, RASTER_COLUMNS, {}, "raster table", path)
    if image_ids is not None:
        wanted = set(map(str, image_ids))
        df = df[df["image_id"].isin(wanted)]
    out = {}
    for rec in df.itertuples(index=False):
        raster = decode_raster(rec.data, rec.dtype, rec.scale, rec.offset)
        if raster.shape != (rec.height, rec.width):
            raise SchemaError(
                f"{path}: raster {rec.image_id} has shape {raster.shape}, "
                f"recorded {(rec.height, rec.width)}"
            )
        out[rec.image_id] = raster
    return out


def iter_rasters(path):
    """The rasters of a file of :func:`write_rasters`, one at a time (constant memory for
    large data sets).

    Parameters
    ----------
    path : str or Path

    Yields
    ------
    (str, ndarray)
        Image id and its 2-D raster, in file order.
    """
    pf = pq.ParquetFile(path)
    for batch in pf.iter_batches(batch_size=16):
        df = batch.to_pandas()
        _check(df, RASTER_COLUMNS, {}, "raster table", path)
        for rec in df.itertuples(index=False):
            yield rec.image_id, decode_raster(rec.data, rec.dtype, rec.scale, rec.offset)


# --------------------------------------------------------------------------- manifests
def _float32_lists(values):
    return [np.asarray(v, dtype=np.float32) for v in values]


def write_manifest(df, path):
    """Write a manifest, one row per image (schema in the module docstring), atomically.

    Parameters
    ----------
    df : DataFrame
        The manifest rows: ``image_id`` unique, ``split`` ``train`` / ``test``,
        ``gt_rows`` with ``width`` values each; not modified.
    path : str or Path
        The Parquet file.

    Raises
    ------
    SchemaError
        When a column is missing or of the wrong kind, an id repeats or a ground truth
        has the wrong length.
    """
    _check(df, MANIFEST_COLUMNS, MANIFEST_OPTIONAL, "manifest")
    df = df.copy()
    if df["image_id"].duplicated().any():
        dup = df.loc[df["image_id"].duplicated(), "image_id"].tolist()[:5]
        raise SchemaError(f"manifest has duplicate image_id(s) {dup}")
    bad_split = set(df["split"]) - {"train", "test"}
    if bad_split:
        raise SchemaError(f"manifest split must be 'train' or 'test', got {sorted(bad_split)}")
    for rec in df.itertuples(index=False):
        if len(rec.gt_rows) != rec.width:
            raise SchemaError(
                f"manifest row {rec.image_id}: gt_rows has {len(rec.gt_rows)} "
                f"values for width {rec.width}"
            )
    df["gt_rows"] = _float32_lists(df["gt_rows"])
    df = df.astype({"height": "int32", "width": "int32"})
    if "gt_gaps" in df.columns:
        df["gt_gaps"] = df["gt_gaps"].astype("int32")
    schema_fields = []
    for col in df.columns:
        if col == "gt_rows":
            schema_fields.append(pa.field(col, pa.list_(pa.float32())))
        else:
            schema_fields.append(
                pa.field(
                    col, pa.Schema.from_pandas(df[[col]], preserve_index=False).field(col).type
                )
            )
    table = pa.Table.from_pandas(df, schema=pa.schema(schema_fields), preserve_index=False)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


def read_manifest(path):
    """Read a manifest of :func:`write_manifest`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame
        One row per image; ``gt_rows`` as float32 arrays.
    """
    df = pd.read_parquet(path)
    _check(df, MANIFEST_COLUMNS, MANIFEST_OPTIONAL, "manifest", path)
    df["gt_rows"] = _float32_lists(df["gt_rows"])
    return df


# --------------------------------------------------------------------------- paths
def write_paths(df, path):
    """Write skyline paths, one row per image and method (schema in the module docstring),
    atomically.

    Parameters
    ----------
    df : DataFrame
        The paths (``rows`` one value per column, NaN outside the path); not modified.
    path : str or Path
        The Parquet file.
    """
    _write_rows_table(df, path, PATH_COLUMNS, "paths table", PATH_OPTIONAL)


def _write_rows_table(df, path, columns, what, optional=None):
    _check(df, columns, optional or {}, what)
    df = df.copy()
    # object dtype also when empty (a shard whose every photo was bad)
    df["rows"] = pd.Series(_float32_lists(df["rows"]), index=df.index, dtype=object)
    df = df.astype(
        {"start_col": "int32", "end_col": "int32", "cost_mean": "float64", "cost_std": "float64"}
    )
    df = df.astype(
        {
            c: {"int": "int32", "float": "float64"}[k]
            for c, k in {**columns, **(optional or {})}.items()
            if c in df.columns and k in ("int", "float") and c not in PATH_COLUMNS
        }
    )
    # a nullable text column (e.g. truth_path) stays text when every value is missing
    text = {c for c, k in columns.items() if k == "str" and c not in PATH_COLUMNS}
    fields = [
        pa.field(c, pa.list_(pa.float32()))
        if c == "rows"
        else pa.field(c, pa.string())
        if c in text
        else pa.Schema.from_pandas(df[[c]], preserve_index=False).field(c)
        for c in df.columns
    ]
    table = pa.Table.from_pandas(df, schema=pa.schema(fields), preserve_index=False)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


def read_paths(path):
    """Read a paths table of :func:`write_paths`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame
        ``rows`` as float32 arrays.
    """
    df = pd.read_parquet(path)
    _check(df, PATH_COLUMNS, PATH_OPTIONAL, "paths table", path)
    df["rows"] = _float32_lists(df["rows"])
    return df


def write_detections(df, path):
    """Write ``skyline detect`` results, one row per photo (schema in the module
    docstring), atomically.

    Parameters
    ----------
    df : DataFrame
        The detections; not modified.
    path : str or Path
        The Parquet file.
    """
    _write_rows_table(df, path, DETECT_COLUMNS, "detections table")


def _read_rows_table(path, columns, what):
    df = pd.read_parquet(path)
    _check(df, columns, {}, what, path)
    df["rows"] = _float32_lists(df["rows"])
    return df


def read_detections(path):
    """Read a detections table of :func:`write_detections`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame
        ``rows`` as float32 arrays.
    """
    return _read_rows_table(path, DETECT_COLUMNS, "detections table")


def write_collection(df, path):
    """Write collection detections, one row per photo (schema in the module docstring),
    atomically.

    A workflow result: wall-clock columns (:data:`TIMING_COLUMNS`) are not stored, so the
    same photos and config give the same bytes; take them off first with
    :func:`split_timings` to keep them (rule ``collection_shard`` does).

    Parameters
    ----------
    df : DataFrame
        The detections; not modified.
    path : str or Path
        The Parquet file.
    """
    df = df.drop(columns=[c for c in df.columns if c in TIMING_COLUMNS])
    _write_rows_table(df, path, COLLECTION_COLUMNS, "collection detections table")


def read_collection(path):
    """Read collection detections of :func:`write_collection`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame
        ``rows`` as float32 arrays.
    """
    return _read_rows_table(path, COLLECTION_COLUMNS, "collection detections table")


# --------------------------------------------------------------------------- tables
def write_table(df, path, title="", thesis_section="", notes=""):
    """Write a result table atomically; ``X_thesis`` columns hold the thesis's value for
    ``X``.

    Parameters
    ----------
    df : DataFrame
        Unique string column names; str, numeric or bool values; every ``X_thesis``
        beside its ``X``.
    path : str or Path
        The Parquet file.
    title, thesis_section, notes : str
        Stored in the Parquet metadata, where the report reads them
        (:func:`read_table_meta`).

    Raises
    ------
    SchemaError
        When the table breaks one of the rules above.
    """
    if not isinstance(df, pd.DataFrame) or df.shape[1] == 0:
        raise SchemaError("a table must be a non-empty pandas DataFrame")
    if not all(isinstance(c, str) for c in df.columns) or df.columns.duplicated().any():
        raise SchemaError(f"table columns must be unique strings, got {list(df.columns)}")
    for col in df.columns:
        s = df[col]
        if not (
            pd.api.types.is_numeric_dtype(s)
            or pd.api.types.is_bool_dtype(s)
            or s.map(lambda v: v is None or isinstance(v, str)).all()
        ):
            raise SchemaError(f"table column {col!r} must hold str, numeric or bool values")
        if col.endswith("_thesis") and col[: -len("_thesis")] not in df.columns:
            raise SchemaError(
                f"table column {col!r} has no measured column {col[: -len('_thesis')]!r} beside it"
            )
    _write_parquet(
        df.reset_index(drop=True),
        path,
        {"title": title, "thesis_section": thesis_section, "notes": notes},
    )


def read_table(path):
    """Read a result table of :func:`write_table`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame
    """
    return pd.read_parquet(path)


def read_table_meta(path):
    """The metadata stored with a table by :func:`write_table`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    dict
        ``title``, ``thesis_section`` and ``notes`` (empty strings when absent).
    """
    meta = pq.read_schema(path).metadata or {}
    raw = meta.get(b"skyline")
    return json.loads(raw) if raw else {"title": "", "thesis_section": "", "notes": ""}


# --------------------------------------------------------------------------- timings
def split_timings(df, keys=("image_id",)):
    """Separate the wall-clock columns from a result frame (so results stay byte-identical
    run to run).

    Parameters
    ----------
    df : DataFrame
        Not modified.
    keys : sequence of str
        The key columns to keep beside the timings (those present).

    Returns
    -------
    result : DataFrame
        ``df`` without its :data:`TIMING_COLUMNS`.
    timings : DataFrame
        The ``keys`` columns present plus the timing columns (for :func:`write_timings`).
    """
    timing = [c for c in df.columns if c in TIMING_COLUMNS]
    key_cols = [c for c in keys if c in df.columns]
    return df.drop(columns=timing), df[key_cols + timing].reset_index(drop=True)


def write_timings(df, path, title=""):
    """Write a timing table (wall-clock seconds of a rule's work, keyed like the rows of
    its results) atomically; read it back with :func:`read_table`.

    Timings live under ``results/benchmarks/`` beside Snakemake's benchmark files: they
    differ from run to run, while every result file is byte-identical for the same
    config and seed.

    Parameters
    ----------
    df : DataFrame
        Key and timing columns (an empty frame writes an empty ``seconds`` column).
    path : str or Path
        The Parquet file.
    title : str
        Stored in the metadata.
    """
    if not isinstance(df, pd.DataFrame):
        raise SchemaError(f"timings must be a pandas DataFrame, got {type(df).__name__}")
    if df.shape[1] == 0:
        df = pd.DataFrame({"seconds": pd.Series(dtype="float64")})
    write_table(
        df.reset_index(drop=True),
        path,
        title=title,
        notes="wall-clock times: they differ from run to run",
    )


# --------------------------------------------------------------------------- figures
def write_figure(fig, path, dpi=110, tight=False):
    """Save a matplotlib figure as PNG atomically and close it (report figures).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
        The PNG file.
    dpi : int
    tight : bool
        Apply ``tight_layout`` first.
    """
    import matplotlib.pyplot as plt

    if tight:
        fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    plt.close(fig)
