"""The MATLAB binding's tests run under pytest (MATLAB is not available here): they reuse the
header parser of the Python binding's tests."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python" / "tests"))
