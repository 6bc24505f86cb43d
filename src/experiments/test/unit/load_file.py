"""Import a module from a file path (a node, a script, another package's test helper): none of
them is on sys.path under its own name."""

import importlib.util


def load_file(name, path):
    """The module at ``path``, imported as ``name``."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
