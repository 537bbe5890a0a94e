"""The Warp device the suite runs on: ``WARPSPH_TEST_DEVICE`` (default cpu)."""

import os

DEVICE = os.environ.get("WARPSPH_TEST_DEVICE", "cpu")
