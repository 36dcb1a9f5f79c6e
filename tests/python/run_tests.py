"""ctest's entry for tests/python: the unittest suites here, exit 77 (ctest's skip) when
Debian's numpy, pandas or h5py is missing, else 0 when all pass."""
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))

try:
    import h5py  # noqa: F401
    import numpy  # noqa: F401
    import pandas  # noqa: F401
except ImportError as e:
    print(f"skip: {e} (apt-get install python3-numpy python3-pandas python3-h5py)")
    sys.exit(77)

suite = unittest.defaultTestLoader.discover(HERE, pattern="test_*.py", top_level_dir=HERE)
result = unittest.TextTestRunner(verbosity=2).run(suite)
sys.exit(0 if result.wasSuccessful() else 1)
