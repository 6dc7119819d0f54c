import sys
from pathlib import Path

# analytic reference solutions live beside the tests, in tests/reference/
sys.path.insert(0, str(Path(__file__).parent))
