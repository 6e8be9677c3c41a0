"""Test-session settings.

Property tests (hypothesis) are derandomized by default: each run of the suite
draws the same examples, so CI's verdict does not depend on the day's random
seed (a property that fails only for rare inputs is still found by running
``pytest --hypothesis-profile=explore``, which draws new examples each time and
more of them).  Examples that once failed are pinned with ``@example`` beside
their test.
"""

from __future__ import annotations

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False, max_examples=500)
settings.load_profile("ci")
