"""The paper's Section IV as commands: ``python -m justin_viser.experiments step|trajectory|push [--all]``.

Each experiment module has a config dataclass (with a ``quick()`` variant for the tests) and
``run(config, out) -> Result``: it simulates headless, writes a CSV log, its metrics and PNG figures.
"""
