"""Golden files in, output files out (docs/contract.md, "Format").

A tensor is {"shape": [...], "data": [...]} (float32, row-major); non-finite numbers never
appear in the goldens. Params are numbers, booleans or strings.
"""

import json
import math

import numpy as np


def tensor(value):
    """A golden tensor as a float32 numpy array of its shape."""
    shape = tuple(value["shape"])
    return np.asarray(value["data"], dtype=np.float32).reshape(shape)


def read(path):
    """The golden file at `path` as a dict: schema, family, cases (each with its inputs as
    numpy arrays, its params and its expected outputs as numpy arrays)."""
    with open(path) as f:
        golden = json.load(f)
    for case in golden["cases"]:
        case["inputs"] = {name: tensor(t) for name, t in case.get("inputs", {}).items()}
        case["outputs"] = {name: tensor(t) for name, t in case.get("outputs", {}).items()}
        case.setdefault("params", {})
    return golden


def _number(x):
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"an output holds {x}: verify accepts finite numbers only")
    return x


def encode(array):
    """A numpy array (any float dtype) as a golden tensor: float32, row-major, flat."""
    a = np.asarray(array, dtype=np.float32)
    return {"shape": list(a.shape), "data": [_number(v) for v in a.reshape(-1).tolist()]}


def write(path, schema, family, cases):
    """Writes `cases` (each {"id", "function", "outputs": {name: array}}) to `path` in the
    format verify reads."""
    out = {
        "schema": schema,
        "family": family,
        "cases": [
            {
                "id": c["id"],
                "function": c["function"],
                "outputs": {name: encode(a) for name, a in c["outputs"].items()},
            }
            for c in cases
        ],
    }
    with open(path, "w") as f:
        json.dump(out, f)
