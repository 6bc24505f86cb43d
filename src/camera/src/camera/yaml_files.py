"""Reading the package's YAML configuration files, with the error type of the caller."""

from pathlib import Path

import yaml


def read_yaml(path, error):
    """The parsed YAML of `path`; `error` (an exception class) names the file when it cannot
    be read or parsed."""
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise error(f"{path}: cannot read: {e}") from e
