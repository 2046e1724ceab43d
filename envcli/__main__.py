"""``python -m envcli`` is the ``envcore`` console script."""
import sys

from .main import main

sys.exit(main())
