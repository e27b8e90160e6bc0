#!/usr/bin/env python3
"""ctest's entry to the pytest suite of python/agridem (python/tests; docs/python.md).

    run_pytest.py TESTS_DIR [pytest options...]

Exit code 77 (ctest's SKIP_RETURN_CODE) with a message when this python3 lacks one of the
modules the suite needs; otherwise pytest's own exit code.
"""
import importlib.util
import sys

# Python module -> Debian package (tools/setup.sh installs them).
NEEDED = {"numpy": "python3-numpy", "h5py": "python3-h5py", "pandas": "python3-pandas",
          "matplotlib": "python3-matplotlib", "pytest": "python3-pytest"}
SKIP = 77


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: run_pytest.py TESTS_DIR [pytest options...]")
    absent = [m for m in NEEDED if importlib.util.find_spec(m) is None]
    if absent:
        packages = " ".join(NEEDED[m] for m in absent)
        print(f"SKIPPED: the Python tests need the modules {', '.join(absent)}, which {sys.executable} cannot "
              f"import: install Debian's {packages} (apt-get install {packages}, or bash tools/setup.sh)")
        return SKIP
    import pytest
    # No cache folder and no bytecode files in the source tree.
    sys.dont_write_bytecode = True
    return int(pytest.main([sys.argv[1], "-q", "-p", "no:cacheprovider", *sys.argv[2:]]))


if __name__ == "__main__":
    sys.exit(main())
