"""agridem's results in Python: load a result folder, plot it (docs/python.md).

    import agridem
    r = agridem.load("results/charpy_cutting")
    print(r.summary["status"], r.series["cutting_force_N"].max())
    agridem.plots.save_all(r, "plots/")

Needs Debian's python3-numpy, python3-h5py and python3-pandas; the plots also
python3-matplotlib (tools/setup.sh installs them). Import with PYTHONPATH=python from the
project's root; the tools/ scripts add the folder themselves.
"""
import importlib

from agridem._modules import MissingModuleError, missing, require

# Names of agridem.results, imported on first use (PEP 562), so that `import agridem` and
# agridem._modules work on a python3 without numpy, h5py or pandas and a script can say which
# module is missing; the first use then raises MissingModuleError naming it.
_FROM_RESULTS = ("load", "Result", "Frames", "Frame", "Body", "ResultError", "IncompleteResultWarning",
                 "ENERGY_TERMS", "PARTICLE_TERMS", "BODY_TERMS", "SCHEMA_VERSION")

__all__ = list(_FROM_RESULTS) + ["MissingModuleError", "missing", "require", "plots"]


def __getattr__(name):
    if name in _FROM_RESULTS:
        return getattr(importlib.import_module("agridem.results"), name)
    if name == "plots":  # loading results must not need matplotlib
        return importlib.import_module("agridem.plots")
    raise AttributeError(f"module 'agridem' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
