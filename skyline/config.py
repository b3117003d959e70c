"""Configuration loading and validation against ``config.schema.yaml`` (JSON Schema 2020-12)."""

import copy
import functools
from pathlib import Path

import jsonschema
import yaml

from skyline.errors import ConfigError

__all__ = [
    "load_config",
    "merge_config",
    "read_yaml",
    "validate_config",
    "cross_field_problems",
    "dataset_name_problems",
    "DATASET_KEYS",
    "REQUIRED_DATASET_KEYS",
    "dataset_config",
]

#: The config keys that name data sets (``datasets[].name``) without saying so in their
#: name; every key called ``datasets``, ``*_dataset`` or ``*_datasets`` below the top level
#: names them too (:func:`dataset_name_problems`).
DATASET_KEYS = (
    "detect.train_sets",
    "detect.select_on",
    "detect.fallback_select",
    "verify.nohorizon_reference",
)
#: Of those, the keys whose data sets a stage of the workflow cannot run without (every name
#: of the list ``detect.train_sets``, where a ``+`` joins the training splits of several).
#: The others name the data sets to use when present: a stage whose set the config does not
#: define is left out, as one whose optional folder is absent.
REQUIRED_DATASET_KEYS = (
    "edges.figure_dataset",
    "edge_svm.train_dataset",
    "edge_svm.cv_dataset",
    "dcsi.train_dataset",
    "segment.train_dataset",
    "detect.train_sets",
)


def _key_path(error):
    parts = []
    for p in error.absolute_path:
        parts.append(f"[{p}]" if isinstance(p, int) else (f".{p}" if parts else str(p)))
    return "".join(parts) or "<top level>"


def _describe(error, config):
    key = _key_path(error)
    if error.validator == "additionalProperties":
        extra = sorted(set(error.instance) - set(error.schema.get("properties", {})))
        allowed = ", ".join(sorted(error.schema.get("properties", {})))
        where = "" if key == "<top level>" else f" in {key!r}"
        return f"unknown config key(s) {extra}{where}; allowed: {allowed}"
    if error.validator == "enum":
        return f"config key {key!r}: {error.instance!r} is not one of {error.validator_value}"
    if error.validator == "required":
        return f"config key {key!r}: {error.message}"
    return f"config key {key!r}: {error.message}"


def validate_config(config, schema_path):
    """Validate a config against the schema and fill in the schema's defaults.

    Beyond the schema: data set names must be unique, synthetic presets must exist, and
    the cross-field checks of :func:`cross_field_problems` hold.

    Parameters
    ----------
    config : dict
        The merged config; defaults are filled in place.
    schema_path : str or Path
        The JSON Schema (draft 2020-12) file.

    Returns
    -------
    dict
        ``config`` itself.

    Raises
    ------
    ConfigError
        With every problem, one line each naming its key (for example ``config key
        'edges.sigma': -1 is less than the minimum of 0``).
    """
    path = Path(schema_path)
    schema, validator = _schema_validator(str(path.resolve()), path.stat().st_mtime_ns)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.absolute_path)))
    messages = [_describe(e, config) for e in errors]
    if not messages:
        names = [d["name"] for d in config["datasets"]]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            messages.append(f"config key 'datasets': duplicate dataset name(s) {dup}")
        presets = (config.get("synth") or {}).get("presets")
        for i, d in enumerate(config["datasets"]):
            if d["kind"] == "synthetic" and presets is not None and d["preset"] not in presets:
                messages.append(
                    f"config key 'datasets[{i}].preset': {d['preset']!r} is not a "
                    f"preset of synth.presets ({', '.join(sorted(presets))})"
                )
        messages += cross_field_problems(config)
    if messages:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(messages))
    _fill_defaults(config, schema)
    return config


def _named_sets(tree, key=""):
    """``(key, value)`` of every key below ``tree`` that names data sets
    (:data:`DATASET_KEYS`, and the keys called ``datasets``, ``*_dataset``,
    ``*_datasets`` below the top level)."""
    if not isinstance(tree, dict):
        return
    for k, v in tree.items():
        here = f"{key}.{k}" if key else str(k)
        named = here in DATASET_KEYS or (
            key and (k == "datasets" or str(k).endswith(("_dataset", "_datasets")))
        )
        if named:
            yield here, v
        elif isinstance(v, dict):
            yield from _named_sets(v, here)


