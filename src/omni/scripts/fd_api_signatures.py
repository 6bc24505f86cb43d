#!/usr/bin/env python3
"""Write the signatures of the forcedimension-core functions the Force Dimension driver calls.

Reads the package's sources without importing them (importing needs the vendor's libdrd.so) and
writes, for each function the driver uses, its parameters (name, default) and the first line of
its documented return convention, as JSON. The unit tests hold the driver's stand-in to that
file, so the stand-in follows the real API. Regenerate with:

    python3 -m pip download --no-deps forcedimension-core==1.0.0 -d /tmp/fd
    src/omni/scripts/fd_api_signatures.py /tmp/fd/forcedimension_core-1.0.0-py3-none-any.whl \\
        --out src/omni/test/unit/forcedimension_core_api.json
"""

import argparse
import ast
import json
import sys
import zipfile

#: module -> functions omni.fd_device calls
USED = {
    "dhd": (
        "errorGetLastStr",
        "getSystemName",
        "getSDKVersion",
        "enableForce",
        "setGravityCompensation",
        "hasGripper",
        "getGripperGap",
        "getPosition",
        "getLinearVelocity",
        "getOrientationFrame",
        "getButton",
        "setForceAndTorque",
    ),
    "drd": ("open", "openID", "close", "isInitialized", "autoInit", "isRunning", "stop"),
}


def returns_line(doc):
    """First line after ':returns:' in a docstring ('' when undocumented)."""
    lines = [line.strip() for line in (doc or "").splitlines()]
    for i, line in enumerate(lines):
        if line.startswith(":returns:"):
            rest = line[len(":returns:") :].strip()
            return rest or next((x for x in lines[i + 1 :] if x), "")
    return ""


def signatures(source, names):
    tree = ast.parse(source)
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name in names:
            args = node.args.args
            defaults = [None] * (len(args) - len(node.args.defaults)) + node.args.defaults
            found[node.name] = {
                "parameters": [
                    [a.arg, None if d is None else ast.literal_eval(d)]
                    for a, d in zip(args, defaults, strict=True)
                ],
                "returns": returns_line(ast.get_docstring(node)),
            }
    missing = set(names) - set(found)
    if missing:
        raise SystemExit(f"not in the package: {sorted(missing)}")
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("wheel", help="forcedimension_core-<version>-py3-none-any.whl")
    parser.add_argument("--out", default="-", help="JSON file (default: stdout)")
    args = parser.parse_args(argv)
    api = {}
    with zipfile.ZipFile(args.wheel) as wheel:
        for module, names in USED.items():
            source = wheel.read(f"forcedimension_core/{module}/__init__.py").decode()
            api[module] = signatures(source, names)
    text = json.dumps({"package": args.wheel.rsplit("/", 1)[-1], "api": api}, indent=1)
    if args.out == "-":
        sys.stdout.write(text + "\n")
    else:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
