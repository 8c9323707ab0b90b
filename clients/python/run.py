"""Runs an implementation of the contract on every golden case and writes its outputs for
`monodepth-repro verify`.

    python run.py --goldens ../../fixtures/goldens --out out
    monodepth-repro verify out --reference ../../fixtures/goldens

A function id without an implementation in the registry is skipped (verify then reports its
cases missing); an implementation that raises is reported here with the case id and stops
the run.
"""

import argparse
import os
import sys

from monodepth_contract import golden
from monodepth_contract.registry import REGISTRY


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goldens", required=True, help="the folder of <family>.json goldens")
    parser.add_argument("--out", required=True, help="where to write <family>.json outputs")
    parser.add_argument("--family", help="only this family")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    written = skipped = 0
    for name in sorted(os.listdir(args.goldens)):
        if not name.endswith(".json"):
            continue
        family = name[: -len(".json")]
        if args.family and family != args.family:
            continue
        reference = golden.read(os.path.join(args.goldens, name))
        cases = []
        for case in reference["cases"]:
            function = REGISTRY.get(case["function"])
            if function is None:
                skipped += 1
                continue
            try:
                outputs = function(case["inputs"], case["params"])
            except Exception as error:  # the case id is what a user needs to find it
                sys.exit(f"{name}: case {case['id']}: {type(error).__name__}: {error}")
            cases.append({"id": case["id"], "function": case["function"], "outputs": outputs})
            written += 1
        if cases:
            golden.write(os.path.join(args.out, name), reference["schema"], family, cases)
    print(f"{written} cases written to {args.out}, {skipped} without an implementation")


if __name__ == "__main__":
    main()
