"""Configuration loading and validation against ``config.schema.yaml`` (JSON Schema 2020-12)."""

from pathlib import Path

import jsonschema
import yaml

from .errors import ConfigError

__all__ = ["load_config", "validate_config", "dataset_config"]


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
    """Validate ``config`` (a dict) and fill in schema defaults.

    Raises :class:`ConfigError` with every problem, each naming its key (for example
    ``config key 'edges.sigma': -1 is less than the minimum of 0``). Dataset names must
    be unique and synthetic presets must exist.
    """
    schema = yaml.safe_load(Path(schema_path).read_text())
    validator_cls = jsonschema.validators.validator_for(schema)
    validator_cls.check_schema(schema)
    validator = validator_cls(schema)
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
                messages.append(f"config key 'datasets[{i}].preset': {d['preset']!r} is not a "
                                f"preset of synth.presets ({', '.join(sorted(presets))})")
    if messages:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(messages))
    _fill_defaults(config, schema)
    return config


def _fill_defaults(instance, schema):
    if not isinstance(instance, dict) or not isinstance(schema, dict):
        return
    for key, sub in schema.get("properties", {}).items():
        if key not in instance and isinstance(sub, dict) and "default" in sub:
            instance[key] = sub["default"]
        if key in instance:
            if isinstance(instance[key], dict):
                _fill_defaults(instance[key], sub)
            elif isinstance(instance[key], list) and isinstance(sub.get("items"), dict):
                for item in instance[key]:
                    _fill_defaults(item, sub["items"])


def load_config(path, schema_path=None):
    """Read and validate a YAML config file (schema beside it unless given)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file does not exist")
    config = yaml.safe_load(path.read_text()) or {}
    schema_path = Path(schema_path) if schema_path else path.with_name("config.schema.yaml")
    if not schema_path.is_file():
        schema_path = Path(__file__).resolve().parent.parent / "config.schema.yaml"
    return validate_config(config, schema_path)


def dataset_config(config, name):
    """The entry of ``config['datasets']`` called ``name``."""
    for d in config["datasets"]:
        if d["name"] == name:
            return d
    raise ConfigError(f"config key 'datasets': no dataset named {name!r} "
                      f"(have {[d['name'] for d in config['datasets']]})")