def dataset_name_problems(config):
    """The config keys naming a data set the config does not define, with the data sets it
    defines: every key that names data sets (:data:`DATASET_KEYS` and the keys called
    ``datasets``, ``*_dataset``, ``*_datasets``) is looked at here, in one place, and those a
    stage cannot run without (:data:`REQUIRED_DATASET_KEYS`) must name defined ones. A typo
    there (``dcsi.train_dataset: basalts``) would otherwise end in a missing input file of
    some rule, far from its cause. Checked by the workflow before any job and by ``skyline
    config``, with the real data sets' folders (:func:`skyline.data.dataset_problems`).

    The other keys name the data sets to use when present (``dcsi.table_datasets``,
    ``verify.partial_dataset``, ...): a name the config does not define leaves its table or
    stage out, as an optional set without its folder does, so that a config of one's own
    data sets need not rewrite them.

    Parameters
    ----------
    config : dict
        A config whose ``datasets`` passed the schema.

    Returns
    -------
    list of str
        One line per unknown name, e.g. ``config key 'dcsi.train_dataset': no data set
        named 'basalts' (the data sets: basalt, web, ...)``; empty when every required name
        is defined.
    """
    defined = [d["name"] for d in config.get("datasets") or [] if isinstance(d, dict)]
    known = set(defined)
    out = []
    for key, value in _named_sets(config):
        if key not in REQUIRED_DATASET_KEYS:
            continue  # the data sets to use when present
        if isinstance(value, str):
            names = [(key, value)]
        elif isinstance(value, list):
            names = [(f"{key}[{i}]", v) for i, v in enumerate(value) if isinstance(v, str)]
        else:
            continue
        for where, v in names:
            for name in v.split("+"):
                if name not in known:
                    out.append(
                        f"config key {where!r}: no data set named {name!r} (the data sets: "
                        f"{', '.join(defined)})"
                    )
    return out


def _ranges(tree, key):
    """``(key, [lo, hi])`` of every two-number list below ``tree`` (the ranges of the
    synthetic presets)."""
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _ranges(v, f"{key}.{k}")
    elif (
        isinstance(tree, list)
        and len(tree) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in tree)
    ):
        yield key, tree


def cross_field_problems(config):
    """Problems the schema cannot see because they relate two keys.

    A Canny sweep whose lowest threshold is above its highest (3.1, an empty sweep), a
    training split larger than its synthetic data set or without its size, a list split
    without ids, a ``[lo, hi]`` range of a synthetic preset with ``lo > hi``, an even
    verification window (5.2 needs a centre). Real data sets' sizes need their folders:
    :func:`skyline.data.dataset_problems`.

    Parameters
    ----------
    config : dict

    Returns
    -------
    list of str
        One line per problem naming the keys; empty when there is none.
    """
    out = []
    edges = config.get("edges") or {}
    if "high_min" in edges and "high_max" in edges and edges["high_min"] > edges["high_max"]:
        out.append(
            f"config keys 'edges.high_min' ({edges['high_min']}) and 'edges.high_max' "
            f"({edges['high_max']}): high_min must not exceed high_max (the Canny sweep "
            "would be empty)"
        )
    for i, d in enumerate(config.get("datasets") or []):
        split = d.get("split") or {}
        key = f"datasets[{i}].split"
        if split.get("mode") == "random" and "n_train" not in split and "fraction" not in split:
            out.append(f"config key '{key}': mode random needs n_train or fraction")
        if split.get("mode") == "random" and "n_train" in split and "fraction" in split:
            out.append(f"config key '{key}': give n_train or fraction, not both")
        if split.get("mode") == "list" and not split.get("train_ids"):
            out.append(
                f"config key '{key}.train_ids': mode list needs the ids of the training images"
            )
        if (
            d.get("kind") == "synthetic"
            and "n_train" in split
            and "n_images" in d
            and split["n_train"] > d["n_images"]
        ):
            out.append(
                f"config key '{key}.n_train': {split['n_train']} exceeds "
                f"'datasets[{i}].n_images' ({d['n_images']}) of data set {d.get('name')!r}"
            )
    for name, preset in ((config.get("synth") or {}).get("presets") or {}).items():
        for key, (lo, hi) in _ranges(preset, f"synth.presets.{name}"):
            if lo > hi:
                out.append(
                    f"config key '{key}': range [{lo}, {hi}] has its low end above its high end"
                )
    window = (config.get("verify") or {}).get("window")
    if isinstance(window, int) and window % 2 == 0:
        out.append(f"config key 'verify.window': {window} must be odd")
    return out


