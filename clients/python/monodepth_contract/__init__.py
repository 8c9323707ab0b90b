"""A numpy client of monodepth-repro's conformance contract (docs/contract.md).

`golden.py` reads golden files and writes output files in the format `monodepth-repro verify`
reads; `registry.py` maps each function id to a callable; the other modules are a numpy
implementation of every function id, written from docs/contract.md alone.
"""
