"""The third-party modules the package needs, each with the Debian package that provides it.

A missing module is reported by name with the command that installs it, instead of a bare
ImportError from deep inside a function.
"""
import importlib

# Python module -> Debian package (tools/setup.sh installs all of them).
DEBIAN_PACKAGES = {
    "numpy": "python3-numpy",
    "h5py": "python3-h5py",
    "pandas": "python3-pandas",
    "matplotlib": "python3-matplotlib",
    "pytest": "python3-pytest",
}


class MissingModuleError(ImportError):
    """A module the package needs is not installed for this python3."""


def missing_message(module, purpose="agridem"):
    package = DEBIAN_PACKAGES.get(module, "python3-" + module)
    return (f"{purpose} needs the Python module '{module}', which this python3 cannot import: "
            f"install Debian's {package} (apt-get install {package}, or bash tools/setup.sh) and "
            f"run with /usr/bin/python3")


def require(module, purpose="agridem"):
    """The imported module, or MissingModuleError naming it and its Debian package."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise MissingModuleError(missing_message(module, purpose)) from e


def missing(modules):
    """The names among `modules` that this python3 cannot import."""
    out = []
    for m in modules:
        try:
            importlib.import_module(m)
        except ImportError:
            out.append(m)
    return out


# Debian's interpreter, which sees the python3-* packages; another python3 on PATH (a pyenv or
# a virtual environment) may not.
DEBIAN_PYTHON = "/usr/bin/python3"


def run_with_modules(modules, script, argv):
    """For a script's start: returns when this python3 can import every one of `modules`.
    Otherwise runs the script again under Debian's python3 when that is another interpreter
    (once: the environment variable AGRIDEM_PYTHON_SWITCHED marks the second start), or ends
    the program with a message naming each missing module and its Debian package."""
    absent = missing(modules)
    if not absent:
        return
    import os
    import sys
    here = os.path.realpath(sys.executable or "")
    if (not os.environ.get("AGRIDEM_PYTHON_SWITCHED") and os.access(DEBIAN_PYTHON, os.X_OK)
            and os.path.realpath(DEBIAN_PYTHON) != here):
        os.environ["AGRIDEM_PYTHON_SWITCHED"] = "1"
        os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON, os.path.abspath(script)] + list(argv))
    packages = " ".join(DEBIAN_PACKAGES.get(m, "python3-" + m) for m in absent)
    sys.exit(f"{os.path.basename(script)}: {sys.executable} cannot import {', '.join(absent)}: install Debian's "
             f"{packages} (apt-get install {packages}, or bash tools/setup.sh) and run it with {DEBIAN_PYTHON}")