@functools.lru_cache(maxsize=4)
def _schema_validator(path, mtime_ns):
    """The schema at ``path`` (as of ``mtime_ns``), checked, and its validator.

    Read once per process: the checks of the schema itself and the pure-Python YAML parser
    took 0.2 CPU s a call, and the tests and the CLI validate many configs.
    """
    schema = yaml.load(Path(path).read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    validator_cls = jsonschema.validators.validator_for(schema)
    validator_cls.check_schema(schema)
    return schema, validator_cls(schema)


def _fill_defaults(instance, schema):
    if not isinstance(instance, dict) or not isinstance(schema, dict):
        return
    for key, sub in schema.get("properties", {}).items():
        if key not in instance and isinstance(sub, dict) and "default" in sub:
            # a copy: the schema is shared by every config validated in this process
            instance[key] = copy.deepcopy(sub["default"])
        if key in instance:
            if isinstance(instance[key], dict):
                _fill_defaults(instance[key], sub)
            elif isinstance(instance[key], list) and isinstance(sub.get("items"), dict):
                for item in instance[key]:
                    _fill_defaults(item, sub["items"])


def read_yaml(path):
    """The mapping in a YAML config file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    dict
        Empty for an empty file.

    Raises
    ------
    ConfigError
        Naming the file for a missing file or a folder, a syntax error (with its line
        and column) or a document that is not a mapping.
    """
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path}: is a folder, not a config file")
    if not path.is_file():
        raise ConfigError(f"{path}: config file does not exist")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read ({exc})") from None
    try:
        config = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{path}{where}: YAML syntax error: {what}") from None
    if config is None:
        return {}
    if not isinstance(config, dict):
        raise ConfigError(
            f"{path}: a config must be a mapping of keys, got a {type(config).__name__}"
        )
    return config


def merge_config(config, overlay):
    """``config`` with the keys of ``overlay`` put over it, as Snakemake's
    ``--configfile`` overlays are: mappings merge key by key, any other value (a list
    such as ``datasets`` included) is replaced whole.

    Parameters
    ----------
    config, overlay : dict
        Config mappings; neither is modified.

    Returns
    -------
    dict
        A new mapping.
    """
    out = dict(config)
    for key, value in overlay.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_config(out[key], value)
        else:
            out[key] = value
    return out


def load_config(path, schema_path=None, overlays=()):
    """Read and validate a YAML config file, with overlays put over it in order.

    Parameters
    ----------
    path : str or Path
        The workflow config (``config.yaml``).
    schema_path : str or Path, optional
        The JSON Schema; by default the ``config.schema.yaml`` beside ``path``, else the
        repository's.
    overlays : sequence of str or Path
        Further config files merged over ``path`` as ``snakemake --configfile`` does
        (:func:`merge_config`); each is read with :func:`read_yaml`, so a syntax error
        names its file and line.

    Returns
    -------
    dict
        The merged, validated config with the schema's defaults filled in.

    Raises
    ------
    ConfigError
        Naming the file (and line) of an unreadable file or the key of an invalid value.
    """
    config = read_yaml(path)
    for overlay in overlays:
        config = merge_config(config, read_yaml(overlay))
    schema_path = Path(schema_path) if schema_path else Path(path).with_name("config.schema.yaml")
    if not schema_path.is_file():
        schema_path = Path(__file__).resolve().parent.parent / "config.schema.yaml"
    return validate_config(config, schema_path)


def dataset_config(config, name):
    """The entry of ``config['datasets']`` called ``name``.

    Parameters
    ----------
    config : dict
    name : str

    Returns
    -------
    dict

    Raises
    ------
    ConfigError
        When there is no such data set.
    """
    for d in config["datasets"]:
        if d["name"] == name:
            return d
    raise ConfigError(
        f"config key 'datasets': no dataset named {name!r} "
        f"(have {[d['name'] for d in config['datasets']]})"
    )
