"""Test session settings."""

import os
import tempfile

# track models cached on disk in a folder of this test session, not the user's cache
os.environ.setdefault("EVOLVE_CACHE_DIR", tempfile.mkdtemp(prefix="evolve-test-cache-"))
