import copy
import os

import pytest
import yaml

from skyline.config import load_config, validate_config
from skyline.errors import ConfigError


@pytest.fixture
def config(repo_root):
    return yaml.safe_load((repo_root / "config.yaml").read_text())


def _validate(cfg, repo_root):
    return validate_config(cfg, repo_root / "config.schema.yaml")


def test_default_config_is_valid(repo_root):
    cfg = load_config(repo_root / "config.yaml")
    assert cfg["on_bad_input"] in ("error", "skip")
    names = [d["name"] for d in cfg["datasets"]]
    assert {"basalt", "web", "alps", "nohorizon", "partial", "geoloc"} <= set(names)


def test_unknown_key_is_named(config, repo_root):
    config["sede"] = 1
    with pytest.raises(ConfigError, match="unknown config key.*'sede'"):
        _validate(config, repo_root)


def test_unknown_nested_key_is_named(config, repo_root):
    config["datasets"][0]["n_imgs"] = 3
    with pytest.raises(ConfigError, match="n_imgs.*datasets\\[0\\]"):
        _validate(config, repo_root)


@pytest.mark.parametrize(
    "key,value,pattern",
    [
        ("seed", "zero", "'seed'"),
        ("on_bad_input", "ignore", "'on_bad_input'.*not one of"),
    ],
)
def test_wrong_type_or_value_is_named(config, repo_root, key, value, pattern):
    config[key] = value
    with pytest.raises(ConfigError, match=pattern):
        _validate(config, repo_root)


def test_out_of_range_is_named(config, repo_root):
    config["datasets"][1]["n_images"] = 0
    with pytest.raises(ConfigError, match=r"datasets\[1\].n_images"):
        _validate(config, repo_root)


def test_duplicate_dataset_names(config, repo_root):
    config["datasets"].append(copy.deepcopy(config["datasets"][0]))
    with pytest.raises(ConfigError, match="duplicate"):
        _validate(config, repo_root)


def test_real_dataset_needs_path(config, repo_root):
    config["datasets"].append({"name": "mine", "kind": "sky-mask"})
    with pytest.raises(ConfigError, match="path"):
        _validate(config, repo_root)


def test_snakemake_validate_accepts_schema(repo_root):
    """The schema also works with snakemake.utils.validate (draft 2020-12 declared)."""
    from snakemake.utils import validate

    cfg = yaml.safe_load((repo_root / "config.yaml").read_text())
    validate(cfg, str(repo_root / "config.schema.yaml"))
    cfg["bogus"] = True
    with pytest.raises(Exception, match="bogus"):
        validate(cfg, str(repo_root / "config.schema.yaml"))


def test_merge_config_merges_mappings_and_replaces_the_rest():
    from skyline.config import merge_config

    base = {
        "seed": 0,
        "edges": {"sigma": 1.0, "high_max": 0.9},
        "datasets": [{"name": "a"}, {"name": "b"}],
    }
    overlay = {"edges": {"sigma": 2.0}, "datasets": [{"name": "c"}], "new": {"x": 1}}
    merged = merge_config(base, overlay)
    assert merged == {
        "seed": 0,
        "edges": {"sigma": 2.0, "high_max": 0.9},
        "datasets": [{"name": "c"}],
        "new": {"x": 1},
    }
    assert (
        base["edges"] == {"sigma": 1.0, "high_max": 0.9} and len(base["datasets"]) == 2
    )  # inputs kept


def test_schema_read_once_defaults_copied_and_an_edited_schema_read_again(tmp_path):
    # the schema is cached per process (by path and mtime): a default filled into one config
    # is that config's own object, and an edited schema file is read again
    schema = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "type": "object",
        "properties": {
            "datasets": {"type": "array"},
            "sizes": {"type": "array", "default": [1, 2]},
        },
    }
    path = tmp_path / "schema.yaml"
    path.write_text(yaml.safe_dump(schema))
    first = validate_config({"datasets": []}, path)
    first["sizes"].append(3)
    assert validate_config({"datasets": []}, path)["sizes"] == [1, 2]
    schema["properties"]["sizes"]["default"] = [5]
    path.write_text(yaml.safe_dump(schema))
    os.utime(path, ns=(path.stat().st_atime_ns, path.stat().st_mtime_ns + 10**9))
    assert validate_config({"datasets": []}, path)["sizes"] == [5]
    with pytest.raises(ConfigError, match="'sizes'"):
        validate_config({"datasets": [], "sizes": "x"}, path)
