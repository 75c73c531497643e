"""Where the tests find the measured SpectraQuest recordings (never copied into the repository).

``$GEARFAULT_RECORDINGS`` when set, otherwise ``../shared/data/spectraquest-gfd`` next to the
repository; tests that need the files skip when they are absent.
"""

from __future__ import annotations

import os
from pathlib import Path

RECORDINGS = Path(
    os.environ.get("GEARFAULT_RECORDINGS")
    or Path(__file__).resolve().parents[1].parent / "shared" / "data" / "spectraquest-gfd"
)
"""Directory of the ``h30hzL`` / ``b30hzL`` recordings."""
